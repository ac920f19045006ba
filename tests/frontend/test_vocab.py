"""One vocabulary: old KnowRob IRIs are rewritten on load, everything else kept."""
from __future__ import annotations

from rdflib import OWL, RDF, RDFS, BNode, Graph, Literal, Namespace, URIRef

from recompile.compiler.diagnostics import Reporter
from recompile.compiler.frontend.imports import parse_file
from recompile.compiler.frontend.vocab import NEW_BASE, OLD_BASE, normalise, normalise_iri, normalise_spans

OLD = Namespace(OLD_BASE + "knowrob.owl#")
NEW = Namespace(NEW_BASE + "knowrob.owl#")


def test_iri_rewrite_keeps_local_names():
    assert normalise_iri(OLD_BASE + "srdl2-comp.owl#UrdfLink") == NEW_BASE + "srdl2-comp.owl#UrdfLink"
    assert normalise_iri("http://www.roboearth.org/kb/roboearth.owl#Reaching") == \
        "http://www.roboearth.org/kb/roboearth.owl#Reaching"
    assert normalise_iri("http://ias.cs.tum.edu/other/x") == "http://ias.cs.tum.edu/other/x"


def test_every_position_and_prefix_is_normalised():
    g = Graph()
    b = BNode()
    g.bind("knowrob", OLD)
    g.add((OLD.ServeADrink, RDFS.subClassOf, b))
    g.add((b, OWL.onProperty, OLD.subAction))
    g.add((OLD.Order1, OLD.occursBeforeInOrdering, OLD.Grasp))
    g.add((OLD.width, RDFS.range, Literal("3", datatype=URIRef(OLD_BASE + "units.owl#cm"))))
    g.add((URIRef(OLD_BASE + "serve.owl"), OWL.imports, URIRef(OLD_BASE + "knowrob.owl")))
    g.add((OLD.Grasp, RDFS.comment, Literal("see " + OLD_BASE + "knowrob.owl")))  # text stays text
    g.add((URIRef("http://www.roboearth.org/kb/x#A"), RDF.type, OWL.Class))
    normalise(g)
    text = " ".join(str(t) for triple in g for t in triple)
    assert (NEW.ServeADrink, RDFS.subClassOf, b) in g
    assert (b, OWL.onProperty, NEW.subAction) in g
    assert (NEW.Order1, NEW.occursBeforeInOrdering, NEW.Grasp) in g
    assert (NEW.width, RDFS.range, Literal("3", datatype=URIRef(NEW_BASE + "units.owl#cm"))) in g
    assert (URIRef(NEW_BASE + "serve.owl"), OWL.imports, URIRef(NEW_BASE + "knowrob.owl")) in g
    assert (NEW.Grasp, RDFS.comment, Literal("see " + OLD_BASE + "knowrob.owl")) in g
    assert (URIRef("http://www.roboearth.org/kb/x#A"), RDF.type, OWL.Class) in g
    assert len(g) == 7
    assert text.count(OLD_BASE) == 1  # only inside the comment's text
    assert dict(g.namespaces())["knowrob"] == URIRef(str(NEW))


def test_span_keys_follow_the_vocabulary():
    spans = {OLD.A: "a", NEW.A: "first", OLD.B: "b"}
    assert normalise_spans(spans) == {NEW.A: "a", NEW.B: "b"}


def test_loaded_files_of_both_eras_meet(tmp_path):
    template = """<?xml version="1.0"?>
<!DOCTYPE rdf:RDF [ <!ENTITY knowrob "{ns}knowrob.owl#" > ]>
<rdf:RDF xmlns:rdf="http://www.w3.org/1999/02/22-rdf-syntax-ns#" xmlns:owl="http://www.w3.org/2002/07/owl#"
         xmlns:knowrob="{ns}knowrob.owl#" xml:base="{ns}{name}">
  <owl:Ontology rdf:about="{ns}{name}"/>
  <owl:Class rdf:about="&knowrob;Reaching"/>
</rdf:RDF>
"""
    old = tmp_path / "old.owl"
    new = tmp_path / "new.owl"
    old.write_text(template.format(ns=OLD_BASE, name="a.owl"))
    new.write_text(template.format(ns=NEW_BASE, name="a.owl"))
    g_old, spans_old = parse_file(str(old), Reporter())
    g_new, _ = parse_file(str(new), Reporter())
    assert set(g_old) == set(g_new)
    assert NEW.Reaching in spans_old and OLD.Reaching not in spans_old
    assert dict(g_old.namespaces())["knowrob"] == URIRef(str(NEW))
