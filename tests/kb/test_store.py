"""The one interface (kb/store.py), on the embedded store and on a
real oxigraph server alike: upload, get, versions, update, delete, list,
entry_for_ontology, select, construct; what cannot be injected."""
from __future__ import annotations

import pytest
from kb_support import recipe_identifier, recipe_text
from rdflib import RDFS, Graph, Literal, URIRef

from recompile.compiler.diagnostics import Reporter
from recompile.kb import KBError
from recompile.kb.layout import META
from recompile.kb.prepare import UploadOptions, prepare

HOSTILE = ['a "quoted" word', "braces { } and }", "x' ; DROP ALL ; '", '"} ; DROP ALL ; INSERT DATA { <a:b> <a:c> "',
           "line one\nline two\r\n\ttabbed", "non-ASCII: Küche, 厨房, 🤖", "back\\slash \\u0022 \\n", "\x01\x7f"]


def new_version(tmp_path, tag: str, **options):
    path = tmp_path / f"recipe_{tag}.ttl"
    if not path.exists():
        path.write_text(recipe_text(tag), encoding="utf-8")
    options.setdefault("uploader", "tester")
    return prepare(str(path), Reporter(), UploadOptions(**options), now="2026-01-02T03:04:05Z")


def test_an_upload_reads_back_as_it_was(kb, tmp_path):
    new = new_version(tmp_path, "a1", description="a test recipe")
    assert kb.upload(new) == 1
    stored = kb.get(recipe_identifier("a1"))
    assert stored.source == (tmp_path / "recipe_a1.ttl").read_bytes()
    v = stored.version
    assert (v.kind, v.id, v.version, v.file_name, v.description, v.uploader) == (
        "recipe", "servingfoodordrink.servea1", 1, "recipe_a1.ttl", "a test recipe", "tester")
    assert v.sha256 == new.sha256 and v.uploaded == "2026-01-02T03:04:05Z"
    assert v.ontologies == ("http://example.org/kbtest/a1.owl",)
    graph = Graph().parse(data=kb.graph(v.id), format="nt")
    label = graph.value(URIRef("http://example.org/kbtest/a1.owl#Servea1"), URIRef(
        "http://www.w3.org/2000/01/rdf-schema#label"))
    assert label == Literal("serve number a1") and len(graph) == new.triples.count("\n") + 1


def test_a_second_upload_of_one_identifier_stores_nothing(kb, tmp_path):
    kb.upload(new_version(tmp_path, "b1"))
    with pytest.raises(KBError) as exc:
        kb.upload(new_version(tmp_path, "b1", description="another"))
    assert exc.value.code == "E0808"
    assert [e.latest for e in kb.list()] == [1] and kb.get(recipe_identifier("b1")).version.description == \
        "serve number b1"


def test_updates_add_versions_and_earlier_ones_stay_readable(kb, tmp_path):
    kb.upload(new_version(tmp_path, "c1"))
    first = (tmp_path / "recipe_c1.ttl").read_bytes()
    (tmp_path / "recipe_c1.ttl").write_text(recipe_text("c1") + "# the second version\n", encoding="utf-8")
    assert kb.update(recipe_identifier("c1"), new_version(tmp_path, "c1")) == 2
    assert kb.get(recipe_identifier("c1"), 1).source == first
    assert kb.get(recipe_identifier("c1")).source.endswith(b"# the second version\n")
    assert [v.version for v in kb.versions(recipe_identifier("c1"))] == [1, 2]
    with pytest.raises(KBError) as exc:
        kb.get(recipe_identifier("c1"), 3)
    assert exc.value.code == "E0803"


def test_delete_removes_every_version_and_leaves_others(kb, tmp_path):
    kb.upload(new_version(tmp_path, "d1"))
    kb.upload(new_version(tmp_path, "d2"))
    kb.update(recipe_identifier("d1"), new_version(tmp_path, "d1"))
    assert kb.delete(recipe_identifier("d1")) == 2
    assert [e.id for e in kb.list()] == [recipe_identifier("d2")]
    graphs = kb.select("SELECT DISTINCT ?g WHERE { GRAPH ?g { ?s ?p ?o } }")
    assert not any("served1" in row["g"] for row in graphs)
    with pytest.raises(KBError):
        kb.get(recipe_identifier("d1"))


def test_list_is_sorted_and_filtered_by_kind(kb, tmp_path):
    for tag in ("z9", "a0", "m5"):
        kb.upload(new_version(tmp_path, tag))
    ids = [e.id for e in kb.list()]
    assert ids == sorted(ids) and len(ids) == 3
    assert kb.list("object") == [] and len(kb.list("recipe")) == 3


def test_entry_for_ontology_finds_the_entry_declaring_an_iri(kb, tmp_path):
    kb.upload(new_version(tmp_path, "e1"))
    found = kb.entry_for_ontology("http://example.org/kbtest/e1.owl#")
    assert found is not None and found.id == recipe_identifier("e1")
    assert kb.entry_for_ontology("http://example.org/kbtest/none.owl") is None


@pytest.mark.parametrize("text", HOSTILE)
def test_no_description_or_uploader_injects_sparql(kb, tmp_path, text):
    kb.upload(new_version(tmp_path, "f1", description=text, uploader=text))
    v = kb.get(recipe_identifier("f1")).version
    assert (v.description, v.uploader) == (text, text)
    assert len(kb.list()) == 1 and not kb.ask("ASK { GRAPH ?g { <a:b> ?p ?o } }")
    assert kb.entry_for_ontology(text) is None


def test_select_gives_python_values_and_construct_ntriples(kb, tmp_path):
    kb.upload(new_version(tmp_path, "g1"))
    rows = kb.select(f"SELECT ?id ?n WHERE {{ GRAPH <{META}> {{ ?e <urn:recompile:kb:vocab#id> ?id ; "
                     "<urn:recompile:kb:vocab#latest> ?n } }")
    assert rows == [{"id": recipe_identifier("g1"), "n": 1}]
    text = kb.construct("CONSTRUCT { ?s ?p ?o } WHERE { GRAPH ?g { ?s <http://www.w3.org/2000/01/rdf-schema#label> ?o "
                        ". BIND(<http://www.w3.org/2000/01/rdf-schema#label> AS ?p) } }")
    assert list(Graph().parse(data=text, format="nt").objects(None, RDFS.label)) == [Literal("serve number g1")]


def test_a_file_without_triples_is_an_entry_with_an_empty_graph(kb, tmp_path):
    empty = tmp_path / "empty.ttl"
    empty.write_text("@prefix : <http://e.org/empty#> .\n", encoding="utf-8")
    kb.upload(prepare(str(empty), Reporter(), UploadOptions(identifier="empty.graph")))
    assert kb.graph("empty.graph") == "" and kb.get("empty.graph").source == empty.read_bytes()
