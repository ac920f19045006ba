"""kb/find.py: the corpus and the bundled files stored, then found
the ways RoboEarth's robots found them."""
from __future__ import annotations

from pathlib import Path

import pytest

from kb_support import recipe_identifier, recipe_text
from support import CORPUS, ROOT
from recompile.compiler.diagnostics import Reporter
from recompile.kb import open_kb
from recompile.kb.prepare import UploadOptions, prepare
from recompile.kb.find import BadCriterion, Criteria, find

IAS_ROOM = {"ias_hospital_room.owl", "ias_hospital_room_2D_occupancy_map.owl", "ias_hospital_room_octomap.owl",
            "ias_hospital_room_vslam_map.owl", "ias_hospital_room_with_objects.owl", "map_hospital_room.owl"}
ROOM_3001 = IAS_ROOM | {"hospital_room.owl"}  # the bundled world mirrors the IAS room
FMI_ROOM = {"fmi_hospital_room.owl", "fmi_hospital_room_2D_occupancy_map.owl", "fmi_hospital_room_octomap.owl",
            "fmi_hospital_room_vslam_map.owl"}
SERVE_DRINK = {"knowrob/knowrob_actions/owl/serve_drink.owl", "knowrob@a1773154/knowrob_actions/owl/serve_drink.owl",
               "roboearth/re_ontology/owl/serve_drink.owl", "roboearth/re_ontology/owl/serve_drink_new.owl",
               "recipes/serve_a_drink.owl"}
HOSTILE = ['"', "'", '"} ; DROP ALL ; {"', "}", ";", "DROP ALL", "a\nb", "\\", "\\u0022", "é ü 漢字", "{ ?s ?p ?o }",
           '") } } ; CLEAR ALL ; SELECT * { { ("']


class Finder:
    """find over the stored corpus, its answers as the files they came from
    (relative to the corpus or the project)."""

    def __init__(self, corpus_kb):
        self.store = corpus_kb.store
        self.file = {u.new.id: u.path for u in corpus_kb.uploads if u.new is not None}

    def found(self, c: Criteria):
        return find(self.store, c)

    def files(self, c: Criteria) -> set[str]:
        out = set()
        for f in self.found(c):
            path = self.file[f.id]
            out.add(str(path.relative_to(ROOT if ROOT in path.parents else CORPUS)))
        return out

    def names(self, c: Criteria) -> set[str]:
        return {Path(f).name for f in self.files(c)}


@pytest.fixture
def kb(corpus_kb):
    return Finder(corpus_kb)


def test_the_map_of_room_3001_is_the_ias_hospital_rooms(kb):
    assert kb.names(Criteria(room="3001")) == ROOM_3001


def test_room_03_07_011_is_the_fmi_one(kb):
    assert kb.names(Criteria(room="03.07.011")) == FMI_ROOM


def test_the_recipe_labelled_serve_a_drink_in_any_case_and_spacing(kb):
    assert kb.files(Criteria(label="serve a drink")) == SERVE_DRINK
    assert kb.found(Criteria(label="  Serve A\tDrink ")) == kb.found(Criteria(label="serve a drink"))
    assert kb.found(Criteria(label="serve a")) == []  # a whole label, not a part of one


@pytest.mark.parametrize("action, obj", [("ServingFoodOrDrink", "DrinkingBottle"),
                                         ("knowrob:ServingFoodOrDrink", "knowrob:DrinkingVessel"),
                                         ("<http://knowrob.org/kb/knowrob.owl#CarryingWhileLocomoting>",
                                          "http://knowrob.org/kb/knowrob.owl#FoodVessel")])
def test_a_serving_task_acting_on_a_bottle_finds_the_serving_recipes_of_every_era(kb, action, obj):
    # The recipes' own classes specialise the ones asked for: ServeADrink ⊑
    # (roboearth:)ServingFoodOrDrink ⊑ knowrob:ServingFoodOrDrink ⊑
    # CarryingWhileLocomoting, across the stored knowrob.owl and roboearth.owl.
    assert kb.files(Criteria(action=action, object=obj)) == SERVE_DRINK


def test_the_object_narrows_and_the_action_alone_does_not(kb):
    assert kb.found(Criteria(action="ServingFoodOrDrink", object="Cup")) == []
    pancakes = kb.files(Criteria(action="knowrob:PreparingFoodOrDrink"))
    assert pancakes == {"knowrob@a1773154/knowrob_actions/owl/pancake-making.owl",
                        "knowrob/knowrob_actions/owl/pancake-making.owl.in"}
    assert kb.files(Criteria(object="knowrob:Egg-Chickens")) == pancakes | {"knowrob/mod_srdl/owl/ChocolateCakeBaking.owl.in"}


def test_the_model_for_the_cabinet(kb):
    assert kb.names(Criteria(model_for="IkeaExpedit2x4")) == {"cabinet_model.owl"}
    # A model for a class answers the question for its superclasses too
    # (IkeaExpedit2x4 ⊑ Cabinet-PieceOfFurniture); one model may be for several.
    assert kb.names(Criteria(model_for="knowrob:Cabinet-PieceOfFurniture")) == {"cabinet_model.owl"}
    assert kb.names(Criteria(model_for="knowrob:Cup")) == kb.names(Criteria(model_for="knowrob:Plate")) == {"object_model.owl"}


def test_address_criteria_combine(kb):
    karlstrasse = kb.found(Criteria(room="3001", floor="3", street_number="45", street="KARLSTRASSE", city="Munich"))
    # ias_hospital_room_with_objects.owl names its room knowrob:Room7635 while
    # its floor holds #Room7635: that room is on no floor, in no street.
    assert {Path(kb.file[f.id]).name for f in karlstrasse} == ROOM_3001 - {"ias_hospital_room_with_objects.owl"}
    assert kb.names(Criteria(city="Garching", room_type="RoomInAConstruction")) == FMI_ROOM
    hospital_rooms = {"map_hospital_room.owl", "hospital_room.owl", "ias_hospital_room_octomap.owl",
                      "ias_hospital_room_vslam_map.owl", "ias_hospital_room_2D_occupancy_map.owl",
                      "fmi_hospital_room_vslam_map.owl"}
    assert kb.names(Criteria(room_type="knowrob:HospitalRoom")) == hospital_rooms
    assert kb.found(Criteria(room="3001", city="Garching")) == []


def test_criteria_of_every_kind_combine(kb):
    assert kb.files(Criteria(label="serve a drink", action="ServingFoodOrDrink", prefix="servingfoodordrink.")) == (
        SERVE_DRINK)
    assert kb.files(Criteria(label="serve a drink", model_for="IkeaExpedit2x4")) == set()


def test_an_identifier_prefix_as_re_comms_search(kb):
    everything = sorted(e.id for e in kb.store.list())
    for prefix in ("servingfoodordrink.", "cabinet.", "s", "SERVINGFOODORDRINK.serveadrink"):
        expected = [i for i in everything if i.startswith(prefix.lower())]
        assert expected and [f.id for f in kb.found(Criteria(prefix=prefix))] == expected
    assert kb.found(Criteria(prefix="no-such-class.")) == []


@pytest.mark.parametrize("text", HOSTILE)
def test_no_argument_reaches_the_query_as_text(kb, text):
    before = kb.store.select('SELECT (COUNT(*) AS ?n) WHERE { GRAPH ?g { ?s ?p ?o } }')[0]['n']
    for c in (Criteria(label=text), Criteria(room=text), Criteria(prefix=text), Criteria(street=text),
              Criteria(city=text, floor=text, street_number=text)):
        assert kb.found(c) == []
    for c in (Criteria(action=text), Criteria(object=text), Criteria(model_for="knowrob:" + text),
              Criteria(room_type=f"<http://x/{text}>")):
        try:
            assert kb.found(c) == []
        except BadCriterion:
            pass
    assert kb.store.select('SELECT (COUNT(*) AS ?n) WHERE { GRAPH ?g { ?s ?p ?o } }')[0]['n'] == before


@pytest.mark.parametrize("name", ["ServingFoodOrDrink }", "a b", "x:Y", "<http://a b>", "knowrob:", ""])
def test_a_class_name_that_is_no_name_is_refused(kb, name):
    with pytest.raises(BadCriterion):
        kb.found(Criteria(action=name))


def test_no_criterion_is_refused(kb):
    with pytest.raises(BadCriterion):
        kb.found(Criteria())


# --- the class hierarchy follows uploads, updates and deletions -------------

ONTOLOGY = """@prefix owl: <http://www.w3.org/2002/07/owl#> . @prefix rdfs: <http://www.w3.org/2000/01/rdf-schema#> .
<http://example.org/{name}.owl> a owl:Ontology .
<http://example.org/t#Specific> a owl:Class {edge} .
"""
EDGE = "; rdfs:subClassOf <http://example.org/t#General>"


def store_file(kb, tmp_path, name: str, text: str, identifier: str, update: bool = False):
    path = tmp_path / f"{name}.ttl"
    path.write_text(text, encoding="utf-8")
    new = prepare(str(path), Reporter(), UploadOptions(identifier=identifier, uploader="tests"))
    return kb.update(identifier, new) if update else kb.upload(new)


def test_the_hierarchy_is_the_current_versions_together(kb_location, tmp_path):
    with open_kb(kb_location) as kb:
        hierarchy_follows_writes(kb, tmp_path)


def hierarchy_follows_writes(kb, tmp_path):

    recipe = recipe_text("h1").replace("knowrob:ServingFoodOrDrink", "<http://example.org/t#Specific>")
    store_file(kb, tmp_path, "recipe", recipe, recipe_identifier("h1"))
    general = Criteria(action="<http://example.org/t#General>")
    assert find(kb, general) == []
    store_file(kb, tmp_path, "o1", ONTOLOGY.format(name="o1", edge=EDGE), "ontology.o1")
    store_file(kb, tmp_path, "o2", ONTOLOGY.format(name="o2", edge=EDGE), "ontology.o2")
    assert [f.id for f in find(kb, general)] == [recipe_identifier("h1")]
    kb.delete("ontology.o2")  # o1 still says Specific ⊑ General
    assert [f.id for f in find(kb, general)] == [recipe_identifier("h1")]
    store_file(kb, tmp_path, "o1b", ONTOLOGY.format(name="o1", edge=""), "ontology.o1", update=True)
    assert find(kb, general) == []  # no current version says it any more
    assert [f.id for f in find(kb, Criteria(action="Specific"))] == [recipe_identifier("h1")]
    store_file(kb, tmp_path, "o1c", ONTOLOGY.format(name="o1", edge=EDGE), "ontology.o1", update=True)
    assert [f.id for f in find(kb, general)] == [recipe_identifier("h1")]
    kb.delete(recipe_identifier("h1"))
    assert find(kb, Criteria(action="Specific")) == []
    assert kb.select("SELECT ?a WHERE { GRAPH <urn:recompile:kb:meta> { ?v <urn:recompile:kb:vocab#actionClass> ?a } }") == []
