"""Imports by ontology IRI against the search path; never the network."""
from __future__ import annotations

import os
from pathlib import Path

import pytest
from rdflib import OWL, RDF, URIRef

from recompile.compiler.diagnostics import Abort, Reporter
from recompile.compiler.frontend import load
from recompile.compiler.frontend.imports import BUNDLED, SearchPath, declared_iris, prescan_manchester_imports

RDF_HEAD = ('<?xml version="1.0"?>\n<!DOCTYPE rdf:RDF [ <!ENTITY base "{base}" > ]>\n'
            '<rdf:RDF xmlns:rdf="http://www.w3.org/1999/02/22-rdf-syntax-ns#" '
            'xmlns:owl="http://www.w3.org/2002/07/owl#" xml:base="{base}">\n'
            '  <owl:Ontology rdf:about="{about}">\n{imports}  </owl:Ontology>\n'
            '  <owl:Class rdf:about="{base}#{cls}"/>\n</rdf:RDF>\n')


def rdf_file(path, base, cls, imports=(), about=""):
    lines = "".join(f'    <owl:imports rdf:resource="{i}"/>\n' for i in imports)
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(RDF_HEAD.format(base=base, about=about, imports=lines, cls=cls))
    return str(path)


def loaded(path, dirs=()):
    r = Reporter(verbose=True)
    return load(str(path), list(map(str, dirs)), r), r


def test_import_resolves_by_declared_iri_not_location(tmp_path):
    lib = tmp_path / "lib"
    rdf_file(lib / "deep" / "whatever-name.owl", "http://e.org/base.owl", "Base")
    main = rdf_file(tmp_path / "src" / "main.owl", "http://e.org/main.owl", "Main",
                    imports=["http://e.org/base.owl"])
    onto, r = loaded(main, [lib])
    assert not [d for d in r.diagnostics if d.severity != "note"]
    assert (URIRef("http://e.org/base.owl#Base"), RDF.type, OWL.Class) in onto.graph
    assert (URIRef("http://e.org/base.owl#Base"), RDF.type, OWL.Class) not in onto.own
    assert [os.path.basename(f) for f in onto.files] == ["main.owl", "whatever-name.owl"]


def test_file_and_package_locations_fall_back_to_the_file_name(tmp_path):
    # the real-file quirk: nobody declares the imported IRI, a file of that name exists
    rdf_file(tmp_path / "knowrob_common" / "owl" / "knowrob.owl", "http://knowrob.org/kb/knowrob.owl", "Action")
    rdf_file(tmp_path / "elsewhere" / "knowrob.owl.in", "http://other.org/knowrob.owl", "Other")
    main = rdf_file(tmp_path / "r" / "recipe.owl", "http://e.org/r.owl", "R",
                    imports=["package://knowrob_common/owl/knowrob.owl", "file://@SRDL_PACKAGE_PATH@/owl/srdl2.owl"])
    rdf_file(tmp_path / "srdl" / "srdl2.owl.in", "http://e.org/srdl2-other.owl", "Srdl")
    onto, r = loaded(main, [tmp_path])
    assert (URIRef("http://knowrob.org/kb/knowrob.owl#Action"), RDF.type, OWL.Class) in onto.graph
    assert (URIRef("http://other.org/knowrob.owl#Other"), RDF.type, OWL.Class) not in onto.graph  # fewer segments
    assert (URIRef("http://e.org/srdl2-other.owl#Srdl"), RDF.type, OWL.Class) in onto.graph        # `.in` stripped
    warnings = [d for d in r.diagnostics if d.code == "W1003"]
    assert len(warnings) == 2 and warnings[0].severity == "warning"
    (w,) = [d for d in warnings if "package://" in d.message]  # naming both the IRI and the file
    assert "<package://knowrob_common/owl/knowrob.owl>" in w.message and "knowrob_common/owl/knowrob.owl," in w.message


def test_a_web_iri_never_resolves_to_a_file_that_only_has_its_name(tmp_path):
    rdf_file(tmp_path / "knowrob.owl", "http://knowrob.org/kb/knowrob.owl", "Action")
    main = rdf_file(tmp_path / "recipe.owl", "http://e.org/r.owl", "R",
                    imports=["http://10.255.255.1/some/where/knowrob.owl"])
    onto, r = loaded(main)
    (w,) = [d for d in r.diagnostics if d.severity == "warning"]
    assert w.code == "W0003" and "10.255.255.1" in w.message
    assert onto.files == [main]


def test_a_self_import_is_the_file_itself_warned_once(tmp_path):
    main = rdf_file(tmp_path / "main.owl", "http://e.org/main.owl", "Main", about="http://e.org/main.owl",
                    imports=["http://e.org/main.owl"])
    onto, r = loaded(main)
    assert [d.code for d in r.diagnostics] == ["W0005"]
    assert onto.files == [main]
    omn = tmp_path / "self.omn"
    omn.write_text("Prefix: : <http://e.org/s#>\nOntology: <http://e.org/s.owl>\nImport: <http://e.org/s.owl>\n"
                   "Class: :A\n")
    _, r = loaded(omn)
    assert [d.code for d in r.diagnostics] == ["W0005"]


def test_the_input_folder_is_searched_without_its_subfolders(tmp_path):
    rdf_file(tmp_path / "below" / "base.owl", "http://e.org/base.owl", "Base")
    main = rdf_file(tmp_path / "main.owl", "http://e.org/main.owl", "Main", imports=["http://e.org/base.owl"])
    _, r = loaded(main)
    assert [d.code for d in r.diagnostics] == ["W0003"]
    _, r = loaded(main, [tmp_path])  # an -I folder is searched with its subfolders
    assert not r.diagnostics


def test_missing_import_is_a_warning_naming_the_iri(tmp_path):
    main = rdf_file(tmp_path / "main.owl", "http://e.org/main.owl", "Main", imports=["http://e.org/nowhere.owl"])
    onto, r = loaded(main)
    (w,) = [d for d in r.diagnostics if d.severity == "warning"]
    assert w.code == "W0003" and "<http://e.org/nowhere.owl>" in w.message
    assert str(w.span) == main  # the importing file, at no line
    assert not r.has_errors and onto.files == [main]
    assert str(onto.locate(URIRef("http://e.org/elsewhere#X"))) == main  # unknown: the file, at no line
    line = onto.locate(URIRef("http://e.org/main.owl#Main")).line                # known: its element
    assert '<owl:Class rdf:about="http://e.org/main.owl#Main"/>' in open(main).read().splitlines()[line - 1]


def test_cycles_and_diamonds_load_each_file_once(tmp_path):
    a = rdf_file(tmp_path / "a.owl", "http://e.org/a.owl", "A", imports=["http://e.org/b.owl", "http://e.org/c.owl"])
    rdf_file(tmp_path / "b.owl", "http://e.org/b.owl", "B", imports=["http://e.org/a.owl", "http://e.org/c.owl"])
    rdf_file(tmp_path / "c.owl", "http://e.org/c.owl", "C", imports=["http://e.org/b.owl"])
    onto, r = loaded(a)
    assert sorted(os.path.basename(f) for f in onto.files) == ["a.owl", "b.owl", "c.owl"]
    assert not r.diagnostics


def classes(onto) -> set[str]:
    return {str(s).rsplit("#", 1)[-1] for s in onto.graph.subjects(RDF.type, OWL.Class)}


def warnings(r, code):
    return [d for d in r.diagnostics if d.code == code]


def test_the_importing_files_folder_comes_before_dash_i_old_iris_normalised(tmp_path):
    first, second = tmp_path / "first", tmp_path / "second"
    rdf_file(first / "k.owl", "http://ias.cs.tum.edu/kb/knowrob.owl", "FromFirst")
    rdf_file(second / "k.owl", "http://knowrob.org/kb/knowrob.owl", "FromSecond")
    main = rdf_file(second / "main.owl", "http://e.org/m.owl", "M", imports=["http://knowrob.org/kb/knowrob.owl#"])
    onto, r = loaded(main, [first])
    assert "FromSecond" in classes(onto) and "FromFirst" not in classes(onto)
    [w] = warnings(r, "W1004")  # both named, and the one taken
    assert str(second / "k.owl") in w.message and str(first / "k.owl") in w.message
    assert w.message.endswith(f"using {second / 'k.owl'}")
    onto, r = loaded(main)  # without -I nothing competes
    assert "FromSecond" in classes(onto) and not warnings(r, "W1004")


def test_every_import_looks_beside_its_own_importer_first(tmp_path):
    # main -> lib/a.owl (found under -I) -> b.owl: the b.owl beside a.owl wins
    # over the one beside main.owl and the one in an earlier -I folder.
    lib, earlier = tmp_path / "lib", tmp_path / "earlier"
    rdf_file(lib / "a.owl", "http://e.org/a.owl", "A", imports=["http://e.org/b.owl"])
    rdf_file(lib / "b.owl", "http://e.org/b.owl", "BesideA")
    rdf_file(tmp_path / "src" / "b.owl", "http://e.org/b.owl", "BesideMain")
    rdf_file(earlier / "b.owl", "http://e.org/b.owl", "Earlier")
    main = rdf_file(tmp_path / "src" / "main.owl", "http://e.org/main.owl", "Main", imports=["http://e.org/a.owl"])
    onto, r = loaded(main, [earlier, lib])
    assert {"A", "BesideA"} <= classes(onto) and not {"BesideMain", "Earlier"} & classes(onto)


def test_dash_i_folders_are_searched_in_the_order_given(tmp_path):
    one, two = tmp_path / "one", tmp_path / "two"
    rdf_file(one / "x.owl", "http://e.org/x.owl", "One")
    rdf_file(two / "x.owl", "http://e.org/x.owl", "Two")
    main = rdf_file(tmp_path / "src" / "main.owl", "http://e.org/main.owl", "Main", imports=["http://e.org/x.owl"])
    assert "One" in classes(loaded(main, [one, two])[0])
    onto, r = loaded(main, [two, one])
    assert "Two" in classes(onto)
    [w] = warnings(r, "W1004")
    assert "-I folders in the order given" in " ".join(w.notes)


def test_a_verbatim_copy_or_the_bundled_vocabulary_is_no_conflict(tmp_path):
    one, two = tmp_path / "one", tmp_path / "two"
    rdf_file(one / "x.owl", "http://e.org/x.owl", "Same")
    rdf_file(two / "x.owl", "http://e.org/x.owl", "Same")
    main = rdf_file(tmp_path / "src" / "main.owl", "http://e.org/main.owl", "Main",
                    imports=["http://e.org/x.owl", "http://knowrob.org/kb/knowrob.owl"])
    rdf_file(one / "knowrob.owl", "http://knowrob.org/kb/knowrob.owl", "Mine")  # shadows the bundled one
    onto, r = loaded(main, [one, two])
    assert {"Same", "Mine"} <= classes(onto)
    assert not warnings(r, "W1004")


def test_broken_import_is_reported_once_and_loading_goes_on(tmp_path):
    (tmp_path / "broken.owl").write_text('<?xml version="1.0"?>\n<rdf:RDF xmlns:rdf="http://www.w3.org/1999/'
                                         '02/22-rdf-syntax-ns#" xmlns:owl="http://www.w3.org/2002/07/owl#">\n'
                                         '<owl:Ontology rdf:about="http://e.org/broken.owl"/>\n<oops>\n')
    rdf_file(tmp_path / "other.owl", "http://e.org/other.owl", "Other", about="http://e.org/other.owl",
             imports=["http://e.org/broken.owl"])
    main = rdf_file(tmp_path / "main.owl", "http://e.org/main.owl", "Main",
                    imports=["http://e.org/broken.owl", "http://e.org/other.owl"])
    onto, r = loaded(main)
    (e,) = r.errors()  # once, though two files import it
    assert e.code == "E0001" and e.span.path.endswith("broken.owl") and e.span.line == 4  # the end of the file
    assert [os.path.basename(f) for f in onto.files] == ["main.owl", "other.owl"]


def test_missing_input_aborts(tmp_path):
    with pytest.raises(Abort):
        load(str(tmp_path / "nope.owl"), [], Reporter())


def test_head_scan_finds_iris_of_every_syntax(tmp_path):
    (tmp_path / "a.omn").write_text("Prefix: : <http://e.org/a#>\nOntology: <http://e.org/a.owl>\nClass: :A\n")
    (tmp_path / "b.ttl").write_text("@prefix owl: <http://www.w3.org/2002/07/owl#> .\n@prefix e: <http://e.org/> .\n"
                                    "e:b.owl a owl:Ontology .\n")
    rdf_file(tmp_path / "c.owl", "http://e.org/c.owl", "C", about="#")
    assert declared_iris(str(tmp_path / "a.omn")) == ("http://e.org/a.owl",)
    assert declared_iris(str(tmp_path / "b.ttl")) == ("http://e.org/b.owl",)
    assert declared_iris(str(tmp_path / "c.owl")) == ("http://e.org/c.owl",)
    search = SearchPath([str(tmp_path)])
    assert search.find("http://e.org/c.owl") == str(tmp_path / "c.owl")


def test_bundled_ontology_folder_is_always_searched(tmp_path):
    assert str(BUNDLED) in SearchPath([str(tmp_path)]).dirs
    assert SearchPath([str(tmp_path)]).dirs[0] == str(tmp_path)


def test_manchester_imports_are_loaded_first_and_declare_kinds(tmp_path):
    rdf = ('<?xml version="1.0"?>\n<rdf:RDF xmlns:rdf="http://www.w3.org/1999/02/22-rdf-syntax-ns#" '
           'xmlns:owl="http://www.w3.org/2002/07/owl#" xml:base="http://e.org/kb.owl">\n'
           '  <owl:Ontology rdf:about="http://e.org/kb.owl"/>\n'
           '  <owl:DatatypeProperty rdf:about="http://e.org/kb.owl#width"/>\n</rdf:RDF>\n')
    (tmp_path / "kb.owl").write_text(rdf)
    omn = tmp_path / "recipe.omn"
    omn.write_text("Prefix: kb: <http://e.org/kb.owl#>\nOntology: <http://e.org/recipe.owl>\n"
                   "Import: <http://e.org/kb.owl>\nClass: kb:Box\n    SubClassOf: kb:width exactly 1 xsd:float\n")
    assert prescan_manchester_imports(omn.read_text()) == ["http://e.org/kb.owl"]
    onto, r = loaded(omn)
    assert not r.has_errors, r.render()
    restriction = onto.own.value(URIRef("http://e.org/kb.owl#Box"), URIRef("http://www.w3.org/2000/01/rdf-schema#subClassOf"))
    # known as a data property from the import: a qualified *data* cardinality
    assert onto.own.value(restriction, OWL.onDataRange) is not None
    assert [os.path.basename(f) for f in onto.files] == ["recipe.omn", "kb.owl"]


def test_loaded_graphs_are_the_file_alone_and_the_file_merged_with_its_imports():
    """`own` is what parsing the file alone gives; `graph` that, merged with
    its imports (here the bundled base vocabulary) by rdflib."""
    from rdflib import Graph

    from recompile.compiler.frontend.manchester import parse_manchester

    root = Path(__file__).resolve().parents[2]
    path = root / "recipes" / "serve_a_drink.owl"
    onto = load(str(path), [], Reporter())
    assert [Path(f).name for f in onto.files] == ["serve_a_drink.owl", "knowrob-base.omn"]
    alone, _ = parse_manchester(str(path), path.read_text(encoding="utf-8"), Reporter())
    assert set(onto.own) == set(alone) and len(onto.own) == len(alone)
    assert sorted(onto.own.namespaces()) == sorted(alone.namespaces())
    base = root / "ontology" / "knowrob-base.omn"
    imported, _ = parse_manchester(str(base), base.read_text(encoding="utf-8"), Reporter())
    expected = Graph()
    expected += alone
    expected += imported
    assert set(onto.graph) == set(expected) and len(onto.graph) == len(expected)
