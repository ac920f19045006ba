"""The Manchester writer: graphs built by the W3C OWL 2 -> RDF mapping are
written as Manchester and parse back to the same graph."""
from __future__ import annotations

import os
import subprocess
import sys

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from rdflib import OWL, RDF, RDFS, BNode, Graph, Literal, Namespace, URIRef
from rdflib.collection import Collection
from rdflib.compare import graph_diff, isomorphic, to_isomorphic

from recompile.compiler.diagnostics import Reporter
from recompile.compiler.emit.manchester import write_manchester

manchester = pytest.importorskip("recompile.compiler.frontend.manchester")

EX = Namespace("http://example.org/kb#")
XSD = Namespace("http://www.w3.org/2001/XMLSchema#")  # a plain Namespace: pytest's collection pokes at attributes
CLASSES = [EX[f"C{i}"] for i in range(4)]
OPROPS = [EX[f"p{i}"] for i in range(3)]
DPROPS = [EX[f"d{i}"] for i in range(2)]
INDIVIDUALS = [EX[f"i{i}"] for i in range(3)]
ANNOTATION = EX.note


def base_graph() -> Graph:
    g = Graph()
    g.bind("ex", EX)
    g.add((URIRef("http://example.org/kb"), RDF.type, OWL.Ontology))
    for c in CLASSES:
        g.add((c, RDF.type, OWL.Class))
    for p in OPROPS:
        g.add((p, RDF.type, OWL.ObjectProperty))
    for d in DPROPS:
        g.add((d, RDF.type, OWL.DatatypeProperty))
    for i in INDIVIDUALS:
        g.add((i, RDF.type, OWL.NamedIndividual))
    g.add((ANNOTATION, RDF.type, OWL.AnnotationProperty))
    return g


def reparse(text: str, name="written.omn") -> Graph:
    r = Reporter()
    graph, _ = manchester.parse_manchester(name, text, r)
    assert not r.has_errors, r.render() + "\n" + text
    return graph


def assert_round_trip(g: Graph, expect_clean=True) -> str:
    rendering = write_manchester(g)
    back = reparse(rendering.text)
    expected = Graph()
    for t in g:
        expected.add(t)
    for t in rendering.added:
        expected.add(t)
    if not isomorphic(expected, back):
        _, only_in, only_out = graph_diff(to_isomorphic(expected), to_isomorphic(back))
        raise AssertionError(f"not isomorphic\n--- text:\n{rendering.text}\n--- lost: {sorted(only_in)}\n"
                             f"--- gained: {sorted(only_out)}")
    if expect_clean:
        assert not rendering.findings and not rendering.added, rendering.findings
    return rendering.text


# --- an independent little OWL -> RDF mapping for the generated graphs ------------

def lst(g, items):
    head = BNode()
    Collection(g, head, list(items))
    return head


literals = st.one_of(
    st.text(st.characters(blacklist_categories=("Cs",), blacklist_characters="\x00\r"), max_size=12).map(Literal),
    st.tuples(st.text("abc xyz\"\\é", max_size=8), st.sampled_from(["en", "de", "en-GB"])).map(
        lambda t: Literal(t[0], lang=t[1])),
    st.integers(-10**6, 10**6).map(lambda n: Literal(str(n), datatype=XSD.integer)),
    st.decimals(-1000, 1000, places=2, allow_nan=False).map(lambda d: Literal(str(d), datatype=XSD.decimal)),
    st.sampled_from(["1.5", "-0.25", "3.0E2"]).map(lambda x: Literal(x, datatype=XSD.float)),
    st.sampled_from(["true", "false"]).map(lambda x: Literal(x, datatype=XSD.boolean)),
    st.text("ab\"", max_size=5).map(lambda x: Literal(x, datatype=XSD.string)),
)
counts = st.integers(0, 5).map(lambda n: Literal(str(n), datatype=XSD.nonNegativeInteger))


@st.composite
def object_property(draw, g):
    p = draw(st.sampled_from(OPROPS))
    if draw(st.booleans()) and draw(st.booleans()):
        inv = BNode()
        g.add((inv, OWL.inverseOf, p))
        return inv
    return p


@st.composite
def data_range(draw, g, depth=0):
    choice = draw(st.integers(0, 4 if depth < 1 else 1))
    if choice <= 1:
        return draw(st.sampled_from([XSD.integer, XSD.string, XSD.boolean, XSD.decimal, RDFS.Literal]))
    x = BNode()
    g.add((x, RDF.type, RDFS.Datatype))
    if choice == 2:
        facets = []
        for facet in draw(st.lists(st.sampled_from([XSD.minInclusive, XSD.maxExclusive, XSD.minExclusive,
                                                    XSD.maxInclusive]), min_size=1, max_size=2, unique=True)):
            f = BNode()
            g.add((f, facet, Literal(str(draw(st.integers(-50, 50))), datatype=XSD.integer)))
            facets.append(f)
        g.add((x, OWL.onDatatype, XSD.integer))
        g.add((x, OWL.withRestrictions, lst(g, facets)))
    elif choice == 3:
        g.add((x, OWL.oneOf, lst(g, draw(st.lists(literals, min_size=1, max_size=3, unique=True)))))
    else:
        g.add((x, OWL.datatypeComplementOf, draw(data_range(g, depth + 1))))
    return x


@st.composite
def class_expression(draw, g, depth=0):
    leaf = depth >= 2
    kind = draw(st.sampled_from(["named"] if leaf else
                                ["named", "and", "or", "not", "oneof", "some", "only", "value", "self", "card",
                                 "qcard", "dsome", "dvalue", "dcard"]))
    if kind == "named":
        return draw(st.sampled_from(CLASSES + [OWL.Thing]))
    x = BNode()
    if kind in ("and", "or", "not", "oneof"):
        g.add((x, RDF.type, OWL.Class))
        if kind == "not":
            g.add((x, OWL.complementOf, draw(class_expression(g, depth + 1))))
        elif kind == "oneof":
            g.add((x, OWL.oneOf, lst(g, draw(st.lists(st.sampled_from(INDIVIDUALS), min_size=1, max_size=3,
                                                         unique=True)))))
        else:
            parts = [draw(class_expression(g, depth + 1)) for _ in range(draw(st.integers(2, 3)))]
            g.add((x, OWL.intersectionOf if kind == "and" else OWL.unionOf, lst(g, parts)))
        return x
    g.add((x, RDF.type, OWL.Restriction))
    if kind.startswith("d"):
        g.add((x, OWL.onProperty, draw(st.sampled_from(DPROPS))))
        if kind == "dsome":
            g.add((x, draw(st.sampled_from([OWL.someValuesFrom, OWL.allValuesFrom])), draw(data_range(g))))
        elif kind == "dvalue":
            g.add((x, OWL.hasValue, draw(literals)))
        else:
            g.add((x, OWL.qualifiedCardinality, draw(counts)))
            g.add((x, OWL.onDataRange, draw(st.sampled_from([XSD.integer, XSD.string]))))
        return x
    g.add((x, OWL.onProperty, draw(object_property(g))))
    if kind in ("some", "only"):
        g.add((x, OWL.someValuesFrom if kind == "some" else OWL.allValuesFrom, draw(class_expression(g, depth + 1))))
    elif kind == "value":
        g.add((x, OWL.hasValue, draw(st.sampled_from(INDIVIDUALS))))
    elif kind == "self":
        g.add((x, OWL.hasSelf, Literal("true", datatype=XSD.boolean)))
    elif kind == "card":
        g.add((x, draw(st.sampled_from([OWL.minCardinality, OWL.maxCardinality, OWL.cardinality])), draw(counts)))
    else:
        g.add((x, draw(st.sampled_from([OWL.minQualifiedCardinality, OWL.maxQualifiedCardinality,
                                         OWL.qualifiedCardinality])), draw(counts)))
        filler = draw(class_expression(g, depth + 1))
        # owl:Thing here is test_qualified_cardinality_of_thing's business
        g.add((x, OWL.onClass, CLASSES[0] if filler == OWL.Thing else filler))
    return x


def annotate(g, s, p, o, annotations):
    """The mapping's owl:Axiom reification of an annotated axiom (s p o)."""
    if annotations:
        x = BNode()
        g.add((x, RDF.type, OWL.Axiom))
        g.add((x, OWL.annotatedSource, s))
        g.add((x, OWL.annotatedProperty, p))
        g.add((x, OWL.annotatedTarget, o))
        for ap, value in annotations:
            g.add((x, ap, value))


@st.composite
def ontologies(draw):
    g = base_graph()
    anns = st.lists(st.tuples(st.sampled_from([RDFS.comment, ANNOTATION]), literals), max_size=2)
    for _ in range(draw(st.integers(1, 4))):
        axiom = draw(st.sampled_from(["sub", "equiv", "disjoint", "type", "ofact", "dfact", "label"]))
        if axiom in ("sub", "equiv", "disjoint"):
            c = draw(st.sampled_from(CLASSES))
            p = {"sub": RDFS.subClassOf, "equiv": OWL.equivalentClass, "disjoint": OWL.disjointWith}[axiom]
            ce = draw(class_expression(g))
            g.add((c, p, ce))
            annotate(g, c, p, ce, draw(anns))
        elif axiom == "type":
            i, ce = draw(st.sampled_from(INDIVIDUALS)), draw(class_expression(g))
            g.add((i, RDF.type, ce))
            annotate(g, i, RDF.type, ce, draw(anns))
        elif axiom == "ofact":
            g.add((draw(st.sampled_from(INDIVIDUALS)), draw(st.sampled_from(OPROPS)), draw(st.sampled_from(INDIVIDUALS))))
        elif axiom == "dfact":
            g.add((draw(st.sampled_from(INDIVIDUALS)), draw(st.sampled_from(DPROPS)), draw(literals)))
        else:
            s, lit = draw(st.sampled_from(CLASSES + INDIVIDUALS)), draw(literals)
            g.add((s, draw(st.sampled_from([RDFS.label, ANNOTATION])), lit))
    return g


@pytest.mark.slow
@settings(max_examples=int(os.environ.get("WRITER_EXAMPLES", "80")))
@given(ontologies())
def test_random_ontologies_round_trip(g):
    assert_round_trip(g)


@pytest.mark.slow
@settings(max_examples=60)
@given(st.lists(literals, min_size=1, max_size=6))
def test_literals_round_trip(values):
    g = base_graph()
    for i, value in enumerate(values):
        g.add((INDIVIDUALS[i % 3], RDFS.label, value))
        g.add((INDIVIDUALS[i % 3], DPROPS[i % 2], value))
    assert_round_trip(g)


# --- constructs one by one -------------------------------------------------------

def test_property_frames_characteristics_chains_keys():
    g = base_graph()
    p0, p1, p2 = OPROPS
    for t in (OWL.TransitiveProperty, OWL.FunctionalProperty, OWL.AsymmetricProperty):
        g.add((p0, RDF.type, t))
    g.add((DPROPS[0], RDF.type, OWL.FunctionalProperty))
    g.add((p0, RDFS.domain, CLASSES[0]))
    g.add((p0, RDFS.range, CLASSES[1]))
    g.add((p0, RDFS.subPropertyOf, p1))
    g.add((p0, OWL.inverseOf, p2))
    g.add((p1, OWL.equivalentProperty, p2))
    g.add((p1, OWL.propertyDisjointWith, p0))
    inv = BNode()
    g.add((inv, OWL.inverseOf, p2))
    g.add((p1, OWL.propertyChainAxiom, lst(g, [p0, inv])))
    g.add((DPROPS[0], RDFS.range, XSD.integer))
    g.add((DPROPS[1], RDFS.subPropertyOf, DPROPS[0]))
    g.add((CLASSES[0], OWL.hasKey, lst(g, [p0, DPROPS[0]])))
    g.add((CLASSES[1], OWL.disjointUnionOf, lst(g, [CLASSES[2], CLASSES[3]])))
    g.add((ANNOTATION, RDFS.subPropertyOf, RDFS.comment))
    g.add((ANNOTATION, RDFS.domain, EX.Anything))
    text = assert_round_trip(g)
    assert "Characteristics: Asymmetric, Functional, Transitive" in text
    assert "SubPropertyChain:\n        ex:p0 o inverse (ex:p2)" in text
    assert "HasKey:\n        ex:p0 ex:d0" in text


def test_misc_axioms_negative_assertions_and_nested_annotations():
    g = base_graph()
    x = BNode()
    g.add((x, RDF.type, OWL.AllDisjointClasses))
    g.add((x, OWL.members, lst(g, CLASSES[:3])))
    g.add((x, RDFS.comment, Literal("pairwise")))
    y = BNode()
    g.add((y, RDF.type, OWL.AllDifferent))
    g.add((y, OWL.members, lst(g, INDIVIDUALS)))
    n = BNode()
    g.add((n, RDF.type, OWL.NegativePropertyAssertion))
    g.add((n, OWL.sourceIndividual, INDIVIDUALS[0]))
    g.add((n, OWL.assertionProperty, DPROPS[0]))
    g.add((n, OWL.targetValue, Literal("5", datatype=XSD.integer)))
    m = BNode()
    g.add((m, RDF.type, OWL.NegativePropertyAssertion))
    g.add((m, OWL.sourceIndividual, INDIVIDUALS[0]))
    g.add((m, OWL.assertionProperty, OPROPS[0]))
    g.add((m, OWL.targetIndividual, INDIVIDUALS[1]))
    # an annotation assertion with an annotation that itself has an annotation
    g.add((CLASSES[0], RDFS.label, Literal("zero", lang="en")))
    ax = BNode()
    for t in ((ax, RDF.type, OWL.Axiom), (ax, OWL.annotatedSource, CLASSES[0]),
              (ax, OWL.annotatedProperty, RDFS.label), (ax, OWL.annotatedTarget, Literal("zero", lang="en")),
              (ax, RDFS.comment, Literal("why"))):
        g.add(t)
    an = BNode()
    for t in ((an, RDF.type, OWL.Annotation), (an, OWL.annotatedSource, ax),
              (an, OWL.annotatedProperty, RDFS.comment), (an, OWL.annotatedTarget, Literal("why")),
              (an, ANNOTATION, Literal("meta"))):
        g.add(t)
    g.add((INDIVIDUALS[1], OWL.sameAs, INDIVIDUALS[2]))
    text = assert_round_trip(g)
    assert "DisjointClasses:" in text and "DifferentIndividuals:" in text
    assert "not ex:d0 5" in text and "not ex:p0 ex:i1" in text


def test_punning_and_anonymous_individuals():
    g = base_graph()
    g.add((CLASSES[0], RDF.type, OWL.NamedIndividual))   # C0 is a class and an individual
    g.add((CLASSES[0], OPROPS[0], INDIVIDUALS[0]))
    g.add((CLASSES[0], RDFS.subClassOf, CLASSES[1]))
    anon = BNode()
    g.add((INDIVIDUALS[0], OPROPS[1], anon))
    g.add((anon, RDF.type, CLASSES[2]))
    g.add((anon, DPROPS[0], Literal("x")))
    g.add((INDIVIDUALS[1], ANNOTATION, anon))
    text = assert_round_trip(g)
    assert "Class: ex:C0" in text and "Individual: ex:C0" in text
    assert "Individual: _:b1" in text


def test_non_owl_triples_are_kept_and_warned():
    g = base_graph()
    # serve_drink.owl's typo, an intersection of one class, an untyped property, a typed list cell
    typo = BNode()
    g.add((typo, RDF.type, OWL.Class))
    g.add((typo, OWL.intersectionOf, lst(g, [CLASSES[1]])))
    g.add((CLASSES[0], URIRef(str(OWL) + "subClassOf"), typo))
    single = BNode()
    g.add((single, RDF.type, OWL.Class))
    g.add((single, OWL.intersectionOf, lst(g, [CLASSES[2]])))
    g.add((CLASSES[3], RDFS.subClassOf, single))
    g.add((CLASSES[2], OPROPS[0], CLASSES[3]))           # a class with an object property value
    g.add((EX.undeclared, RDF.type, CLASSES[0]))         # an OWL 1 individual
    rendering = write_manchester(g)
    codes = [c for c, _, _ in rendering.findings]
    assert codes.count("W0201") == 1 and "W0202" in codes
    assert any("did you mean rdfs:subClassOf" in m for _, m, _ in rendering.findings)
    assert any("owl:intersectionOf of a single class" in m for _, m, _ in rendering.findings)
    assert rendering.added == {(EX.undeclared, RDF.type, OWL.NamedIndividual)}
    assert_round_trip(g, expect_clean=False)


@pytest.mark.xfail(strict=True, reason="parser reads `p min 0 owl:Thing` as unqualified owl:minCardinality; "
                   "the W3C mapping keeps ObjectMinCardinality(0 p owl:Thing) qualified (owl:onClass owl:Thing)")
def test_qualified_cardinality_of_thing():
    g = base_graph()
    x = BNode()
    for t in ((x, RDF.type, OWL.Restriction), (x, OWL.onProperty, OPROPS[0]), (x, OWL.onClass, OWL.Thing),
              (x, OWL.minQualifiedCardinality, Literal("0", datatype=XSD.nonNegativeInteger)),
              (CLASSES[0], RDFS.subClassOf, x)):
        g.add(t)
    assert_round_trip(g)


def test_output_is_deterministic_across_hash_seeds(tmp_path):
    g = base_graph()
    for i in range(6):
        b = BNode()
        g.add((b, RDF.type, OWL.Restriction))
        g.add((b, OWL.onProperty, OPROPS[i % 3]))
        g.add((b, OWL.someValuesFrom, CLASSES[i % 4]))
        g.add((CLASSES[i % 4], RDFS.subClassOf, b))
    path = tmp_path / "g.ttl"
    g.serialize(path, format="turtle")
    script = ("import sys; from rdflib import Graph; from recompile.compiler.emit.manchester import write_manchester;"
              f"sys.stdout.write(write_manchester(Graph().parse({str(path)!r})).text)")
    root = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
    outs = {subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, cwd=root,
                           env={**os.environ, "PYTHONHASHSEED": seed}, check=True).stdout for seed in ("1", "2")}
    assert len(outs) == 1 and "SubClassOf" in outs.pop()
