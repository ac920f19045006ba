"""Matching with mod_srdl's semantics: corpus robots, the paper's Fig. 6, properties."""
from __future__ import annotations

import random
from pathlib import Path

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from recompile.compiler.diagnostics import Reporter, Span
from recompile.compiler.ir import Designator, Recipe, Step
from recompile.compiler.srdl import load_self_model, selfmodel_for_sim
from recompile.compiler.srdl.match import ACQUIRED, AVAILABLE, MISSING, match
from recompile.compiler.srdl.model import (CAP, CAPABILITY, COMP, COMPONENT, KNOWROB, ClassExpr, Component, Dependency,
                                 Knowledge, SelfModel)
from recompile.compiler.srdl.requirements import collect

HERE = Path(__file__).resolve().parent
ROOT = HERE.parents[1]
K = KNOWROB
FIG = "http://example.org/fig6.owl#"
EX = "http://example.org/t#"


def one_step(action: str, name="Do", params=()) -> Recipe:
    s = Step(EX + name, name, None, (action,), (action,), tuple(params), (), (), None, Span("t.owl", 3, 1))
    return Recipe(EX + "R", "R", None, (), (), (s,), (), (), (), Span("t.owl", 1, 1))


# -- the paper's Fig. 6 ------------------------------------------------------

def fig6(robot_extra=(), drop_laser=False):
    reporter = Reporter()
    model = load_self_model(str(HERE / "fig6.omn"), [], reporter)
    assert not reporter.has_errors, reporter.render()
    if drop_laser:
        model = model.without(FIG + "base_laser")
    if robot_extra:
        model = model.with_components(tuple(robot_extra))
    tree = collect(one_step(FIG + "FetchInRoom", "Fetch"), model.knowledge)
    return match(tree, model, model.knowledge)


def test_fig6_settles_for_the_2d_map_after_rejecting_the_3d_one():
    m = fig6()
    assert m.feasible
    (result,) = m.results
    v = result.verdict
    assert (v.kind, v.target.iri, v.status, v.provider) == ("component", COMP + "EnvironmentMap", ACQUIRED, FIG + "mapB")
    first, second = v.alternatives  # tried in IRI order: the 3D map first
    assert (first.iri, first.chosen, first.missing) == (FIG + "mapA", False, ("ThreeDimensionalLaserScanner",))
    assert (second.iri, second.chosen) == (FIG + "mapB", True)
    (scanner,) = v.deps  # the chosen map's own dependency, met by the robot's Hokuyo
    assert (scanner.status, scanner.provider) == (AVAILABLE, FIG + "base_laser")


def test_fig6_with_a_3d_scanner_takes_the_first_map():
    scanner3d = Component(FIG + "tilting", (COMP + "ThreeDimensionalLaserScanner",))
    v = fig6(robot_extra=[scanner3d]).results[0].verdict
    assert v.provider == FIG + "mapA" and [a.chosen for a in v.alternatives] == [True, False]


def test_fig6_without_any_scanner_every_alternative_is_exhausted():
    m = fig6(drop_laser=True)
    assert not m.feasible and m.infeasible_steps() == (EX + "Fetch",)
    v = m.results[0].verdict
    assert v.status == MISSING
    assert {(a.iri, a.missing) for a in v.alternatives} == {(FIG + "mapA", ("ThreeDimensionalLaserScanner",)),
                                                           (FIG + "mapB", ("TwoDimensionalLaserScanner",))}
    assert FIG + "TwoDLaserScannerMap" in v.specialisations and FIG + "ThreeDLaserScannerMap" in v.specialisations
    assert m.missing() == ("component:EnvironmentMap",)


# -- mod_srdl's rules on small knowledge ---------------------------------------

def knowledge(**deps) -> Knowledge:
    parents = {CAP + n: (CAPABILITY,) for n in ("A", "B", "Sub")}
    parents[CAP + "Sub"] = (CAP + "A",)
    parents.update({COMP + "Arm": (COMPONENT,), COMP + "KukaArm": (COMP + "Arm",), CAPABILITY: (), COMPONENT: ()})
    out = {}
    for cls, targets in deps.items():
        out[CAP + cls] = tuple(Dependency("capability" if t.startswith(CAP) else "component",
                                          "p", ClassExpr.named(t), CAP + cls) for t in targets)
    out[EX + "Act"] = (Dependency("capability", "p", ClassExpr.named(CAP + "A"), EX + "Act"),)
    return Knowledge(parents=parents, dependencies=out)


def status(k, robot):
    return match(collect(one_step(EX + "Act"), k), robot, k).results[0].verdict


def test_capability_by_dependencies_and_by_class_hierarchy_of_components():
    k = knowledge(A=[COMP + "Arm"])
    bare = SelfModel(EX + "r", (), ())
    assert status(k, bare).status == MISSING
    kuka = SelfModel(EX + "r", (), (Component(EX + "arm1", (COMP + "KukaArm",)),))
    v = status(k, kuka)
    assert v.status == AVAILABLE and v.how == "every dependency is available"
    assert v.deps[0].provider == EX + "arm1"  # a KukaArm is an Arm: by hierarchy, not by name


def test_capability_asserted_on_instance_or_class_of_a_subclass():
    k = knowledge(A=[COMP + "Arm"])
    on_instance = SelfModel(EX + "r", (), (), capabilities=(CAP + "Sub",))
    assert status(k, on_instance).how.startswith("asserted: r hasCapability Sub")
    k2 = k.merged(Knowledge(parents={EX + "Bot": ()}, robot_capabilities={EX + "Bot": (CAP + "Sub",)}))
    on_class = SelfModel(EX + "r", (EX + "Bot",), ())
    assert status(k2, on_class).status == AVAILABLE
    # a capability of the class never makes the root class Capability itself available by assertion
    from recompile.compiler.srdl.match import Matcher

    assert CAPABILITY not in Matcher(on_class, k2).asserted


def test_union_dependency_is_met_by_either_alternative():
    k = knowledge()
    k.dependencies[CAP + "A"] = (Dependency("component", "p", ClassExpr("or", "", (ClassExpr.named(COMP + "Arm"),
                                                                                     ClassExpr.named(EX + "Laser"))),
                                            CAP + "A"),)
    robot = SelfModel(EX + "r", (), (Component(EX + "l", (EX + "Laser",)),))
    assert status(k, robot).status == AVAILABLE
    assert status(k, SelfModel(EX + "r", (), ())).status == MISSING


def test_defined_class_through_owl_restrictions():
    k = knowledge(A=[EX + "ArmWithCamera"])
    k.definitions[EX + "ArmWithCamera"] = (ClassExpr("and", "", (ClassExpr.named(COMP + "Arm"),
                                                                 ClassExpr("some", COMP + "subComponent",
                                                                           (ClassExpr.named(EX + "Camera"),)))),)
    arm = Component(EX + "arm", (COMP + "KukaArm",), parts=(EX + "cam",))
    cam = Component(EX + "cam", (EX + "Camera",))
    assert status(k, SelfModel(EX + "r", (), (arm, cam))).status == AVAILABLE
    assert status(k, SelfModel(EX + "r", (), (Component(EX + "arm", (COMP + "KukaArm",)),))).status == MISSING


def test_dependency_cycle_makes_nothing_available_by_itself():
    k = knowledge(A=[CAP + "B"], B=[CAP + "A"])
    v = status(k, SelfModel(EX + "r", (), ()))
    assert v.status == MISSING
    assert status(k, SelfModel(EX + "r", (), (), capabilities=(CAP + "B",))).status == AVAILABLE


# -- the corpus recipes against PR2, Amigo and the simulated robot ---------------

HOSPITAL = [K + c for c in ("DrinkingBottle", "Bed-PieceOfFurniture", "Cabinet-PieceOfFurniture", "Door")]
PANCAKE_MISSING = tuple(f"recognition:{c}@{c}" for c in (
    "Baked", "CowsMilk-Product", "Dough", "Egg-Chickens", "EggYolk-Food", "FoodOrDrinkOrIngredient", "WheatFlour"))
PANCAKE_STEPS = ("CrackingAnEgg", "FlippingAPancake", "MakingPancakes", "MixEggAndDough", "MixFlourAndMilk",
                 "PourDoughOntoPancakeMaker")
CASES = {
    # recipe, robot: (feasible, missing, infeasible steps, individuals to be given)
    ("knowrob-serve", "PR2"): (True, (), (), ("MapHospitalRoom",)),
    ("knowrob-serve", "amigo"): (False, ("recognition:HolderGripper@robotRightGripper",),
                                 ("GraspObjectWithRightGripper",), ("MapHospitalRoom",)),
    ("knowrob-serve", "sim"): (True, (), (), ()),
    ("roboearth-serve", "PR2"): (False, ("recognition:DrinkingBottle@DrinkingBottle",), ("GraspBottle",),
                                 ("MapHospitalRoom",)),
    ("roboearth-serve", "amigo"): (False, ("recognition:DrinkingBottle@DrinkingBottle",), ("GraspBottle",),
                                   ("MapHospitalRoom",)),
    ("roboearth-serve", "sim"): (True, (), (), ()),
    ("pancake", "PR2"): (False, PANCAKE_MISSING, PANCAKE_STEPS, ()),
    ("pancake", "amigo"): (False, PANCAKE_MISSING, PANCAKE_STEPS, ()),
    ("pancake", "sim"): (False, PANCAKE_MISSING, PANCAKE_STEPS, ()),
}
RECIPES = {"knowrob-serve": "knowrob/knowrob_actions/owl/serve_drink.owl",
           "roboearth-serve": "roboearth/re_ontology/owl/serve_drink.owl",
           "pancake": "knowrob/knowrob_actions/owl/pancake-making.owl.in"}
ROBOTS = {"PR2": "knowrob/mod_srdl/owl/PR2.owl.in", "amigo": "roboearth/re_ontology/owl/amigo.owl"}


@pytest.mark.parametrize("case", sorted(CASES), ids="-".join)
def test_corpus_recipes_on_robots(corpus, case):
    from recompile.session import Options, Session
    from recompile.compiler.extract import extract_recipe
    from recompile.matching import check_feasibility

    recipe, robot = case
    s = Session(Options.of(str(corpus / RECIPES[recipe]), search_path=[str(corpus)],
                           robot=str(corpus / ROBOTS[robot]) if robot in ROBOTS else None))
    # Ordering and parameter checks are not what this test is about: extraction only.
    s.__dict__["recipe"] = extract_recipe(s.ontology, s.reporter)
    bot = selfmodel_for_sim(ROOT / "runtime/robots/recompile_mm.urdf", HOSPITAL) if robot == "sim" else None
    m = check_feasibility(s, bot)
    feasible, missing, steps, given_ = CASES[case]
    assert m.feasible is feasible
    assert m.missing() == missing
    assert tuple(x.rsplit("#", 1)[1] for x in m.infeasible_steps()) == steps
    assert tuple(v.provider.rsplit("#", 1)[1] for v in m.acquired()) == given_
    errors = [d for d in s.reporter.diagnostics if d.code.startswith("E06")]
    assert bool(errors) is not feasible
    assert all(d.span is not None for d in errors)


def test_gap_explains_the_chain(corpus):
    from recompile.session import Options, Session
    from recompile.compiler.extract import extract_recipe
    from recompile.matching import check_feasibility

    s = Session(Options.of(str(corpus / RECIPES["roboearth-serve"]), search_path=[str(corpus)],
                           robot=str(corpus / ROBOTS["PR2"])))
    s.__dict__["recipe"] = extract_recipe(s.ontology, s.reporter)
    bare = s.robot.without("http://knowrob.org/kb/PR2.owl#PR2_BaseComposition")
    check_feasibility(s, bare)
    gaps = [d for d in s.reporter.diagnostics if d.code == "E0611"]
    # Every step that moves the base, and the recipe (a CarryingWhileLocomoting), lose MobileBase.
    assert sorted(d.message.split()[1] for d in gaps) == ["MoveBaseToGraspPose", "MoveBaseToHandoverPose",
                                                          "ServeADrink"]
    d = next(d for d in gaps if "MoveBaseToGraspPose" in d.message)
    assert d.message == "step MoveBaseToGraspPose needs component MobileBase, which robot PR2Robot1 lacks"
    assert "inherits the requirement from action class Translation-LocationChange" in d.notes[0]
    assert "capability BaseMotionCapability (missing) -> component MobileBase (missing)" in d.notes[1]
    assert any(n.startswith("would be satisfied by any specialisation: ") and "WheeledBase" in n for n in d.notes)
    assert "MobileBase: the robot has none, and nothing loaded offers one" in d.notes
    assert d.related and d.related[0][1] == "requirement stated on Translation-LocationChange"
    assert d.span.path.endswith("serve_drink.owl") and d.span.line > 1


# -- properties over random robots and capability graphs ------------------------

N_TYPES = 6


@st.composite
def worlds(draw):
    """Component classes T0..T5 under G0..G2; capabilities C0..Cn with acyclic
    dependencies on component classes and earlier capabilities; steps needing
    capabilities or components; a robot with some components (some asserted caps)."""
    parents = {COMPONENT: (), CAPABILITY: ()}
    for g in range(3):
        parents[EX + f"G{g}"] = (COMPONENT,)
    for t in range(N_TYPES):
        parents[EX + f"T{t}"] = (EX + f"G{t % 3}",)
    comp_classes = sorted(c for c in parents if c.startswith(EX))
    n_caps = draw(st.integers(1, 5))
    deps = {}
    for c in range(n_caps):
        parents[EX + f"C{c}"] = (CAPABILITY,)
        targets = draw(st.lists(st.sampled_from(comp_classes), max_size=2, unique=True))
        caps = draw(st.lists(st.integers(0, c - 1), max_size=2, unique=True)) if c else []
        deps[EX + f"C{c}"] = tuple([Dependency("component", "p", ClassExpr.named(t), EX + f"C{c}") for t in targets] +
                                   [Dependency("capability", "p", ClassExpr.named(EX + f"C{k}"), EX + f"C{c}")
                                    for k in caps])
    n_steps = draw(st.integers(1, 4))
    for s in range(n_steps):
        need = draw(st.one_of(st.integers(0, n_caps - 1).map(lambda c: ("capability", EX + f"C{c}")),
                              st.sampled_from(comp_classes).map(lambda t: ("component", t))))
        deps[EX + f"Act{s}"] = (Dependency(need[0], "p", ClassExpr.named(need[1]), EX + f"Act{s}"),)
    types = draw(st.lists(st.integers(0, N_TYPES - 1), max_size=6))
    comps = tuple(Component(EX + f"c{i}", (EX + f"T{t}",)) for i, t in enumerate(types))
    asserted = tuple(EX + f"C{c}" for c in draw(st.lists(st.integers(0, n_caps - 1), max_size=1)))
    steps = tuple(Step(EX + f"S{s}", f"S{s}", None, (EX + f"Act{s}",), (EX + f"Act{s}",)) for s in range(n_steps))
    recipe = Recipe(EX + "R", "R", None, (), (), steps, ())
    return Knowledge(parents=parents, dependencies=deps), SelfModel(EX + "robot", (), comps, asserted), recipe


def oracle(k: Knowledge, robot: SelfModel, recipe: Recipe) -> set[str]:
    """Infeasible steps, by direct recursion over the acyclic graph (independent of match.py)."""
    have = set()
    for c in robot.components:
        t = c.types[0]
        have |= {t, k.parents[t][0], COMPONENT}

    def cap(c: str) -> bool:
        return c in robot.capabilities or all(
            (d.target.iri in have) if d.kind == "component" else cap(d.target.iri) for d in k.dependencies.get(c, ()))

    bad = set()
    for s in recipe.steps:
        (d,) = k.dependencies[s.ancestors[0]]
        ok = d.target.iri in have if d.kind == "component" else cap(d.target.iri)
        if not ok:
            bad.add(s.iri)
    return bad


def infeasible(k, robot, recipe):
    return set(match(collect(recipe, k), robot, k).infeasible_steps())


@settings(max_examples=60)
@given(worlds(), st.integers(0, N_TYPES - 1))
def test_adding_a_component_never_breaks_a_feasible_step(world, t):
    k, robot, recipe = world
    before = infeasible(k, robot, recipe)
    assert before == oracle(k, robot, recipe)
    bigger = robot.with_components((Component(EX + "extra", (EX + f"T{t}",)),))
    assert infeasible(k, bigger, recipe) <= before


@settings(max_examples=60)
@given(worlds(), st.data())
def test_removing_a_component_breaks_exactly_the_steps_that_need_it(world, data):
    k, robot, recipe = world
    if not robot.components:
        return
    victim = data.draw(st.sampled_from([c.iri for c in robot.components]))
    smaller = robot.without(victim)
    after = infeasible(k, smaller, recipe)
    assert after == oracle(k, smaller, recipe)
    assert after >= infeasible(k, robot, recipe)
    # if another component has the same class, nothing changes
    same = [c for c in robot.components if c.iri != victim and c.types == robot.component(victim).types]
    if same:
        assert after == infeasible(k, robot, recipe)


@settings(max_examples=40)
@given(worlds(), st.randoms(use_true_random=False))
def test_results_do_not_depend_on_input_order(world, rnd: random.Random):
    k, robot, recipe = world
    expected = match(collect(recipe, k), robot, k)

    def shuffled(d: dict) -> dict:
        items = list(d.items())
        rnd.shuffle(items)
        return dict(items)

    comps = list(robot.components)
    rnd.shuffle(comps)
    k2 = Knowledge(parents=shuffled(k.parents), dependencies=shuffled(k.dependencies))
    r2 = SelfModel(robot.iri, robot.types, tuple(comps), robot.capabilities)
    assert match(collect(recipe, k2), r2, k2) == expected


def test_recognition_model_on_robot_offered_or_own_part():
    from recompile.compiler.srdl.model import RECOGNITION_MODEL, Offer

    k = Knowledge(parents={RECOGNITION_MODEL: (COMP + "ObjectSpecification",), COMP + "ObjectSpecification":
                           (COMP + "SoftwareComponent",), COMP + "SoftwareComponent": (COMPONENT,),
                           K + "DrinkingBottle": (K + "Bottle",), K + "Bottle": (), K + "Cup": (),
                           COMP + "Gripper": (COMPONENT,)})
    bottle = Designator(K + "objectActedOn", "individual", EX + "bottle1", "value", (K + "DrinkingBottle",))
    recipe = one_step(EX + "Act", params=[bottle])

    def verdict(robot, kn=k):
        return match(collect(recipe, kn), robot, kn).results[0].verdict

    model_for_bottles = Component(EX + "m", (RECOGNITION_MODEL,), models_for=(K + "Bottle",))
    v = verdict(SelfModel(EX + "r", (), (model_for_bottles,)))
    assert v.status == AVAILABLE and v.provider == EX + "m"  # a Bottle model recognises a DrinkingBottle
    cups = Component(EX + "m", (RECOGNITION_MODEL,), models_for=(K + "Cup",))
    assert verdict(SelfModel(EX + "r", (), (cups,))).status == MISSING
    offered = k.merged(Knowledge(offers=(Offer(EX + "download", (RECOGNITION_MODEL,), (K + "DrinkingBottle",)),)))
    v = verdict(SelfModel(EX + "r", (), ()), offered)
    assert (v.status, v.provider) == (ACQUIRED, EX + "download")
    # acting on the robot's own kind of part (serve_drink's robotRightGripper) needs no model
    grip = Designator(K + "objectActedOn", "individual", EX + "myGripper", "value", (COMP + "Gripper",))
    own = match(collect(one_step(EX + "Act", params=[grip]), k),
                SelfModel(EX + "r", (), (Component(EX + "g", (COMP + "Gripper",)),)), k).results[0].verdict
    assert own.status == AVAILABLE and own.provider == EX + "g"


def test_a_sided_part_is_matched_by_its_side():
    k = Knowledge(parents={COMP + "Gripper": (COMPONENT,), K + "LeftHand": (COMP + "Gripper",)})
    grip = Designator(K + "objectActedOn", "individual", EX + "robotRightGripper", "value", (COMP + "Gripper",))

    def verdict(*components):
        return match(collect(one_step(EX + "Act", params=[grip]), k), SelfModel(EX + "r", (), components),
                     k).results[0].verdict

    left = Component(EX + "PR2_l_GripperComposition", (COMP + "Gripper",))
    right = Component(EX + "PR2_r_GripperComposition", (COMP + "Gripper",))
    v = verdict(left, right)  # the left one sorts first; the right one is meant
    assert (v.status, v.provider) == (AVAILABLE, EX + "PR2_r_GripperComposition")
    assert v.how.endswith("a Gripper on the right")
    only_left = verdict(left, Component(EX + "pr2_left_hand", (K + "LeftHand",)))
    assert only_left.status == MISSING and "robotRightGripper is a right Gripper" in only_left.how
    assert verdict(Component(EX + "gripper", (COMP + "Gripper",))).provider == EX + "gripper"  # no side: it will do


def test_a_feasible_match_lists_nothing_as_missing():
    from recompile.compiler.srdl.match import WAIVED

    # A is asserted, so its unmet dependency on an Arm is waived, never missing
    k = knowledge(A=[COMP + "Arm"])
    v = status(k, SelfModel(EX + "r", (), (), capabilities=(CAP + "A",)))
    assert v.status == AVAILABLE and v.deps[0].status == WAIVED and v.deps[0].ok
    assert v.how == "asserted: r hasCapability it, so it does not need Arm, which the robot lacks"
    # one branch of an `or` is met: the other is waived, and the line says which one is met
    k.dependencies[CAP + "A"] = (Dependency("component", "p", ClassExpr("or", "", (ClassExpr.named(COMP + "Arm"),
                                                                                     ClassExpr.named(EX + "Laser"))),
                                            CAP + "A"),)
    v = status(k, SelfModel(EX + "r", (), (Component(EX + "l", (EX + "Laser",)),)))
    union = v.deps[0]
    assert union.how == "one of these is enough: Laser is met, so the others are not needed"
    assert [d.status for d in union.deps] == [WAIVED, AVAILABLE]


def test_bundled_recipe_runs_on_the_simulated_robot_in_its_world():
    import rdflib

    from recompile.matching import check_feasibility
    from recompile.session import Options, Session

    recipe, world = ROOT / "recipes/serve_a_drink.owl", ROOT / "runtime/worlds/hospital_room.owl"
    g = rdflib.Graph().parse(str(world), format="xml")
    classes = sorted({str(o) for o in g.objects(None, rdflib.RDF.type) if str(o).startswith(K)})
    urdf = ROOT / "runtime/robots/recompile_mm.urdf"
    s = Session(Options.of(str(recipe)))
    assert check_feasibility(s, selfmodel_for_sim(urdf, classes)).feasible, s.reporter.render()
    # the same robot in an empty world cannot recognise the bottle it must grasp
    s = Session(Options.of(str(recipe)))
    m = check_feasibility(s, selfmodel_for_sim(urdf, []))
    assert not m.feasible and "recognition:DrinkingBottle@bottle1" in m.missing()
