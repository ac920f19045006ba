"""`recompile FILE --emit turtle|rdfxml|manchester`: the file itself, any ontology,
deterministic bytes, and located diagnostics with exit status 1 for bad input."""
from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest
from rdflib import Graph
from rdflib.compare import isomorphic

from recompile.compiler.diagnostics import Reporter
from recompile.compiler.frontend import load
from support import paper_era_files

ROOT = Path(__file__).resolve().parent.parent

SMALL = """<?xml version="1.0"?>
<!DOCTYPE rdf:RDF [ <!ENTITY kb "http://ias.cs.tum.edu/kb/" > ]>
<rdf:RDF xmlns:rdf="http://www.w3.org/1999/02/22-rdf-syntax-ns#"
         xmlns:rdfs="http://www.w3.org/2000/01/rdf-schema#"
         xmlns:owl="http://www.w3.org/2002/07/owl#"
         xmlns:knowrob="&kb;knowrob.owl#" xml:base="&kb;small.owl">
  <owl:Ontology rdf:about=""/>
  <owl:Class rdf:about="&kb;knowrob.owl#Cup">
    <rdfs:subClassOf>
      <owl:Restriction>
        <owl:onProperty rdf:resource="&kb;knowrob.owl#madeOf"/>
        <owl:someValuesFrom rdf:resource="&kb;knowrob.owl#Ceramic"/>
      </owl:Restriction>
    </rdfs:subClassOf>
    <rdfs:label xml:lang="en">cup</rdfs:label>
  </owl:Class>
  <owl:ObjectProperty rdf:about="&kb;knowrob.owl#madeOf"/>
  <owl:Class rdf:about="&kb;knowrob.owl#Ceramic"/>
</rdf:RDF>
"""


@pytest.fixture
def small(tmp_path) -> Path:
    p = tmp_path / "small.owl"
    p.write_text(SMALL)
    return p


def own_graph(path, dirs=()) -> Graph:
    return load(str(path), list(dirs), Reporter()).own


def test_each_format_prints_the_file_itself(cli, small):
    own = own_graph(small)
    for fmt, parse in (("turtle", "turtle"), ("rdfxml", "xml")):
        res = cli(str(small), "--emit", fmt)
        assert res.status == 0, res.err
        assert isomorphic(Graph().parse(data=res.out, format=parse), own), fmt
        assert "http://knowrob.org/kb/knowrob.owl#" in res.out and "ias.cs.tum.edu" not in res.out
    res = cli(str(small), "--emit", "manchester")
    assert res.status == 0 and res.err == ""
    assert "Class: knowrob:Cup" in res.out
    assert "knowrob:madeOf some knowrob:Ceramic" in res.out
    assert 'rdfs:label "cup"@en' in res.out


def test_converted_manchester_reads_back(cli, small, tmp_path):
    pytest.importorskip("recompile.compiler.frontend.manchester")
    out = tmp_path / "small.omn"
    res = cli(str(small), "--emit", "manchester", "-o", str(out))
    assert res.status == 0 and res.out == ""
    assert isomorphic(own_graph(out), own_graph(small))
    # and the Manchester file converts back to the same Turtle
    assert cli(str(out), "--emit", "turtle").out == cli(str(small), "--emit", "turtle").out


def test_imports_are_not_printed(cli, corpus):
    recipe = corpus / "knowrob/knowrob_actions/owl/serve_drink.owl"
    res = cli(str(recipe), "-I", str(corpus), "--emit", "turtle")
    assert res.status == 0
    printed = Graph().parse(data=res.out, format="turtle")
    assert len(printed) == len(Graph().parse(str(recipe), format="xml"))
    assert "W0003" not in res.err


def test_manchester_of_a_real_recipe_warns_with_locations(cli, corpus):
    recipe = corpus / "roboearth/re_ontology/owl/serve_drink.owl"
    res = cli(str(recipe), "-I", str(corpus), "--emit", "manchester")
    assert res.status == 0
    assert "Class: serve_drink:ServeADrink" in res.out
    assert "knowrob:subAction some serve_drink:MoveBaseToGraspPose" in res.out
    assert f"{recipe}:76:5: warning: 35 entities have no declaration" in res.err
    assert f"{recipe}: ... and 7 more like this [W0202]" in res.err  # ten W0202s: three shown
    res = cli(str(recipe), "-I", str(corpus), "--emit", "manchester", "-v")  # all of them
    assert (f"{recipe}:43:5: warning: 13 triple(s) about serve_drink:Patient have no Manchester form "
            "(owl:subClassOf is not OWL; did you mean rdfs:subClassOf?)") in res.err
    assert "    Annotations:\n        owl:subClassOf _:b" in res.out


@pytest.mark.slow
@pytest.mark.parametrize("fmt", ["turtle", "rdfxml", "manchester"])
def test_output_is_byte_identical_across_hash_seeds(corpus, fmt):
    recipe = corpus / "roboearth/re_ontology/owl/serve_drink.owl"
    outs = set()
    for seed in ("0", "12345"):
        done = subprocess.run([sys.executable, "-m", "recompile.cli", str(recipe), "-I", str(corpus), "--emit", fmt],
                              cwd=ROOT, capture_output=True, env={**os.environ, "PYTHONHASHSEED": seed})
        assert done.returncode == 0, done.stderr
        outs.add(done.stdout)
    assert len(outs) == 1
    assert len(outs.pop()) > 1000


BAD = {
    "mismatched.owl": ('<?xml version="1.0"?>\n<rdf:RDF xmlns:rdf="http://www.w3.org/1999/02/22-rdf-syntax-ns#">\n'
                       '  <rdf:Description>\n</rdf:RDF>\n', ":4:3: error: cannot read RDF/XML input: mismatched tag"),
    "bad.ttl": ("@prefix : <http://e/> .\n:a :b :c .\n:a :b .\n", ":3:6: error: cannot read Turtle input"),
    "empty.owl": ("", ": error: empty file"),
    "binary.owl": (b"\x89PNG\r\n\x1a\n\x00\x00", ":3:1: error: not a text file"),
}


@pytest.mark.parametrize("name", sorted(BAD))
def test_bad_input_is_a_located_diagnostic_with_status_1(cli, tmp_path, name):
    data, expected = BAD[name]
    path = tmp_path / name
    (path.write_bytes if isinstance(data, bytes) else path.write_text)(data)
    for fmt in ("turtle", "manchester"):
        res = cli(str(path), "--emit", fmt)
        assert res.status == 1 and res.out == ""
        assert res.err.startswith(str(path) + expected), res.err
        assert "Traceback" not in res.err


def test_missing_file_and_directory(cli, tmp_path):
    res = cli(str(tmp_path / "nope.owl"), "--emit", "turtle")
    assert res.status == 1
    assert res.err.startswith(f"{tmp_path / 'nope.owl'}: error: cannot read file: No such file or directory [E0002]")
    res = cli(str(tmp_path), "--emit", "rdfxml")
    assert res.status == 1 and "cannot read file: Is a directory" in res.err


def test_bad_usage_is_status_2(cli, small):
    res = cli(str(small), "--emit", "yaml")
    assert res.status == 2 and "invalid choice" in res.err


def test_a_missing_import_warns_but_converts(cli, tmp_path):
    p = tmp_path / "lonely.ttl"
    p.write_text("@prefix owl: <http://www.w3.org/2002/07/owl#> .\n<http://e.org/l> a owl:Ontology ;\n"
                 "    owl:imports <http://e.org/not-here.owl> .\n")
    res = cli(str(p), "--emit", "manchester")
    assert res.status == 0
    assert "Import: <http://e.org/not-here.owl>" in res.out
    assert "warning: import not found: <http://e.org/not-here.owl> [W0003]" in res.err


@pytest.mark.slow
def test_rdfxml_and_turtle_writers_lose_nothing_on_the_corpus(corpus):
    from recompile.compiler.emit.rdf import canonical, canonical_triples, write_rdfxml, write_turtle
    from recompile.compiler.frontend.imports import parse_file

    for path in paper_era_files(corpus):
        graph, _ = parse_file(str(path), Reporter())
        want = canonical_triples(graph)
        fixed = canonical(graph)
        for text, fmt in ((write_rdfxml(fixed), "xml"), (write_turtle(fixed), "turtle")):
            back = Graph().parse(data=text, format=fmt)
            assert canonical_triples(back) == want, (path, fmt)


def test_rdfxml_writer_handles_odd_graphs():
    from rdflib import BNode, Literal, URIRef

    from recompile.compiler.emit.rdf import canonical, write_rdfxml

    g = Graph()
    a, b = BNode(), BNode()
    g.add((a, URIRef("http://e.org/p"), b))               # a cycle of blank nodes used once each
    g.add((b, URIRef("http://e.org/p"), a))
    g.add((URIRef("http://e.org/x"), URIRef("http://e.org/q"), Literal("line\r\nbreak & <tag>", lang="en")))
    g.add((URIRef("http://e.org/x"), URIRef("http://other.org/v#p1"), Literal("1", datatype=URIRef("http://e.org/t"))))
    head = BNode()
    g.add((URIRef("http://e.org/x"), URIRef("http://e.org/list"), head))
    g.add((head, URIRef("http://www.w3.org/1999/02/22-rdf-syntax-ns#first"), Literal("a literal member")))
    g.add((head, URIRef("http://www.w3.org/1999/02/22-rdf-syntax-ns#rest"),
           URIRef("http://www.w3.org/1999/02/22-rdf-syntax-ns#nil")))
    text = write_rdfxml(canonical(g))
    assert isomorphic(Graph().parse(data=text, format="xml"), g), text


def test_a_graph_rdfxml_cannot_write_is_an_error_not_a_crash(cli, tmp_path):
    p = tmp_path / "slash.ttl"
    p.write_text("<http://e.org/x> <http://e.org/v/1> <http://e.org/y> .\n")
    res = cli(str(p), "--emit", "rdfxml")
    assert res.status == 1 and res.out == ""
    assert f"{p}: error: cannot write RDF/XML: cannot write <http://e.org/v/1> as an XML element name [E0010]" in res.err
    assert cli(str(p), "--emit", "turtle").status == 0


def test_blank_nodes_nested_too_deep_to_write_are_a_located_error(cli, tmp_path):
    deep = tmp_path / "deep.ttl"
    depth = 2000  # a chain of blank nodes, written flat
    deep.write_text("@prefix : <http://e.org/x#> .\n:s :p _:b0 .\n"
                    + "".join(f"_:b{i} :p _:b{i + 1} .\n" for i in range(depth)), encoding="utf-8")
    for fmt in ("turtle", "rdfxml", "manchester"):
        result = cli(str(deep), "--emit", fmt)
        assert result.status == 1 and result.out == ""
        assert result.err.startswith(f"{deep}: error: blank nodes nest {depth + 1} deep") and "[E0009]" in result.err


def test_manchester_nested_too_deep_is_a_located_error_and_plain_brackets_are_not(cli, tmp_path):
    grouped = tmp_path / "grouped.omn"  # brackets around one class only group it
    grouped.write_text("Prefix: : <http://e.org/x#>\nClass: B\nClass: A\n    SubClassOf: " + "(" * 20000 + "B"
                       + ")" * 20000 + "\n", encoding="utf-8")
    assert cli(str(grouped), "--emit", "turtle").status == 0
    deep = tmp_path / "deep.omn"
    deep.write_text("Prefix: : <http://e.org/x#>\nObjectProperty: p\nClass: A\n    SubClassOf: " + "p some (" * 5000
                    + "B" + ")" * 5000 + "\n", encoding="utf-8")
    result = cli(str(deep), "--emit", "turtle")
    assert result.status == 1 and result.out == ""
    assert result.err.startswith(f"{deep}:3:1: error: expression nests too deeply to translate: ")
    assert "raise it with --max-depth N) [E0108]" in result.err.splitlines()[0]
