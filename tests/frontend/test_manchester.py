"""Hand-written tests of the Manchester front end: each construct of the
spec, each diagnostic (code, message, line:col), recovery, the paper's
comma-less listings, and object/data property inference."""
from __future__ import annotations

import logging

import pytest
from hypothesis import given, settings, strategies as st
from lark import Lark, logger as lark_logger
from rdflib import Graph, Literal, URIRef
from rdflib.compare import isomorphic
from rdflib.namespace import OWL, RDF, RDFS

from recompile.compiler.diagnostics import Abort, Reporter, Span
from recompile.compiler.frontend.manchester import GRAMMAR, parse_manchester
from recompile.compiler.frontend.manchester_frames import Document

EX = "http://example.org/x#"
HEAD = "Prefix: : <http://example.org/x#>\nOntology: <http://example.org/x>\n"
TTL_HEAD = ("@prefix : <http://example.org/x#> . @prefix owl: <http://www.w3.org/2002/07/owl#> .\n"
            "@prefix rdf: <http://www.w3.org/1999/02/22-rdf-syntax-ns#> .\n"
            "@prefix rdfs: <http://www.w3.org/2000/01/rdf-schema#> .\n"
            "@prefix xsd: <http://www.w3.org/2001/XMLSchema#> .\n"
            "<http://example.org/x> a owl:Ontology .\n")


def parse(body: str, declared=None, head: str = HEAD):
    reporter = Reporter()
    graph, spans = parse_manchester("t.omn", head + body, reporter, declared=declared)
    return graph, spans, reporter


def fails(body: str, head: str = HEAD) -> Reporter:
    reporter = Reporter()
    with pytest.raises(Abort):
        parse_manchester("t.omn", head + body, reporter)
    return reporter


def same(body: str, turtle: str, declared=None) -> Reporter:
    graph, _, reporter = parse(body, declared)
    expected = Graph().parse(data=TTL_HEAD + turtle, format="turtle")
    assert isomorphic(graph, expected), graph.serialize(format="turtle")
    return reporter


def line_of(body: str, needle: str) -> int:
    return (HEAD + body).splitlines().index(next(l for l in (HEAD + body).splitlines() if needle in l)) + 1


# ------------------------------------------------------------------ grammar

def test_grammar_has_no_lalr_conflicts(caplog):
    # lark logs each shift/reduce conflict it resolves (debug=True); it raises on reduce/reduce
    level = lark_logger.level
    lark_logger.setLevel(logging.DEBUG)
    try:
        with caplog.at_level(logging.DEBUG, logger="lark"):
            Lark(GRAMMAR.read_text(), parser="lalr", lexer="contextual", start=["document", "frames"], debug=True)
    finally:
        lark_logger.setLevel(level)
    assert not [r for r in caplog.records if "conflict" in r.getMessage().lower()]


# --------------------------------------------------------------- the header

def test_header_prefixes_ontology_version_import_annotations():
    text = ("Prefix: ex: <http://example.org/x#>\nOntology: <http://example.org/x> <http://example.org/x/1>\n"
            "Import: <http://example.org/other>\nAnnotations: rdfs:label \"X\"@en\nClass: ex:A\n")
    graph, _, reporter = parse(text, head="")
    expected = Graph().parse(data=TTL_HEAD + """<http://example.org/x> owl:versionIRI <http://example.org/x/1> ;
        owl:imports <http://example.org/other> ; rdfs:label "X"@en . :A a owl:Class .""", format="turtle")
    assert isomorphic(graph, expected)
    assert reporter.diagnostics == []


def test_default_prefixes_need_no_declaration():
    same("Class: A SubClassOf: owl:Thing\n", ":A a owl:Class ; rdfs:subClassOf owl:Thing .")


def test_full_iri_prefixed_and_bare_names():
    same("Class: <http://example.org/x#A> SubClassOf: :B, C\n", ":A a owl:Class ; rdfs:subClassOf :B, :C .")


# ---------------------------------------------------------- class frames

def test_subclass_equivalent_disjoint_sections():
    same("Class: A\n  SubClassOf: B\n  EquivalentTo: C\n  DisjointWith: D\n",
         ":A a owl:Class ; rdfs:subClassOf :B ; owl:equivalentClass :C ; owl:disjointWith :D .")


def test_disjoint_union_of():
    same("Class: A DisjointUnionOf: B, C\n", ":A a owl:Class ; owl:disjointUnionOf (:B :C) .")


@pytest.mark.parametrize("keys", ["p q", "p, q"])
def test_has_key_with_or_without_commas(keys):
    same(f"ObjectProperty: p\nDataProperty: q\nClass: A HasKey: {keys}\n",
         ":p a owl:ObjectProperty . :q a owl:DatatypeProperty . :A a owl:Class ; owl:hasKey (:p :q) .")


def test_has_key_lists_object_properties_before_data_properties():
    same("ObjectProperty: p\nDataProperty: q\nClass: A HasKey: q p\n",
         ":p a owl:ObjectProperty . :q a owl:DatatypeProperty . :A a owl:Class ; owl:hasKey (:p :q) .")


def test_precedence_or_below_and_below_not_below_restrictions():
    same("Class: A SubClassOf: B or not C and p some D\n", """
        :A a owl:Class ; rdfs:subClassOf [ a owl:Class ; owl:unionOf ( :B
            [ a owl:Class ; owl:intersectionOf ( [ a owl:Class ; owl:complementOf :C ]
                [ a owl:Restriction ; owl:onProperty :p ; owl:someValuesFrom :D ] ) ] ) ] .""")


def test_parentheses_group():
    same("Class: A SubClassOf: (B or C) and D\n", """
        :A a owl:Class ; rdfs:subClassOf [ a owl:Class ; owl:intersectionOf (
            [ a owl:Class ; owl:unionOf (:B :C) ] :D ) ] .""")


def test_that_is_an_intersection():
    same("Class: A EquivalentTo: B that p some C\n", """
        :A a owl:Class ; owl:equivalentClass [ a owl:Class ; owl:intersectionOf ( :B
            [ a owl:Restriction ; owl:onProperty :p ; owl:someValuesFrom :C ] ) ] .""")


def test_only_value_self_and_one_of():
    same("Class: A SubClassOf: p only B, p value i, p Self, {i, j}\n", """
        :A a owl:Class ; rdfs:subClassOf
            [ a owl:Restriction ; owl:onProperty :p ; owl:allValuesFrom :B ],
            [ a owl:Restriction ; owl:onProperty :p ; owl:hasValue :i ],
            [ a owl:Restriction ; owl:onProperty :p ; owl:hasSelf true ],
            [ a owl:Class ; owl:oneOf (:i :j) ] .""")


def test_cardinalities_qualified_and_not():
    same("Class: A SubClassOf: p min 1, p max 2 B, p exactly 3 owl:Thing\n", """
        :A a owl:Class ; rdfs:subClassOf
            [ a owl:Restriction ; owl:onProperty :p ; owl:minCardinality "1"^^xsd:nonNegativeInteger ],
            [ a owl:Restriction ; owl:onProperty :p ; owl:maxQualifiedCardinality "2"^^xsd:nonNegativeInteger ;
              owl:onClass :B ],
            [ a owl:Restriction ; owl:onProperty :p ; owl:cardinality "3"^^xsd:nonNegativeInteger ] .""")


def test_inverse_property_with_and_without_parentheses():
    same("Class: A SubClassOf: inverse p some B, inverse (q) only B\n", """
        :A a owl:Class ; rdfs:subClassOf
            [ a owl:Restriction ; owl:onProperty [ owl:inverseOf :p ] ; owl:someValuesFrom :B ],
            [ a owl:Restriction ; owl:onProperty [ owl:inverseOf :q ] ; owl:allValuesFrom :B ] .""")


# ------------------------------------------------------------- data ranges

def test_facets_on_a_datatype():
    same('DataProperty: age\nClass: A SubClassOf: age some xsd:integer[>= 0, < 150]\n', """
        :age a owl:DatatypeProperty .
        :A a owl:Class ; rdfs:subClassOf [ a owl:Restriction ; owl:onProperty :age ; owl:someValuesFrom
            [ a rdfs:Datatype ; owl:onDatatype xsd:integer ; owl:withRestrictions (
                [ xsd:minInclusive 0 ] [ xsd:maxExclusive 150 ] ) ] ] .""")


def test_string_facets():
    same('DataProperty: n\nClass: A SubClassOf: n some xsd:string[length 2, minLength 1, maxLength 3, '
         'pattern "[a-z]+"]\n', """
        :n a owl:DatatypeProperty .
        :A a owl:Class ; rdfs:subClassOf [ a owl:Restriction ; owl:onProperty :n ; owl:someValuesFrom
            [ a rdfs:Datatype ; owl:onDatatype xsd:string ; owl:withRestrictions (
                [ xsd:length 2 ] [ xsd:minLength 1 ] [ xsd:maxLength 3 ] [ xsd:pattern "[a-z]+" ] ) ] ] .""")


def test_lang_range_facet():
    same('DataProperty: n\nClass: A SubClassOf: n some rdf:PlainLiteral[langRange "en"]\n', """
        :n a owl:DatatypeProperty .
        :A a owl:Class ; rdfs:subClassOf [ a owl:Restriction ; owl:onProperty :n ; owl:someValuesFrom
            [ a rdfs:Datatype ; owl:onDatatype rdf:PlainLiteral ;
              owl:withRestrictions ( [ rdf:langRange "en" ] ) ] ] .""")


def test_data_range_not_or_and_literal_enumeration():
    same('Datatype: D EquivalentTo: not xsd:integer or ({1, 2} and xsd:int)\n', """
        :D a rdfs:Datatype ; owl:equivalentClass [ a rdfs:Datatype ; owl:unionOf (
            [ a rdfs:Datatype ; owl:datatypeComplementOf xsd:integer ]
            [ a rdfs:Datatype ; owl:intersectionOf ( [ a rdfs:Datatype ; owl:oneOf (1 2) ] xsd:int ) ] ) ] .""")


def test_data_property_range_and_characteristics():
    same("DataProperty: d\n  Domain: A\n  Range: xsd:integer or xsd:string\n  Characteristics: Functional\n", """
        :d a owl:DatatypeProperty, owl:FunctionalProperty ; rdfs:domain :A ;
           rdfs:range [ a rdfs:Datatype ; owl:unionOf (xsd:integer xsd:string) ] .""")


# ---------------------------------------------------------------- literals

def test_literal_forms():
    from rdflib.namespace import XSD  # not at module level: pytest trips over the namespace's __getattr__

    graph, _, _ = parse('Individual: i Facts: p "a \\"q\\" \\\\ b", p "x"@en-scotland, p "5"^^xsd:int, '
                        'p 42, p -1.5, p 1.5e3f, p "line\nbreak"\n')
    values = sorted(graph.objects(URIRef(EX + "i"), URIRef(EX + "p")), key=lambda v: (str(v.datatype), str(v)))
    assert set(values) == {Literal('a "q" \\ b'), Literal("x", lang="en-scotland"), Literal("5", datatype=XSD.int),
                           Literal("42", datatype=XSD.integer), Literal("-1.5", datatype=XSD.decimal),
                           Literal("1.5e3", datatype=XSD.float), Literal("line\nbreak")}


def test_comments_outside_iris_and_strings():
    graph, _, _ = parse('# a comment\nClass: A # another\n  Annotations: rdfs:comment "not # a comment"\n'
                        'Class: <http://example.org/y#B>\n')
    assert (URIRef(EX + "A"), RDFS.comment, Literal("not # a comment")) in graph
    assert (URIRef("http://example.org/y#B"), RDF.type, OWL.Class) in graph


def test_anonymous_individuals():
    graph, _, _ = parse("Individual: _:a Types: A Facts: p _:b\nIndividual: _:b Types: B\n")
    (a,) = graph.subjects(RDF.type, URIRef(EX + "A"))
    (b,) = graph.objects(a, URIRef(EX + "p"))
    assert (b, RDF.type, URIRef(EX + "B")) in graph  # the same _:b in both frames


# ---------------------------------------------------------- property frames

def test_object_property_frame():
    same("ObjectProperty: p\n  Domain: A\n  Range: B\n  Characteristics: Functional, Transitive\n"
         "  SubPropertyOf: q\n  EquivalentTo: r\n  DisjointWith: s\n  InverseOf: t\n"
         "  SubPropertyChain: q o inverse (r)\n", """
        :p a owl:ObjectProperty, owl:FunctionalProperty, owl:TransitiveProperty ; rdfs:domain :A ;
           rdfs:range :B ; rdfs:subPropertyOf :q ; owl:equivalentProperty :r ; owl:propertyDisjointWith :s ;
           owl:inverseOf :t ; owl:propertyChainAxiom ( :q [ owl:inverseOf :r ] ) .""")


def test_annotation_property_frame():
    same("AnnotationProperty: a\n  Domain: A\n  Range: xsd:string\n  SubPropertyOf: rdfs:label\n",
         ":a a owl:AnnotationProperty ; rdfs:domain :A ; rdfs:range xsd:string ; rdfs:subPropertyOf rdfs:label .")


def test_section_not_allowed_in_data_property_frame():
    body = "DataProperty: d\n  InverseOf: e\n"
    reporter = fails(body)
    (d,) = reporter.errors()
    assert (d.code, d.span.line, d.span.col) == ("E0105", 4, 3)
    assert "`InverseOf:` is not allowed in a DataProperty frame" in d.message


# ------------------------------------------------------- individual frames

def test_individual_types_facts_same_different():
    same("ObjectProperty: p\nDataProperty: d\nIndividual: i\n  Types: A\n  Facts: p j, d 3, not p k, not d 4\n"
         "  SameAs: j\n  DifferentFrom: k\n", """
        :p a owl:ObjectProperty . :d a owl:DatatypeProperty .
        :i a owl:NamedIndividual, :A ; :p :j ; :d 3 ; owl:sameAs :j ; owl:differentFrom :k .
        [ a owl:NegativePropertyAssertion ; owl:sourceIndividual :i ; owl:assertionProperty :p ;
          owl:targetIndividual :k ] .
        [ a owl:NegativePropertyAssertion ; owl:sourceIndividual :i ; owl:assertionProperty :d ;
          owl:targetValue 4 ] .""")


def test_data_property_fact_needs_a_literal():
    reporter = fails("DataProperty: d\nIndividual: i Facts: d j\n")
    assert [(e.code, e.span.line, e.span.col) for e in reporter.errors()] == [("E0106", 4, 24)]


# ----------------------------------------------------------------- misc

def test_misc_axioms():
    same("EquivalentClasses: A, B, C\nDisjointClasses: A, B\nDisjointClasses: A, B, C\n"
         "EquivalentProperties: p, q\nDisjointProperties: p, q, r\nSameIndividual: i, j\n"
         "DifferentIndividuals: i, j, k\n", """
        :A owl:equivalentClass :B . :B owl:equivalentClass :C . :A owl:disjointWith :B .
        [ a owl:AllDisjointClasses ; owl:members (:A :B :C) ] .
        :p owl:equivalentProperty :q . [ a owl:AllDisjointProperties ; owl:members (:p :q :r) ] .
        :i owl:sameAs :j . [ a owl:AllDifferent ; owl:members (:i :j :k) ] .""")


def test_misc_axiom_needs_two_items():
    reporter = fails("DisjointClasses: A\n")
    assert [(e.code, e.span.line) for e in reporter.errors()] == [("E0109", 3)]


def test_symmetric_axiom_written_in_both_frames_is_one_axiom():
    same("Class: A EquivalentTo: B\nClass: B EquivalentTo: A\n",
         ":A a owl:Class ; owl:equivalentClass :B . :B a owl:Class .")


# ------------------------------------------------------------- annotations

def test_annotations_on_axioms_and_nested_annotations():
    same('Class: A\n  Annotations: Annotations: rdfs:comment "on label" rdfs:label "A"\n'
         '  SubClassOf: Annotations: rdfs:comment "why" B, C\n', """
        :A a owl:Class ; rdfs:label "A" ; rdfs:subClassOf :B, :C .
        _:ax a owl:Axiom ; owl:annotatedSource :A ; owl:annotatedProperty rdfs:label ; owl:annotatedTarget "A" ;
            rdfs:comment "on label" .
        [ a owl:Axiom ; owl:annotatedSource :A ; owl:annotatedProperty rdfs:subClassOf ; owl:annotatedTarget :B ;
          rdfs:comment "why" ] .""")


def test_annotation_on_an_annotation_is_an_owl_annotation():
    same('Annotations: Annotations: rdfs:comment "c" rdfs:label "L"\n', """
        <http://example.org/x> rdfs:label "L" .
        [ a owl:Annotation ; owl:annotatedSource <http://example.org/x> ; owl:annotatedProperty rdfs:label ;
          owl:annotatedTarget "L" ; rdfs:comment "c" ] .""")


# ------------------------------------------------- object versus data property

def test_undeclared_property_with_datatype_filler_is_data():
    graph, _, _ = parse("Class: A SubClassOf: p some (xsd:integer or xsd:string)\n")
    (filler,) = graph.objects(None, OWL.someValuesFrom)
    assert (filler, RDF.type, RDFS.Datatype) in graph  # a data union, not owl:Class


def test_undeclared_property_with_class_filler_is_object():
    graph, _, _ = parse("Class: A SubClassOf: p some (B or C)\n")
    (filler,) = graph.objects(None, OWL.someValuesFrom)
    assert (filler, RDF.type, OWL.Class) in graph


def test_declaration_later_in_the_file_decides():
    graph, _, _ = parse("Class: A SubClassOf: p min 1 (D or E)\nDataProperty: p\nDatatype: D\nDatatype: E\n")
    assert list(graph.objects(None, OWL.onDataRange)) and not list(graph.objects(None, OWL.onClass))


def test_declared_from_imports_decides():
    graph, _, _ = parse("Class: A SubClassOf: p max 1 (D or E)\n",
                        declared={EX + "p": "DataProperty"})
    (range_,) = graph.objects(None, OWL.onDataRange)
    assert (range_, RDF.type, RDFS.Datatype) in graph


# ------------------------------------------------------- the paper's listings

PAPER = """Class: ServeADrink
    SubClassOf:
        ServingFoodOrDrink
        subAction some GraspBottle
        subAction some OpenGripperForHandover
        orderingConstraints value SubEventOrdering1
Individual: SubEventOrdering1
    Types: PartialOrdering-Strict
    Facts: occursBeforeInOrdering GraspBottle
           occursAfterInOrdering OpenGripperForHandover
"""


def test_paper_listing_without_commas_parses_with_warnings():
    graph, _, reporter = parse(PAPER)
    serve = URIRef(EX + "ServeADrink")
    assert len(list(graph.objects(serve, RDFS.subClassOf))) == 4
    assert (URIRef(EX + "SubEventOrdering1"), URIRef(EX + "occursAfterInOrdering"),
            URIRef(EX + "OpenGripperForHandover")) in graph
    assert [(d.code, d.span.line, d.span.col) for d in reporter.diagnostics] == [
        ("W0101", 6, 9), ("W0101", 7, 9), ("W0101", 8, 9), ("W0101", 12, 12)]
    assert "missing ','" in reporter.diagnostics[0].message


def test_paper_listing_equals_the_listing_with_commas():
    with_commas = PAPER.replace("Drink\n        sub", "Drink,\n        sub").replace(
        "Bottle\n        sub", "Bottle,\n        sub").replace("Handover\n        ord", "Handover,\n        ord").replace(
        "GraspBottle\n           occ", "GraspBottle,\n           occ")
    g1, _, r1 = parse(PAPER)
    g2, _, r2 = parse(with_commas)
    assert isomorphic(g1, g2) and r2.diagnostics == [] and len(r1.diagnostics) == 4


def test_juxtaposed_items_on_one_line_are_an_error():
    reporter = fails("Class: A SubClassOf: B C\n")
    (e,) = reporter.errors()
    assert (e.code, e.span.line, e.span.col) == ("E0101", 3, 24)
    assert "found 'C'" in e.message and "','" in e.message


def test_qualified_cardinality_keeps_its_filler_across_lines():
    graph, _, reporter = parse("Class: A SubClassOf:\n  p min 1\n  B\n")
    assert list(graph.objects(None, OWL.onClass)) == [URIRef(EX + "B")] and reporter.diagnostics == []


# --------------------------------------------------------------- errors

def test_expected_a_class_expression_found_and():
    reporter = fails("Class: A SubClassOf: and B\n")
    (e,) = reporter.errors()
    assert (e.code, e.message, e.span) == ("E0101", "expected a class expression, found 'and'",
                                           Span("t.omn", 3, 22, 3, 25))


def test_undefined_prefix_is_named():
    reporter = fails("Class: A SubClassOf: foo:B\n")
    (e,) = reporter.errors()
    assert (e.code, e.span.line, e.span.col) == ("E0103", 3, 22) and "'foo:'" in e.message


def test_undeclared_empty_prefix_for_bare_names():
    reporter = fails("Class: A\n", head="Ontology: <http://example.org/x>\n")
    (e,) = reporter.errors()
    assert (e.code, e.span.line, e.span.col) == ("E0103", 2, 8) and "empty prefix" in e.message


def test_unterminated_string():
    reporter = fails('Class: A Annotations: rdfs:label "oops\n')
    (e,) = reporter.errors()
    assert (e.code, e.span.line, e.span.col) == ("E0102", 3, 34) and "unterminated string" in e.message


def test_unexpected_character():
    reporter = fails("Class: A SubClassOf: B § C\n")
    (e,) = reporter.errors()
    assert (e.code, e.span.col) == ("E0102", 24) and "'§'" in e.message


def test_end_of_file_in_an_expression():
    reporter = fails("Class: A SubClassOf: p some\n")
    (e,) = reporter.errors()
    assert e.code == "E0101" and e.message == "expected a class expression, found end of file"


def test_negative_cardinality():
    reporter = fails("Class: A SubClassOf: p min -1 B\n")
    assert [e.code for e in reporter.errors()] == ["E0110"]


def test_keyword_where_a_name_is_expected():
    reporter = fails("Class: A EquivalentTo: B or\nClass: C\n")
    (e,) = reporter.errors()
    assert (e.span.line, e.span.col, e.message) == (4, 1, "expected a class expression, found 'Class:'")


def test_every_broken_frame_is_reported_and_parsing_recovers():
    body = ("Class: A SubClassOf: and B\n"
            "Class: Good SubClassOf: C\n"
            "Individual: i Facts: p and\n"
            "ObjectProperty: p Characteristics: Sticky\n")
    reporter = Reporter()
    with pytest.raises(Abort):
        parse_manchester("t.omn", HEAD + body, reporter)
    assert [(e.code, e.span.line) for e in reporter.errors()] == [("E0101", 3), ("E0101", 5), ("E0101", 6)]


def test_rendered_gcc_style_with_caret(tmp_path):
    path = tmp_path / "bad.omn"
    path.write_text(HEAD + "Class: A SubClassOf: and B\n")
    reporter = Reporter()
    with pytest.raises(Abort):
        parse_manchester(str(path), path.read_text(), reporter)
    assert reporter.render() == (f"{path}:3:22: error: expected a class expression, found 'and' [E0101]\n"
                                 "  Class: A SubClassOf: and B\n"
                                 "                       ^~~\n")


def test_swrl_rules_are_rejected_and_the_rest_checked():
    reporter = fails("Rule: A(?x) -> B(?x)\nClass: C SubClassOf: and\n")
    assert [(e.code, e.span.line) for e in reporter.errors()] == [("E0107", 3), ("E0101", 4)]


def test_deep_nesting_is_a_diagnostic_not_a_crash():
    reporter = fails("Class: A SubClassOf: " + "p some (" * 5000 + "B" + ")" * 5000 + "\n")
    assert [e.code for e in reporter.errors()] == ["E0108"]


# ------------------------------------------------------------------ spans

def test_spans_of_entities_blank_nodes_and_axioms():
    body = "Class: B\nClass: A\n  SubClassOf: p some B\n"
    graph, spans, _ = parse(body)
    a, b = URIRef(EX + "A"), URIRef(EX + "B")
    assert spans[a] == Span("t.omn", 4, 8, 4, 9)           # its frame
    assert spans[b] == Span("t.omn", 3, 8, 3, 9)           # its frame, not its later mention
    assert spans[URIRef(EX + "p")] == Span("t.omn", 5, 15, 5, 16)  # first mention: no frame
    (r,) = graph.objects(a, RDFS.subClassOf)
    assert spans[r] == Span("t.omn", 5, 15, 5, 23)         # the restriction
    assert spans[(a, RDFS.subClassOf, r)] == spans[r]      # the axiom's main triple


def test_blank_node_ids_are_deterministic_and_per_file():
    g1, _, _ = parse("Class: A SubClassOf: p some B\n")
    g2, _, _ = parse("Class: A SubClassOf: p some B\n")
    g3, _, _ = parse("Class: A SubClassOf: p some C\n")
    assert sorted(g1) == sorted(g2)
    assert {n for t in g1 for n in t if n.__class__.__name__ == "BNode"}.isdisjoint(
        {n for t in g3 for n in t if n.__class__.__name__ == "BNode"})


def test_deeply_nested_annotations_are_a_diagnostic():
    reporter = fails("Annotations: " + "Annotations: " * 3000 + 'rdfs:comment "x" ' * 3001 + "\n")
    assert [e.code for e in reporter.errors()] == ["E0108"]


def test_ill_typed_literal_is_a_warning_not_a_traceback(capsys):
    _, _, reporter = parse('Individual: i Facts: p "abc"^^xsd:integer\n')
    assert [(d.code, d.span.line, d.span.col) for d in reporter.diagnostics] == [("W0105", 3, 24)]
    assert capsys.readouterr().err == ""


def test_anonymous_individual_has_a_span():
    graph, spans, _ = parse("Individual: _:a Types: A\n")
    (a,) = graph.subjects(RDF.type, URIRef(EX + "A"))
    assert spans[a] == Span("t.omn", 3, 13, 3, 16)


# ------------------------------------------------------------ through the CLI

def test_cli_reports_every_error_and_exits_1(cli, tmp_path):
    path = tmp_path / "bad.omn"
    path.write_text(HEAD + "Class: A SubClassOf: and B\nClass: C SubClassOf: nope:D\n")
    result = cli(str(path), "--emit", "turtle")
    assert result.status == 1 and result.out == ""
    assert f"{path}:3:22: error: expected a class expression, found 'and' [E0101]" in result.err
    assert f"{path}:4:22: error: undefined prefix 'nope:'" in result.err
    assert "Traceback" not in result.err


def test_cli_paper_listing_converts_with_warnings(cli, tmp_path):
    path = tmp_path / "paper.omn"
    path.write_text(HEAD + PAPER)
    result = cli(str(path), "--emit", "turtle")
    assert result.status == 0
    assert result.err.count("warning: missing ','") == 3  # the fourth: "and 1 more like this"
    assert f"{path}: ... and 1 more like this [W0101]" in result.err
    graph = Graph().parse(data=result.out, format="turtle")
    assert (URIRef(EX + "ServeADrink"), RDFS.subClassOf, URIRef(EX + "ServingFoodOrDrink")) in graph


def test_keyword_without_colon_gets_a_hint_and_diagnostics_are_in_file_order():
    reporter = fails("Class: F EquivalentTo: {a, 3}\nClass: A SubClassOf B\n")
    assert [(e.code, e.span.line) for e in reporter.errors()] == [("E0106", 3), ("E0101", 4)]
    assert reporter.errors()[1].notes == ("did you mean `SubClassOf:`? keywords end with a colon",)


def test_ontology_header_may_be_left_out():
    graph, _, reporter = parse("Class: A\n", head="Prefix: : <http://example.org/x#>\n")
    assert set(graph) == {(URIRef(EX + "A"), RDF.type, OWL.Class)} and reporter.diagnostics == []


# ------------------------------------------------------- parses share no state

def test_two_parses_in_two_threads_give_what_one_after_the_other_gives():
    """Each parse has its own parser, transformer and document: two files
    parsed at once in two threads (one with errors, W0101 and prefixes of
    its own) give the graphs, spans and diagnostics they give one at a time."""
    import threading

    inputs = [
        ("good.omn", HEAD + PAPER + "".join(f"Class: C{i} SubClassOf: p some (A{i} and not B{i})\n"
                                            for i in range(300))),
        ("bad.omn", "Prefix: o: <http://example.org/other#>\nOntology: <http://example.org/o>\n"
                    + "".join(f"Class: o:D{i} SubClassOf: o:q some\nIndividual: o:i{i} Facts: o:r o:j{i}\n"
                              for i in range(300))),
    ]

    def parse_one(path, text):
        reporter = Reporter()
        try:
            graph, spans = parse_manchester(path, text, reporter)
            result = (sorted(graph), sorted(graph.namespaces()), spans)
        except Abort:
            result = None
        return result, [(d.code, d.message, d.span) for d in reporter.diagnostics]

    alone = [parse_one(*case) for case in inputs]
    at_once: list = [None, None]
    start = threading.Barrier(2)

    def worker(i):
        start.wait()
        at_once[i] = parse_one(*inputs[i])

    threads = [threading.Thread(target=worker, args=(i,)) for i in range(2)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert at_once == alone
    assert alone[0][0] is not None and alone[1][0] is None  # the first parses, the second reports errors
    assert {code for code, _, _ in alone[0][1]} == {"W0101"} and len(alone[1][1]) == 300


# ------------------------------------------------------------------ spans

PIECES = ["and", "or", "only", "Class:", "SubClassOf:", "a:b", ":", "_:x", "-1", "+2.5", "3e4f", "12",
          "<http://x/y>", '"s\\"t"', '"a\nb"', '"\n"', "@en-GB", "^^", "#c\n", " ", "\n", "\r\n", "\t", ",",
          "(", ")", "{", "}", "<=", "é", "名前", "Functional", "\ufeff"]


@pytest.mark.slow
@settings(max_examples=200, deadline=None)
@given(st.lists(st.sampled_from(PIECES), min_size=1, max_size=12).map("".join))
def test_a_span_has_the_lines_and_columns_lark_counts(text):
    """`Document.offsets_span` (what every diagnostic and node span is made
    with) agrees with lark's own line counter on every token, multi-line
    strings and CRLF included."""
    from recompile.compiler.frontend.manchester import parser

    doc = Document("t.omn", text, Reporter())
    try:
        tokens = list(parser().lex(text, dont_ignore=True))
    except Exception:  # lark stops at the first character it cannot lex: the tokens so far count
        tokens = []
    for tok in tokens:
        assert doc.offsets_span(tok.start_pos, tok.end_pos) == Span(
            "t.omn", tok.line, tok.column, tok.end_line, tok.end_column)


def test_spans_count_newlines_only_and_end_just_past_the_text():
    doc = Document("p", "ab\r\ncd\n\nxyz\x0cq", Reporter())
    assert doc.offsets_span(8, 13) == Span("p", 4, 1, 4, 6)
    assert doc.offsets_span(1, 9) == Span("p", 1, 2, 4, 2)
    assert doc.offsets_span(0, 4) == Span("p", 1, 1, 2, 1)  # ending with its newline: at the next line's start
