"""compiler/kb/find.py: the corpus and the bundled files stored, then found
the ways RoboEarth's robots found them."""
from __future__ import annotations

from pathlib import Path

import pytest

from recompile.compiler.kb.find import BadCriterion, Criteria, find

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


def files(found) -> set[str]:
    return {f.description for f in found}


@pytest.fixture
def kb(corpus_kb):
    return corpus_kb


def names(found) -> set[str]:
    return {Path(f.description).name for f in found}


def test_the_map_of_room_3001_is_the_ias_hospital_rooms(kb):
    assert names(find(kb, Criteria(room="3001"))) == ROOM_3001


def test_room_03_07_011_is_the_fmi_one(kb):
    assert names(find(kb, Criteria(room="03.07.011"))) == FMI_ROOM


def test_the_recipe_labelled_serve_a_drink_in_any_case_and_spacing(kb):
    assert files(find(kb, Criteria(label="serve a drink"))) == SERVE_DRINK
    assert find(kb, Criteria(label="  Serve A\tDrink ")) == find(kb, Criteria(label="serve a drink"))
    assert find(kb, Criteria(label="serve a")) == []  # a whole label, not a part of one


@pytest.mark.parametrize("action, obj", [("ServingFoodOrDrink", "DrinkingBottle"),
                                         ("knowrob:ServingFoodOrDrink", "knowrob:DrinkingVessel"),
                                         ("<http://knowrob.org/kb/knowrob.owl#CarryingWhileLocomoting>",
                                          "http://knowrob.org/kb/knowrob.owl#FoodVessel")])
def test_a_serving_task_acting_on_a_bottle_finds_the_serving_recipes_of_every_era(kb, action, obj):
    # The recipes' own classes specialise the ones asked for: ServeADrink ⊑
    # (roboearth:)ServingFoodOrDrink ⊑ knowrob:ServingFoodOrDrink ⊑
    # CarryingWhileLocomoting, across the stored knowrob.owl and roboearth.owl.
    assert files(find(kb, Criteria(action=action, object=obj))) == SERVE_DRINK


def test_the_object_narrows_and_the_action_alone_does_not(kb):
    assert find(kb, Criteria(action="ServingFoodOrDrink", object="Cup")) == []
    pancakes = files(find(kb, Criteria(action="knowrob:PreparingFoodOrDrink")))
    assert pancakes == {"knowrob@a1773154/knowrob_actions/owl/pancake-making.owl"}
    assert files(find(kb, Criteria(object="knowrob:Egg-Chickens"))) == pancakes


def test_the_model_for_the_cabinet(kb):
    assert names(find(kb, Criteria(model_for="IkeaExpedit2x4"))) == {"cabinet_model.owl"}
    assert names(find(kb, Criteria(model_for="knowrob:Cup"))) == {"object_model.owl"}


def test_address_criteria_combine(kb):
    karlstrasse = find(kb, Criteria(room="3001", floor="3", street_number="45", street="KARLSTRASSE", city="Munich"))
    # ias_hospital_room_with_objects.owl names its room knowrob:Room7635 while
    # its floor holds #Room7635: that room is on no floor, in no street.
    assert names(karlstrasse) == ROOM_3001 - {"ias_hospital_room_with_objects.owl"}
    assert names(find(kb, Criteria(city="Garching", room_type="RoomInAConstruction"))) == FMI_ROOM
    hospital_rooms = {"map_hospital_room.owl", "hospital_room.owl", "ias_hospital_room_octomap.owl",
                      "ias_hospital_room_vslam_map.owl", "ias_hospital_room_2D_occupancy_map.owl",
                      "fmi_hospital_room_vslam_map.owl"}
    assert names(find(kb, Criteria(room_type="knowrob:HospitalRoom"))) == hospital_rooms
    assert find(kb, Criteria(room="3001", city="Garching")) == []


def test_criteria_of_every_kind_combine(kb):
    both = find(kb, Criteria(label="serve a drink", action="ServingFoodOrDrink", prefix="entry.n"))
    assert files(both) == SERVE_DRINK


def test_an_identifier_prefix(kb):
    everything = find(kb, Criteria(prefix="entry."))
    assert len(everything) > 50
    assert [f.id for f in everything] == sorted(f.id for f in everything)
    assert {f.id for f in find(kb, Criteria(prefix="entry.n1"))} == {f.id for f in everything
                                                                    if f.id.startswith("entry.n1")}


@pytest.mark.parametrize("text", HOSTILE)
def test_no_argument_reaches_the_query_as_text(kb, text):
    before = len(kb.store)
    for c in (Criteria(label=text), Criteria(room=text), Criteria(prefix=text), Criteria(street=text),
              Criteria(city=text, floor=text, street_number=text)):
        assert find(kb, c) == []
    for c in (Criteria(action=text), Criteria(object=text), Criteria(model_for="knowrob:" + text),
              Criteria(room_type=f"<http://x/{text}>")):
        try:
            assert find(kb, c) == []
        except BadCriterion:
            pass
    assert len(kb.store) == before


@pytest.mark.parametrize("name", ["ServingFoodOrDrink }", "a b", "x:Y", "<http://a b>", "knowrob:", ""])
def test_a_class_name_that_is_no_name_is_refused(kb, name):
    with pytest.raises(BadCriterion):
        find(kb, Criteria(action=name))


def test_no_criterion_is_refused(kb):
    with pytest.raises(BadCriterion):
        find(kb, Criteria())
