"""Uploading real files (kb/prepare.py): every file of the corpus
and every bundled file goes in as the front end reads it and comes back
the same, on both stores; a file the front end rejects stores nothing."""
from __future__ import annotations

import struct

import pyoxigraph
import pytest
from functools import lru_cache

from rdflib import Graph, Literal, URIRef
from support import run_cli

from recompile.compiler.diagnostics import Abort, Reporter
from recompile.compiler.frontend import load
from recompile.compiler.frontend.imports import ImportCache
from recompile.kb.prepare import UploadOptions, prepare
from recompile.kb.sparql import storable


XSD = "http://www.w3.org/2001/XMLSchema#"  # (rdflib's closed XSD namespace at module level upsets pytest's collection)
STRING, FLOAT, INTEGER = URIRef(XSD + "string"), URIRef(XSD + "float"), URIRef(XSD + "integer")
DECIMAL = URIRef(XSD + "decimal")
INTEGERS = {URIRef(XSD + t) for t in ("int", "long", "short", "byte", "nonNegativeInteger", "positiveInteger",
                               "nonPositiveInteger", "negativeInteger", "unsignedInt", "unsignedLong",
                               "unsignedShort", "unsignedByte")}


def canonical(graph: Graph) -> Graph:
    """`graph` with literals compared by value, as Oxigraph keeps them:
    `"x"^^xsd:string` is `"x"` (RDF 1.1), `"01"^^xsd:nonNegativeInteger` is
    `"1"^^xsd:integer` (oxigraph/oxigraph#526), an xsd:float its 32-bit
    value, an xsd:decimal its canonical digits, language tags in lower case."""
    out = Graph()
    for s, p, o in graph:
        if isinstance(o, Literal):
            if o.language:
                o = Literal(str(o), lang=o.language.lower())
            elif o.datatype == STRING:
                o = Literal(str(o))
            elif o.datatype == FLOAT and not o.ill_typed:  # a 32-bit value, whatever digits it was written with
                o = Literal(repr(struct.unpack("f", struct.pack("f", float(o.value)))[0]), datatype=FLOAT)
            elif o.datatype == DECIMAL and not o.ill_typed:  # "2.0" is kept as "2": its canonical form
                text = format(o.value.normalize(), "f")
                o = Literal(text if "." in text else text + ".0", datatype=DECIMAL, normalize=False)
            elif o.datatype is not None and not o.ill_typed and o.value is not None:
                o = Literal(o.value, datatype=INTEGER if o.datatype in INTEGERS else o.datatype)
        out.add((s, p, o))
    return out


def isomorphic(a: Graph, b: Graph) -> bool:
    """Are `a` and `b` the same graph, blank nodes aside (after `canonical`)?
    Both are canonicalised by W3C RDFC-1.0 in pyoxigraph (in Rust:
    rdflib.compare takes 17 s on knowrob.owl) and compared."""
    datasets = []
    for g in (a, b):
        text = canonical(g).serialize(format="nt", encoding="utf-8")
        d = pyoxigraph.Dataset(pyoxigraph.parse(text, format=pyoxigraph.RdfFormat.N_TRIPLES))
        d.canonicalize(pyoxigraph.CanonicalizationAlgorithm.RDFC_1_0)
        datasets.append(d)
    return datasets[0] == datasets[1]


@lru_cache(maxsize=None)
def front_end_graph(path) -> Graph:
    """The file's own graph as the front end reads it, made storable (once for both stores)."""
    return storable(load(str(path), [], Reporter(), _CACHE).own)[0]


_CACHE = ImportCache()


def test_the_corpus_and_the_bundled_files_are_all_read(corpus_versions, corpus):
    stored = [u for u in corpus_versions if u.new is not None]
    kinds = {u.new.kind for u in stored}
    assert kinds == {"recipe", "object", "environment", "robot", "ontology"}
    assert len(stored) > 60 and len({u.new.id for u in stored}) == len(stored)


def test_a_file_the_front_end_rejects_is_rejected_with_its_diagnostics(corpus_versions):
    rejected = [u for u in corpus_versions if u.new is None]
    assert rejected  # the corpus has deliberately broken Manchester files
    for u in rejected:
        front_end = run_cli(str(u.path), "--emit", "turtle")
        assert front_end.status == 1 and u.diagnostics and "error:" in u.diagnostics
        errors = [line for line in front_end.err.splitlines() if ": error: " in line]
        assert errors and all(line in u.diagnostics for line in errors)


@pytest.mark.slow
def test_every_stored_file_comes_back_byte_identical_and_its_graph_isomorphic(corpus_kb):
    for u in corpus_kb.uploads:
        if u.new is None:
            continue
        stored = corpus_kb.store.get(u.new.id)
        assert stored.source == u.path.read_bytes(), u.path
        expected = front_end_graph(u.path)
        got = Graph().parse(data=corpus_kb.store.graph(u.new.id), format="nt")
        assert isomorphic(got, expected), u.path


def test_a_rejected_file_stores_nothing_through_the_command_line(corpus_versions, tmp_path):
    rejected = next(u for u in corpus_versions if u.new is None)
    good = next(u for u in corpus_versions if u.new is not None)
    res = run_cli("kb", "upload", str(good.path), str(rejected.path), "--kb", str(tmp_path / "kb"))
    assert res.status == 1 and res.out == ""
    assert not (tmp_path / "kb").exists()  # not even an empty store
    assert run_cli("kb", "upload", str(good.path), "--kb", str(tmp_path / "kb")).status == 0
    res = run_cli("kb", "upload", str(rejected.path), "--kb", str(tmp_path / "kb"))
    listed = run_cli("kb", "list", "--kb", str(tmp_path / "kb"))
    assert res.status == 1 and listed.status == 0 and len(listed.out.splitlines()) == 2


def test_the_size_limit_is_a_located_error_naming_the_flag(tmp_path):
    big = tmp_path / "big.ttl"
    big.write_text("@prefix : <http://e.org/> .\n" + ":a :b :c .\n" * 2000)
    reporter = Reporter()
    with pytest.raises(Abort):
        prepare(str(big), reporter, UploadOptions(max_attachment_size=1000))
    (d,) = reporter.errors()
    assert d.code == "E0806" and "--max-attachment-size" in d.message and d.span.path == str(big)


def test_linked_local_files_are_attached_and_web_links_only_recorded(tmp_path):
    (tmp_path / "models").mkdir()
    (tmp_path / "models" / "bottle.stl").write_bytes(bytes(range(256)) * 4)
    model = tmp_path / "bottle_model.ttl"
    model.write_text("""@prefix re: <http://www.roboearth.org/kb/roboearth.owl#> .
@prefix : <http://e.org/bottle.owl#> .
:BottleModel re:providesModelFor :Bottle ; re:linkToCADModel "models/bottle.stl" ;
    re:linkToImageData "http://api.roboearth.org/data/bottle.jpg" ; re:pathToCadModel "missing.stl" .
""")
    reporter = Reporter()
    new = prepare(str(model), reporter, UploadOptions())
    assert [(a.name, a.size) for a in new.attachments] == [("models/bottle.stl", 1024)]
    assert new.attachments[0].data == (tmp_path / "models" / "bottle.stl").read_bytes()
    (w,) = [d for d in reporter.diagnostics if d.code == "W0801"]
    assert "missing.stl" in w.message
    assert new.kind == "object" and new.id == "thing.bottle"
