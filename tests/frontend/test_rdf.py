"""RDF inputs: format from content, every bad input a located diagnostic, spans."""
from __future__ import annotations

import pytest
from rdflib import OWL, RDF, RDFS, BNode, URIRef

from recompile.compiler.diagnostics import Abort, Reporter
from recompile.compiler.frontend.imports import parse_file
from recompile.compiler.frontend.rdf import sniff

EX = "http://example.org/onto#"

XML = """<?xml version="1.0"?>
<!DOCTYPE rdf:RDF [
    <!ENTITY ex "http://example.org/onto#" >
    <!ENTITY owl "http://www.w3.org/2002/07/owl#" >
]>
<rdf:RDF xmlns:rdf="http://www.w3.org/1999/02/22-rdf-syntax-ns#"
         xmlns:rdfs="http://www.w3.org/2000/01/rdf-schema#"
         xmlns:owl="http://www.w3.org/2002/07/owl#"
         xml:base="http://example.org/onto">
  <owl:Ontology rdf:about=""/>
  <owl:Class rdf:about="&ex;Recipe">
    <rdfs:subClassOf>
      <owl:Restriction>
        <owl:onProperty rdf:resource="&ex;subAction"/>
        <owl:someValuesFrom rdf:resource="&ex;Step"/>
      </owl:Restriction>
    </rdfs:subClassOf>
  </owl:Class>
  <owl:Class rdf:ID="Step"/>
  <rdf:Description rdf:nodeID="n1">
    <rdfs:label>anonymous</rdfs:label>
  </rdf:Description>
  <owl:Thing rdf:about="#order1"><rdfs:seeAlso rdf:nodeID="n1"/></owl:Thing>
</rdf:RDF>
"""


def write(tmp_path, name, data):
    p = tmp_path / name
    (p.write_bytes if isinstance(data, bytes) else p.write_text)(data)
    return str(p)


def parse(path):
    r = Reporter()
    try:
        return parse_file(path, r), r
    except Abort:
        return None, r


@pytest.mark.parametrize("text, fmt", [
    ('<?xml version="1.0"?>\n<rdf:RDF/>', "xml"),
    ("<!DOCTYPE rdf:RDF [ ]>\n<rdf:RDF/>", "xml"),
    ('<rdf:RDF xmlns:rdf="http://www.w3.org/1999/02/22-rdf-syntax-ns#"/>', "xml"),
    ("\ufeff  <?xml version='1.0'?><x/>", "xml"),
    ("@prefix : <http://e/> .\n:a :b :c .", "turtle"),
    ("# a comment\nPREFIX : <http://e/>\n:a :b :c .", "turtle"),
    ("<http://e/a> <http://e/b> <http://e/c> .\n", "turtle"),   # N-Triples
    ("_:x <http://e/b> \"y\" .", "turtle"),
    ("Prefix: : <http://e/>\nClass: :A", "manchester"),
    ("## comment\nOntology: <http://e/>", "manchester"),
])
def test_format_is_found_from_content_not_extension(text, fmt):
    assert sniff(text) == fmt


def test_rdfxml_with_doctype_entities_loads(tmp_path):
    (graph, _), r = parse(write(tmp_path, "onto.owl.in", XML))
    assert not r.diagnostics
    assert (URIRef(EX + "Recipe"), RDF.type, OWL.Class) in graph
    assert (URIRef("http://example.org/onto"), RDF.type, OWL.Ontology) in graph


def test_spans_locate_about_id_nodeid_and_restrictions(tmp_path):
    (graph, spans), _ = parse(write(tmp_path, "onto.owl", XML))
    assert (spans[URIRef(EX + "Recipe")].line, spans[URIRef(EX + "Recipe")].col) == (11, 3)
    assert spans[URIRef(EX + "Step")].line == 19            # rdf:ID
    assert spans[URIRef(EX + "order1")].line == 23          # rdf:about="#order1"
    restriction = graph.value(URIRef(EX + "Recipe"), RDFS.subClassOf)
    assert isinstance(restriction, BNode)
    assert (spans[restriction].line, spans[restriction].col) == (13, 7)   # the <owl:Restriction> itself
    (labelled,) = graph.subjects(RDFS.label, None)
    assert spans[labelled].line == 20                       # rdf:nodeID="n1"


def test_turtle_spans_and_ntriples(tmp_path):
    ttl = "@prefix : <http://e/> .\n\n:a :p [ :q 1 ] .\n  :b :p :c .\n"
    (graph, spans), r = parse(write(tmp_path, "x.owl", ttl))
    assert not r.diagnostics
    assert (spans[URIRef("http://e/a")].line, spans[URIRef("http://e/a")].col) == (3, 1)
    assert (spans[URIRef("http://e/b")].line, spans[URIRef("http://e/b")].col) == (4, 3)
    inner = graph.value(URIRef("http://e/a"), URIRef("http://e/p"))
    assert (spans[inner].line, spans[inner].col) == (3, 7)
    (nt, _), r = parse(write(tmp_path, "y.owl", "<http://e/a> <http://e/b> \"x\" .\n"))
    assert len(nt) == 1 and not r.diagnostics


@pytest.mark.parametrize("data, where, message", [
    ('<?xml version="1.0"?>\n<rdf:RDF xmlns:rdf="http://www.w3.org/1999/02/22-rdf-syntax-ns#">\n  <a>\n</rdf:RDF>\n',
     (4, 3), "mismatched tag"),
    ('<?xml version="1.0"?>\n<!DOCTYPE rdf:RDF [ <!ENTITY a "x"> ]>\n<rdf:RDF xmlns:rdf="http://www.w3.org/1999/'
     '02/22-rdf-syntax-ns#">\n <rdf:Description rdf:about="&b;c"/>\n</rdf:RDF>\n', (4, 2), "undefined entity"),
    ("@prefix : <http://e/> .\n:a :b :c .\n:a :b \"x\n", (3, 9), "newline found in string literal"),
    ("<http://e/a> <http://e/b> <http://e/c> .\n<http://e/a> <http://e/b> .\n", (2, 26), "objectList expected"),
])
def test_bad_rdf_is_located(tmp_path, data, where, message):
    path = write(tmp_path, "bad.owl", data)
    result, r = parse(path)
    assert result is None
    (d,) = r.errors()
    assert d.code == "E0001" and (d.span.line, d.span.col) == where, d
    assert message in d.message
    assert "Traceback" not in r.render()


def test_unreadable_inputs(tmp_path):
    cases = {
        str(tmp_path / "missing.owl"): ("E0002", "cannot read file: No such file or directory"),
        str(tmp_path): ("E0002", "cannot read file: Is a directory"),
        write(tmp_path, "empty.owl", "  \n\n"): ("E0004", "empty file"),
        write(tmp_path, "binary.owl", b"\x7fELF\x02\x01\x00\x00\x00"): ("E0003", "not a text file"),
        write(tmp_path, "latin1.ttl", "@prefix : <http://e/> .\n:a :b \"caf\xe9\" .".encode("latin-1")):
            ("E0003", "not UTF-8"),
    }
    for path, (code, message) in cases.items():
        result, r = parse(path)
        assert result is None
        (d,) = r.errors()
        assert d.code == code and message in d.message, (path, d)
        assert d.span.path == path
    # a problem of the whole file is the file's, at no line: `PATH: error: ...` (docs/cli.md, "Exit status")
    _, r = parse(str(tmp_path / "missing.owl"))
    assert r.render().startswith(f"{tmp_path / 'missing.owl'}: error: cannot read file")
    _, r = parse(str(tmp_path / "latin1.ttl"))
    assert str(r.errors()[0].span).endswith("latin1.ttl:2:11")


def test_xml_declared_encoding_is_honoured(tmp_path):
    data = ('<?xml version="1.0" encoding="ISO-8859-1"?>\n<rdf:RDF xmlns:rdf="http://www.w3.org/1999/02/22-rdf-'
            'syntax-ns#" xmlns:rdfs="http://www.w3.org/2000/01/rdf-schema#">\n<rdf:Description rdf:about="http://e/a">'
            '<rdfs:label>caf\xe9</rdfs:label></rdf:Description></rdf:RDF>\n').encode("latin-1")
    (graph, _), r = parse(write(tmp_path, "l1.owl", data))
    assert str(graph.value(URIRef("http://e/a"), RDFS.label)) == "caf\xe9"


def test_ill_typed_literals_warn_without_a_traceback(tmp_path, capfd):
    path = write(tmp_path, "t.ttl", '@prefix : <http://e/> .\n\n  :a :b "x"^^<http://www.w3.org/2001/XMLSchema#integer> .\n')
    (graph, _), r = parse(path)
    (w,) = r.diagnostics
    assert w.code == "W0004" and (w.span.line, w.span.col) == (3, 3)
    assert '"x"^^xsd:integer' in w.message
    assert len(graph) == 1                       # kept as written
    assert "Traceback" not in capfd.readouterr().err
