"""kb/index.py: what find reads of an entry, computed from its graph."""
from __future__ import annotations

import pyoxigraph
import pytest
from rdflib import Graph

from support import CORPUS, ROOT
from recompile.compiler.diagnostics import Reporter
from recompile.compiler.frontend import load
from recompile.kb.layout import KB, META
from recompile.kb.index import Address, class_local_name, index_of, index_quads, label_key

KR = "http://knowrob.org/kb/knowrob.owl#"
OWL = CORPUS / "roboearth/re_ontology/owl"


def own(path) -> Graph:
    return load(str(path), [], Reporter()).own


def turtle(text: str) -> Graph:
    prefixes = ("@prefix : <http://example.org/r#> . @prefix owl: <http://www.w3.org/2002/07/owl#> . "
                f"@prefix rdfs: <http://www.w3.org/2000/01/rdf-schema#> . @prefix k: <{KR}> .\n")
    return Graph().parse(data=prefixes + text, format="turtle")


@pytest.mark.parametrize("text, key", [("serve a drink", "serve a drink"), ("  Serve   a\tDRINK \n", "serve a drink"),
                                       ("STRASSE", "strasse"), ("Straße", "strasse"), ("Cafe\u0301", "café")])
def test_labels_compare_folded(text, key):
    assert label_key(text) == key


@pytest.mark.corpus
@pytest.mark.parametrize("path", [OWL / "serve_drink_new.owl", OWL / "serve_drink.owl",
                                  CORPUS / "knowrob/knowrob_actions/owl/serve_drink.owl",
                                  CORPUS / "knowrob@a1773154/knowrob_actions/owl/serve_drink.owl",
                                  ROOT / "recipes/serve_a_drink.owl"])
def test_every_eras_serve_drink_is_labelled_and_acts_on_the_bottle(path):
    index = index_of(own(path))
    assert "serve a drink" in index.labels
    assert any(class_local_name(a) == "ServeADrink" for a in index.actions)
    # The KnowRob-era files state the bottle as deviceUsed and the gripper as
    # objectActedOn on their grasp step; the index reads it as plan.py does.
    assert KR + "DrinkingBottle" in index.acts_on
    assert KR + "HolderGripper" not in index.acts_on


@pytest.mark.corpus
def test_a_recipes_steps_are_not_its_top_level_classes():
    index = index_of(own(CORPUS / "knowrob@a1773154/knowrob_actions/owl/pancake-making.owl"))
    assert [class_local_name(a) for a in index.actions] == ["MakingPancakes"]


@pytest.mark.corpus
def test_the_ias_room_address_is_read_up_the_chain():
    (address,) = index_of(own(OWL / "ias_hospital_room.owl")).addresses
    assert address == Address(room=("3001",), floor=("3",), street_number=("45",), street=("karlstrasse",),
                              city=("muenchen", "munich"), room_type=(KR + "RoomInAConstruction",))


@pytest.mark.corpus
def test_a_chain_stated_from_the_part_up_is_read_too():
    # map_hospital_room.owl: `Room properPhysicalParts Level` (the part names its whole)
    (address,) = index_of(own(OWL / "map_hospital_room.owl")).addresses
    assert (address.room, address.floor, address.street, address.room_type) == (
        ("3001",), ("3",), ("karlstrasse",), (KR + "HospitalRoom",))


def test_objects_in_a_map_have_no_address_and_sibling_rooms_are_not_mixed():
    g = turtle("""
        :b a k:Building ; k:streetNumber "7" ; k:properPhysicalParts :f1 .
        :f1 k:floorNumber "1" ; k:properPhysicalParts :r1, :r2 .
        :r1 k:roomNumber "101" ; k:describedInMap :m1 .
        :r2 k:roomNumber "102" ; k:describedInMap :m2 .
        :bottle k:describedInMap :m1 .""")
    rooms = sorted((a.room, a.floor, a.street_number) for a in index_of(g).addresses)
    assert rooms == [(("101",), ("1",), ("7",)), (("102",), ("1",), ("7",))]


def test_cycles_in_the_part_chain_end():
    g = turtle(""":a k:properPhysicalParts :b . :b k:properPhysicalParts :a ; k:roomNumber "1" ; k:describedInMap :m .""")
    assert [a.room for a in index_of(g).addresses] == [("1",)]


@pytest.mark.corpus
def test_object_models_index_what_they_model_and_their_label():
    index = index_of(own(OWL / "cabinet_model.owl"))
    assert index.model_for == ("http://www.roboearth.org/kb/roboearth.owl#IkeaExpedit2x4",)
    assert index.actions == () and index.addresses == ()


def test_subclass_edges_between_named_classes_only():
    g = turtle(""":A rdfs:subClassOf :B, [ a owl:Restriction ; owl:onProperty k:p ; owl:someValuesFrom :C ] .""")
    assert index_of(g).subclasses == (("http://example.org/r#A", "http://example.org/r#B"),)


def test_quads_carry_what_the_file_says_as_data():
    g = turtle(''':R rdfs:subClassOf k:Action, [ a owl:Restriction ; owl:onProperty k:subAction ; owl:someValuesFrom :S ] ;
                  rdfs:label "x\\" } ; DROP ALL ; \\n é" .''')
    store = pyoxigraph.Store()
    store.update("INSERT DATA { GRAPH <urn:other> { <urn:a> <urn:b> <urn:c> } }")
    store.update(f"INSERT DATA {{ {index_quads(index_of(g), 'urn:recompile:kb:recipe/r.x/v1')} }}")
    keys = [s["k"].value for s in store.query(f"SELECT ?k WHERE {{ GRAPH <{META}> {{ ?v <{KB}labelKey> ?k }} }}")]
    assert keys == ['x" } ; drop all ; é']
    assert len(store) == 1 + 5  # the other graph is intact; label, action, 1 edge and 2 local names
