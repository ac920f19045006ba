"""Every recipe in ../shared/corpus, extracted and checked: the steps,
orderings and parameters each file states, written out by hand from the files."""
from __future__ import annotations

import pytest

from recompile.compiler.checks import check_recipe
from recompile.compiler.diagnostics import Reporter
from recompile.compiler.extract import extract_recipe
from recompile.compiler.frontend import load
from recompile.compiler.ir import local_name
from support import CORPUS_RECIPES, corpus_search_path

K = "http://knowrob.org/kb/knowrob.owl#"


def compile_recipe(path, *search, name=None, verbose=False):
    reporter = Reporter(verbose=verbose)
    onto = load(str(path), [str(s) for s in search], reporter)
    recipe = extract_recipe(onto, reporter, name=name)
    check_recipe(recipe, onto, reporter)
    return recipe, reporter


def names(items):
    return [local_name(x) for x in items]


def pairs(recipe):
    return sorted((local_name(o.before), local_name(o.after)) for o in recipe.orderings)


def params(step, own_only=True):
    return sorted((local_name(d.role), d.kind, local_name(d.value)) for d in step.parameters
                  if not own_only or d.origin == step.iri)


def chain_closure(seq):
    return sorted((a, b) for i, a in enumerate(seq) for b in seq[i + 1:])


SERVE = ["MoveBaseToGraspPose", "GraspObjectWithRightGripper", "MoveBaseToHandoverPose", "HandoverObject",
         "OpenGripperForHandover"]
GRASP = ["ReachToApproachPose", "OpenGripperForGrasping", "ReachForObjectPose", "CloseGripperForGrasping",
         "LiftObjectToApproachPose", "ReachToParkingPose"]
GRASP_PARAMS = {
    "ReachToApproachPose": [("toLocation", "individual", "handPose-approachObject"),
                            ("withPolicy", "class", "AvoidingArmCollisions")],
    "OpenGripperForGrasping": [("deviceUsed", "individual", "robotRightGripper")],
    "ReachForObjectPose": [("toLocation", "individual", "handPose-graspObject")],
    "CloseGripperForGrasping": [("deviceUsed", "individual", "robotRightGripper")],
    "LiftObjectToApproachPose": [("toLocation", "individual", "handPose-approachObject")],
    "ReachToParkingPose": [("toLocation", "individual", "parkingpose")],
}


@pytest.mark.parametrize("era", ["knowrob", "knowrob@a1773154"])
def test_serve_drink_knowrob(corpus, era):
    recipe, rep = compile_recipe(corpus / era / "knowrob_actions/owl/serve_drink.owl")
    assert not rep.has_errors
    assert recipe.name == "ServeADrink" and recipe.label == "serve a drink"
    assert names(recipe.action_classes) == ["ServingFoodOrDrink"]
    assert sorted(s.name for s in recipe.steps) == sorted(SERVE)
    assert pairs(recipe) == chain_closure(SERVE)  # the file lists all 10 pairs
    step = {s.name: s for s in recipe.steps}
    assert params(step["MoveBaseToGraspPose"]) == [("toLocation", "individual", "robotPose-grasping1")]
    assert params(step["MoveBaseToHandoverPose"]) == [("toLocation", "individual", "robotPose-handover1")]
    assert params(step["HandoverObject"]) == [("toLocation", "individual", "handPose-handover1")]
    assert params(step["OpenGripperForHandover"]) == [("deviceUsed", "individual", "robotRightGripper")]
    # designators carry what grounding needs: types and facts
    (pose,) = step["MoveBaseToGraspPose"].parameters
    assert names(pose.types) == ["Point2D"]
    assert [(local_name(p), local_name(o)) for p, o in pose.facts] == [("inReachOf", "bottle1")]
    assert pose.facts[0][1] == "http://www.roboearth.org/kb/map_hospital_room.owl#bottle1"
    grasp = step["GraspObjectWithRightGripper"]
    # the file swaps them (objectActedOn the gripper, deviceUsed the bottle); we keep what it says
    assert params(grasp) == [("deviceUsed", "class", "DrinkingBottle"),
                             ("objectActedOn", "individual", "robotRightGripper")]
    sub = grasp.recipe
    assert sub is not None and sub.label == "grasping a bottle"
    assert sorted(s.name for s in sub.steps) == sorted(GRASP)
    assert pairs(sub) == chain_closure(GRASP)
    assert {s.name: params(s) for s in sub.steps} == GRASP_PARAMS
    assert names(step["MoveBaseToGraspPose"].action_classes) == ["Translation-LocationChange"]


def test_serve_drink_roboearth_resolves_graspbottle(corpus):
    owl = corpus / "roboearth/re_ontology/owl"
    recipe, rep = compile_recipe(owl / "serve_drink.owl", owl)
    assert not rep.has_errors
    (w,) = [d for d in rep.diagnostics if d.code == "W0205"]
    assert "GraspBottle" in w.message and "GraspObjectWithRightGripper" in w.message
    assert (w.span.line, w.span.col) == (129, 21)  # the anonymous step's restriction
    serve = [n.replace("GraspObjectWithRightGripper", "GraspBottle") for n in SERVE]
    assert sorted(s.name for s in recipe.steps) == sorted(serve)
    assert pairs(recipe) == chain_closure(serve)
    grasp = recipe.step("http://www.roboearth.org/kb/serve_drink.owl#GraspBottle")
    assert names(grasp.action_classes) == ["GraspingSomething", "GraspObjectWithRightGripper"]  # by IRI
    assert params(grasp) == [("objectActedOn", "class", "DrinkingBottle")]
    assert sorted(s.name for s in grasp.recipe.steps) == sorted(GRASP)
    assert pairs(grasp.recipe) == chain_closure(GRASP)
    # roboearth.owl is found beside it: primitive hints are inherited
    move = recipe.step("http://www.roboearth.org/kb/serve_drink.owl#MoveBaseToGraspPose")
    assert move.hints == (("http://www.roboearth.org/kb/roboearth.owl#providedByMotionPrimitive", "navigate"),)
    assert names(move.ancestors)[:2] == ["Translation-LocationChange", "Translation-LocationChange"]
    assert move.ancestors[0].startswith("http://www.roboearth.org/") and move.ancestors[1].startswith(K)


def test_serve_drink_new_has_no_ordering(corpus):
    owl = corpus / "roboearth/re_ontology/owl"
    recipe, rep = compile_recipe(owl / "serve_drink_new.owl")
    assert not rep.has_errors
    assert sorted(s.name for s in recipe.steps) == [
        "MoveBaseToHandoverPose", "OpenGripperForHandover", "PickUpBottle", "ReachToHandoverPose"]
    assert recipe.orderings == ()
    assert [(local_name(d.role), d.kind, local_name(d.value)) for d in recipe.parameters] == [
        ("objectActedOn", "individual", "bottle1")]
    pick = recipe.step("http://www.roboearth.org/kb/roboearth.owl#PickUpBottle")
    assert params(pick) == [("bodyPartsUsed", "individual", "robotRightGripper"),
                            ("objectActedOn", "individual", "bottle1")]
    assert pick.recipe is None


@pytest.mark.parametrize("path", ["knowrob/knowrob_actions/owl/pancake-making.owl.in",
                                  "knowrob@a1773154/knowrob_actions/owl/pancake-making.owl"])
def test_pancake_making(corpus, path):
    recipe, rep = compile_recipe(corpus / path)
    assert not rep.has_errors
    assert recipe.name == "MakingPancakes"
    order = ["CrackingAnEgg", "MixFlourAndMilk", "MixEggAndDough", "PourDoughOntoPancakeMaker", "FlippingAPancake"]
    assert sorted(s.name for s in recipe.steps) == sorted(order)
    assert pairs(recipe) == chain_closure(order)
    assert [(local_name(d.role), d.kind, local_name(d.value)) for d in recipe.parameters] == [
        ("taskToAchieve", "class", "Baked")]
    step = {s.name: s for s in recipe.steps}
    assert params(step["CrackingAnEgg"]) == [("objectActedOn", "class", "Egg-Chickens")]
    assert params(step["MixFlourAndMilk"]) == [("objectActedOn", "class", "CowsMilk-Product"),
                                               ("objectActedOn", "class", "WheatFlour")]
    assert params(step["MixEggAndDough"]) == [("objectActedOn", "class", "Dough"),
                                              ("objectActedOn", "class", "EggYolk-Food")]
    assert params(step["PourDoughOntoPancakeMaker"]) == [("objectActedOn", "class", "Dough"),
                                                         ("toLocation", "class", "PancakeMaker")]
    assert params(step["FlippingAPancake"]) == [("objectActedOn", "class", "Baked")]
    assert names(step["CrackingAnEgg"].action_classes) == ["Cracking"]
    assert names(step["PourDoughOntoPancakeMaker"].action_classes) == ["PouringSomethingOnto"]


def test_set_a_table(corpus):
    recipe, rep = compile_recipe(corpus / "roboearth/re_ontology/owl/set_a_table.owl")
    assert not rep.has_errors
    assert recipe.label == "set a table" and recipe.orderings == ()
    expected = {
        1: [("objectActedOn", "class", "PlaceMat"), ("toLocation", "class", "Place1")],
        2: [("objectActedOn", "class", "Napkin")],
        3: [("objectActedOn", "class", "DinnerPlate")],
        4: [("objectActedOn", "class", "Fork-SilverwarePiece"), ("toLocation", "class", "Place3")],
        5: [("objectActedOn", "class", "Knife"), ("toLocation", "class", "RightSide")],
        6: [("objectActedOn", "class", "Spoon-SilverwarePiece")],
        7: [("objectActedOn", "class", "DrinkingMug")],
    }
    assert {int(s.name[-1]): params(s) for s in recipe.steps} == expected
    assert all(names(s.action_classes) == ["PuttingSomethingSomewhere"] for s in recipe.steps)


def test_table_setting(corpus):
    recipe, rep = compile_recipe(corpus / "knowrob/mod_srdl/owl/TableSetting.owl.in")
    assert not rep.has_errors
    things = ["PlaceMat", "Napkin", "DinnerPlate", "Fork-SilverwarePiece", "Knife", "Spoon-SilverwarePiece", "Cup"]
    assert {s.name: params(s) for s in recipe.steps} == {
        f"TableSettingStep{i + 1}": [("objectActedOn", "class", t)] for i, t in enumerate(things)}
    assert recipe.orderings == ()


def test_joystick_drive_own_ordering_vocabulary(corpus):
    recipe, rep = compile_recipe(corpus / "roboearth/re_ontology/owl/joystick_drive.owl")
    assert not rep.has_errors
    assert sorted(s.name for s in recipe.steps) == ["Rot1", "Rot2", "Vel1", "Vel2"]
    assert pairs(recipe) == [("Rot1", "Rot2"), ("Vel1", "Vel2")]  # a genuine partial order
    assert {s.name: params(s) for s in recipe.steps} == {
        "Rot1": [("angularVelocity", "literal", "0.5")], "Rot2": [("angularVelocity", "literal", "1.2")],
        "Vel1": [("linearVelocity", "literal", "0.3")], "Vel2": [("linearVelocity", "literal", "0.9")]}
    matched = sorted(local_name(d.message.split()[0].strip("<>")) for d in rep.diagnostics if d.code == "W0207")
    assert matched == ["occursAfterInOrdering", "occursBeforeInOrdering", "orderingConstraints"]


def test_chocolate_cake_two_levels(corpus):
    recipe, rep = compile_recipe(corpus / "knowrob/mod_srdl/owl/ChocolateCakeBaking.owl.in")
    assert not rep.has_errors
    subs = {s.name: sorted(t.name for t in s.recipe.steps) for s in recipe.steps}
    assert subs == {
        "ChocolateCakeBakingStep1": ["AddingAnEgg", "Stirring-Beating"],
        "ChocolateCakeBakingStep2": ["AddingSth", "MixingPowders"],
        "ChocolateCakeBakingStep3": ["AddingSth", "Mixing"],
        "ChocolateCakeBakingStep4": ["PickingUpAnObject", "Pouring-PourFromOneContainerIntoAnother"],
        "ChocolateCakeBakingStep5": ["OperateOven", "PreheatOven", "PuttingSomethingSomewhere",
                                     "WaitForPredefinedTimeInterval"],
        "ChocolateCakeBakingStep6": ["PuttingSomethingSomewhere", "WaitForPredefinedTimeInterval"],
        "ChocolateCakeBakingStep7": ["ApplyingStuffToSurface", "PickingUpAnObject"],
    }
    # two levels only: the sub-steps are plain KnowRob classes
    assert all(t.recipe is None for s in recipe.steps for t in s.recipe.steps)
    step1 = recipe.steps[0]
    assert params(step1) == [("objectActedOn", "class", c) for c in ["Bowl-Mixing", "Butter", "Egg-Chickens", "Sugar"]]
    assert names(step1.action_classes) == ["Mixing"]


REQS_2014 = {  # (step, required capability, class the restriction is on)
    ("ChocolateCakeBakingStep4", "PouringSomethingCapability", "Pouring-PourFromOneContainerIntoAnother"),
    ("Pouring-PourFromOneContainerIntoAnother", "PouringSomethingCapability", "Pouring-PourFromOneContainerIntoAnother"),
    ("PickingUpAnObject", "PickingUpAnObjectCapability", "PickingUpAnObject"),
}


def test_chocolate_cake_requirements_from_srdl(corpus):
    # with the 2014 srdl2-action.owl on the search path, requirements are inherited
    recipe, rep = compile_recipe(corpus / "knowrob/mod_srdl/owl/ChocolateCakeBaking.owl.in",
                                 corpus / "knowrob@a1773154/knowrob_srdl/owl")
    assert not rep.has_errors
    reqs = {(s.name if s else None, local_name(r.target), local_name(r.origin)) for s, r in recipe.all_requirements()}
    assert REQS_2014 == {r for r in reqs if r[0] is not None}
    # without knowrob.owl loaded, the classes that would say more are named
    unknown = sorted(d.message.split()[1] for d in rep.diagnostics if d.code == "W0221")
    assert "knowrob:Mixing" in unknown


def test_get_from_refrigerator_uses_subevents(corpus):
    recipe, rep = compile_recipe(corpus / "knowrob/mod_srdl/owl/GetFromRefrigerator.owl.in")
    assert not rep.has_errors
    assert recipe.name == "GetObjectFromRefrigerator"
    assert sorted(s.name for s in recipe.steps) == ["ClosingARefrigerator", "OpeningARefrigerator",
                                                    "PickingUpAnObject"]
    assert names(recipe.step(recipe.steps[0].iri).action_classes) == ["ClosingAContainerArtifact"]


def test_srdl2_dl_settable(corpus):
    recipe, rep = compile_recipe(corpus / "knowrob/mod_srdl/owl/srdl2-dl.owl")
    assert not rep.has_errors
    assert recipe.name == "SetTable"
    assert sorted(s.name for s in recipe.steps) == ["PickingUpAnObject", "PuttingDownAnObject"]
    assert [(local_name(r.property), local_name(r.target)) for r in recipe.requirements] == [
        ("dependsOnComponent", "ObjectRecognitionModel")]
    put = recipe.step(recipe.steps[1].iri)
    assert sorted((local_name(r.property), local_name(r.target)) for r in put.requirements) == [
        ("dependsOnCapability", "PickAndPlaceCapability")]
    assert any(d.code == "W0207" and "subAction" in d.message for d in rep.diagnostics)


def test_object_search_steps_without_ordering(corpus):
    # an FSM-style recipe (taskStartState, stateTransition): its steps are
    # subActions, its order lives in the state machine, which is not an ordering
    recipe, rep = compile_recipe(corpus / "knowrob@a1773154/knowrob_actions/owl/object-search-recipe.owl")
    assert not rep.has_errors
    assert recipe.name == "FindBottle"
    assert [s.name for s in recipe.steps] == ["check-if-found", "go-to-next-best-pose", "infer-likely-locations",
                                              "start-vision-modules", "stop-vision-modules", "upload-vslam-map"]
    assert recipe.orderings == ()


def test_every_corpus_recipe_compiles_with_the_corpus_on_the_search_path(corpus, cli):
    search = corpus_search_path(corpus)
    for path in CORPUS_RECIPES:
        res = cli(str(corpus / path), "--emit", "json", *search)
        if "ChocolateCake" in path:
            continue
        assert res.status == 0, (path, res.err)
        assert "error" not in res.err, (path, res.err)


def test_chocolate_cake_lacks_parameters_the_real_knowrob_requires(corpus, cli):
    # With the full knowrob.owl, action classes require parameters that the
    # SRDL-era recipe never gives: real findings, each at its step.
    res = cli(str(corpus / "knowrob/mod_srdl/owl/ChocolateCakeBaking.owl.in"), "--emit", "json",
              "-I", str(corpus / "knowrob@a1773154"))
    assert res.status == 1 and res.out == ""
    found = sorted(line.split(": error: ")[1] for line in res.err.splitlines() if ": error: " in line)
    assert [f.split(" (")[0] for f in found] == [
        "step ApplyingStuffToSurface does not give toLocation, which PuttingSomethingOnto requires",
        "step ChocolateCakeBakingStep5 does not give deviceUsed, which CookingFood requires",
        "step ChocolateCakeBakingStep5 does not give inputsDestroyed, which BakingFood requires",
        "step ChocolateCakeBakingStep7 does not give toLocation, which PuttingSomethingOnto requires",
        "step Pouring-PourFromOneContainerIntoAnother does not give objectActedOn, which FluidFlow-Translation requires",
        "step Stirring-Beating does not give objectActedOn, which PreparingFoodOrDrink requires",
    ]
    assert all(f.endswith("[E0220]") for f in found)
    assert "ChocolateCakeBaking.owl.in:102:21: error: step ChocolateCakeBakingStep5" in res.err
