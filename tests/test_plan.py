"""The planner (compiler/plan.py): grounding, designators, resources and
their serialisation, the decomposition of the order, the ordering errors it
refuses, and (on random partial orders, run on the dry-run backend) that
every run of the production decomposition is a linear extension of the
order and adds no order to it.
"""
from __future__ import annotations

import dataclasses
import itertools

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from recompile.compiler.diagnostics import Abort, Reporter
from recompile.compiler.ir import Recipe
from recompile.compiler.btcpp_reader import read_plan
from recompile.compiler.emit.bt import tree_of
from recompile.compiler.emit.btcpp_xml import tree_xml
from recompile.compiler.emit.cpl import plan_cpl
from recompile.compiler.emit.tree_dot import tree_dot_lines
from recompile.compiler.emit.tree_text import render_tree
from recompile.compiler.plan import (BLOCKS, Chains, Clear, Parallel, Perform, RecipePlan, Sequence, Signal, Wait,
                                     performed_steps, plan_recipe, step_of)
from recompile.compiler.primitives import DEFAULT, Registry, conflicts
from support import (K, R, T, codes, compile_, des, partial_orders, plan_, recipe, run, serve_a_drink, step)


# --- grounding ------------------------------------------------------------------


def test_steps_are_grounded_through_their_class_hierarchy():
    plan, _ = plan_(serve_a_drink())
    got = {sp.name: sp.grounding.primitive.name for sp in performed_steps(plan)}
    assert got == {"MoveBaseToGraspPose": "move_base", "ReachToApproachPose": "reach",
                   "OpenGripperForGrasping": "open_gripper", "ReachForObjectPose": "reach",
                   "CloseGripperForGrasping": "grasp", "LiftObjectToApproachPose": "reach",
                   "ReachToParkingPose": "reach", "MoveBaseToHandoverPose": "move_base",
                   "HandoverObject": "reach", "OpenGripperForHandover": "open_gripper"}


def test_opening_something_is_open_door_only_on_an_articulated_object():
    door = step("OpenDoor", "open", [des("objectActedOn", "door1", types=(K + "Door",))])
    jar = step("OpenJar", "open", [des("objectActedOn", "jar1", types=(K + "Jar",))])
    assert DEFAULT.ground(door).primitive.name == "open_door"
    assert DEFAULT.ground(jar).primitive is None


def test_an_ontology_hint_grounds_a_class_the_table_does_not_know():
    s = step("Juggle", "unknown", hints=[(R + "providedByMotionPrimitive", "navigate")])
    g = DEFAULT.ground(s)
    assert (g.primitive.name, g.source) == ("move_base", "ontology")


def test_the_table_wins_over_a_conflicting_hint_and_says_so():
    s = step("Close", "close_gripper", hints=[(R + "providedByMotionPrimitive", "open_gripper")])
    plan, rep = plan_(recipe("R", [s]))
    assert plan.steps[0].grounding.primitive.name == "grasp"
    assert "N0402" in codes(rep)


def test_users_extend_the_registry_with_a_rule_nearer_than_the_table():
    reg = Registry.default()
    reg.add_rule(T + "Juggling", "wait")
    s = step("Juggle", "unknown")
    assert reg.ground(s).primitive.name == "wait"
    assert DEFAULT.ground(s).primitive is None  # the default registry is untouched


def test_a_step_without_primitive_is_abstract_with_a_warning_naming_its_ancestors():
    plan, rep = plan_(recipe("R", [step("BakeACake", "bake")]))
    [sp] = plan.steps
    assert sp.grounding.primitive is None and sp.recipe is None
    [w] = [d for d in rep.diagnostics if d.code == "W0401"]
    assert "BakeACake" in w.message
    assert any("BakeACake <- Baking <- PreparingFoodOrDrink" in n for n in w.notes)


def test_leaves_inherit_what_their_recipe_acts_on():
    plan, rep = plan_(serve_a_drink())
    grasp = next(sp for sp in performed_steps(plan) if sp.grounding.primitive.name == "grasp")
    assert [d.value for d in grasp.designators["objectActedOn"]] == [K + "DrinkingBottle"]
    assert "W0402" not in codes(rep)


def test_a_missing_required_designator_is_a_warning():
    plan, rep = plan_(recipe("R", [step("Go", "move")]))
    [w] = [d for d in rep.diagnostics if d.code == "W0402"]
    assert "Go" in w.message and "toLocation" in w.message


# --- resources ------------------------------------------------------------------


def test_a_sided_device_refines_the_resources():
    plan, _ = plan_(serve_a_drink())
    got = {sp.name: sp.resources for sp in performed_steps(plan)}
    assert got["OpenGripperForHandover"] == ("gripper:right",)
    assert got["HandoverObject"] == ("arm",)
    assert conflicts(("gripper",), ("gripper:left",)) == ("gripper:left",)
    assert conflicts(("gripper:right",), ("gripper:left",)) == ()


def test_unordered_steps_needing_the_same_resource_are_serialised_with_a_note():
    r = recipe("R", [step("A", "reach", [des("toLocation", "a")]), step("B", "reach", [des("toLocation", "b")]),
                     step("C", "move", [des("toLocation", "c")])])
    tree, rep = compile_(r)
    [note] = [d for d in rep.diagnostics if d.code == "N0401"]
    assert "A before B (arm)" in note.message
    status, backend, _ = run(tree, default=3)
    a, b, c = (backend.interval(x) for x in "ABC")
    assert status == 0 and a[1] <= b[0]  # serialised
    assert c[0] < a[1] and a[0] < c[1]  # the base moves meanwhile: no order added


def test_left_and_right_grippers_work_in_parallel():
    left = des("deviceUsed", "leftGripper")
    right = des("deviceUsed", "rightGripper")
    r = recipe("R", [step("L", "open_gripper", [left]), step("Rt", "open_gripper", [right])])
    plan, rep = plan_(r)
    assert isinstance(plan.body, Parallel)
    assert "N0401" not in codes(rep)


# --- order -> blocks -------------------------------------------------------------


def test_a_chain_is_one_sequence_and_a_sub_recipe_is_planned_inside_its_step():
    plan, _ = plan_(serve_a_drink())
    assert isinstance(plan.body, Sequence)
    assert [b.step.name for b in plan.body.children] == ["MoveBaseToGraspPose", "GraspBottle",
                                                         "MoveBaseToHandoverPose", "HandoverObject",
                                                         "OpenGripperForHandover"]
    grasp = plan.body.children[1].step
    assert grasp.recipe.name == "GraspBottle" and grasp.path == "GraspBottle"
    assert grasp.recipe.steps[0].path == "GraspBottle/" + grasp.recipe.steps[0].name


def test_series_parallel_orders_nest_sequence_and_parallel():
    # A ; (B || (C ; D)) ; E
    r = recipe("R", [step(x) for x in "ABCDE"], [("A", "B"), ("A", "C"), ("C", "D"), ("B", "E"), ("D", "E")])
    plan, rep = plan_(r)

    def shape(b):
        return b.step.name if step_of(b) else (type(b).__name__, *map(shape, b.children))

    assert shape(plan.body) == ("Sequence", "A", ("Parallel", "B", ("Sequence", "C", "D")), "E")
    assert "N0403" not in codes(rep)


def test_an_n_shaped_order_is_planned_exactly_with_a_flag():
    # a<c, b<c, b<d: no nesting of sequence and parallel states exactly this.
    plan, rep = plan_(recipe("N", [step(x) for x in "abcd"], [("a", "c"), ("b", "c"), ("b", "d")]))
    [note] = [d for d in rep.diagnostics if d.code == "N0403"]
    assert "steps a, b, c, d run as parallel chains" in note.message
    clear, sync = plan.body.children  # the flags are cleared first
    assert isinstance(plan.body, Sequence) and clear == Clear(("done_b",)) and isinstance(sync, Chains)
    assert sorted(sync.orders) == [("a", "c"), ("b", "c"), ("b", "d")]
    chains = [[b.step.name if step_of(b) else b for b in chain.children] for chain in sync.children]
    assert chains == [["a", Wait("done_b", "b"), "c"], ["b", Signal(("done_b",)), "d"]]


def test_flags_are_script_identifiers_and_distinct():
    # two Ns; "a-1" and "a_1" are both waited for, and both would be done_a_1
    order = [("a-1", "c"), ("a_1", "c"), ("a_1", "d"), ("a-1", "e"), ("x", "e"), ("x", "d")]
    plan, _ = plan_(recipe("N", [step(n) for n in sorted({n for p in order for n in p})], order))
    clear = plan.body.children[0]
    assert isinstance(clear, Clear) and sorted(clear.flags) == ["done_a_1", "done_a_1_2", "done_x"]


@pytest.mark.parametrize("steps, order, code, shown", [
    ("ABC", [("A", "B"), ("B", "C"), ("C", "A")], "E0214", "A -> B -> C -> A"),  # a cycle
    ("A", [("A", "Ghost")], "E0211", "Ghost"),  # an ordering naming no step
    ("A", [("A", "A")], "E0213", ""),  # a step before itself
])
def test_an_unchecked_bad_order_is_refused_with_the_checks_code(steps, order, code, shown):
    rep = Reporter()
    with pytest.raises(Abort):
        plan_recipe(recipe("R", [step(x) for x in steps], order), rep)
    [e] = rep.errors()
    assert e.code == code and shown in e.message


def test_a_recipe_containing_itself_is_an_error():
    inner = recipe("Loop", [step("A")])
    outer = recipe("Loop", [step("Again", "serve", recipe=inner)])
    rep = Reporter()
    with pytest.raises(Abort):
        plan_recipe(outer, rep)
    assert rep.errors()[0].code == "E0403"


def test_primitives_that_ask_for_retries_and_timeouts_get_them():
    r = recipe("R", [step("Go", "move", [des("toLocation", "x")]), step("Look", "wait",
                                                                      hints=[(T + "attempts", "2")])])
    plan, _ = plan_(r)
    got = {sp.name: (sp.attempts, sp.timeout) for sp in plan.steps}
    assert got == {"Go": (1, 120.0), "Look": (2, None)}


def test_a_recipe_asks_for_a_timeout_with_a_literal_restriction():
    r = recipe("R", [step("Go", "move", [des("toLocation", "x"), des("timeout", "30", kind="literal")]),
                     step("Try", "reach", [des("toLocation", "y"), des("attempts", "4", kind="literal")])])
    plan, _ = plan_(r)
    got = {sp.name: sp for sp in plan.steps}
    assert (got["Go"].timeout, got["Try"].attempts) == (30.0, 4)
    assert all("timeout" not in sp.designators and "attempts" not in sp.designators
               for sp in plan.steps)  # directives, not designators


def test_plans_are_deterministic():
    assert plan_(serve_a_drink())[0] == plan_(serve_a_drink())[0]


# --- properties on random partial orders ----------------------------------------

def closure(names, pairs):
    after = {x: set() for x in names}
    for a, b in pairs:
        after[a].add(b)
    for k in names:  # Floyd-Warshall on sets: small n
        for i in names:
            if k in after[i]:
                after[i] |= after[k]
    return after


def check_linear_extension(backend, pairs):
    for a, b in pairs:
        ia, ib = backend.interval(a), backend.interval(b)
        assert ib[0] >= ia[1], f"{b} started at {ib[0]} before {a} ended at {ia[1]}"


@settings(max_examples=60)
def assert_unordered_pairs_overlap(r, names, order):
    """Every pair `order` leaves unordered overlaps when both steps are long."""
    after = closure(names, order)
    big = 4 * len(names) + 4
    for a, b in itertools.combinations(names, 2):
        if b in after[a] or a in after[b]:
            continue
        status, backend, _ = run(compile_(r)[0], durations={a: big, b: big}, default=1)
        (sa, ea), (sb, eb) = backend.interval(a), backend.interval(b)
        assert sa < eb and sb < ea, f"unordered {a} and {b} never overlap"


@given(partial_orders(resources=False))
def test_runs_are_linear_extensions_and_no_order_is_added(example):
    r, durations = example
    names = [s.name for s in r.steps]
    stated = [(o.before.split("#")[1], o.after.split("#")[1]) for o in r.orderings]
    tree, _ = compile_(r)
    status, backend, _ = run(tree, durations=durations)
    assert status == 0
    check_linear_extension(backend, stated)
    assert_unordered_pairs_overlap(r, names, stated)


@settings(max_examples=60)
@given(partial_orders(resources=True))
def test_shared_resources_serialise_and_nothing_else_does(example):
    r, durations = example
    names = [s.name for s in r.steps]
    stated = [(o.before.split("#")[1], o.after.split("#")[1]) for o in r.orderings]
    plan, _ = plan_(r)
    res = {s.name: s.resources for s in plan.steps}
    for a, b, _ in plan.added:  # every added pair shares a resource
        assert conflicts(res[a], res[b])
    effective = stated + [(a, b) for a, b, _ in plan.added]
    tree, _ = compile_(r)
    status, backend, _ = run(tree, durations=durations)
    assert status == 0
    check_linear_extension(backend, effective)
    for a, b in itertools.combinations(names, 2):  # users of one resource never overlap
        if conflicts(res[a], res[b]):
            (sa, ea), (sb, eb) = backend.interval(a), backend.interval(b)
            assert ea <= sb or eb <= sa
    assert_unordered_pairs_overlap(r, names, effective)


@settings(max_examples=60)
@given(partial_orders(resources=True), st.data())
def test_a_failing_step_fails_the_tree_and_nothing_after_it_starts(example, data):
    r, durations = example
    names = [s.name for s in r.steps]
    stated = [(o.before.split("#")[1], o.after.split("#")[1]) for o in r.orderings]
    bad = data.draw(st.sampled_from(sorted(names)))
    tree, _ = compile_(r)
    status, backend, out = run(tree, durations=durations, fail={bad})
    assert status == 1
    assert [s.outcome for s in backend.spans(bad)] == ["failure"]
    assert f"failure: step {bad} " in out
    for later in closure(names, stated)[bad]:
        assert backend.interval(later) is None, f"{later} started after {bad} failed"
    assert all(s.end is not None for s in backend.trace)  # running siblings were stopped


# --- the corpus -----------------------------------------------------------------

CORPUS_RECIPES = [
    "knowrob/knowrob_actions/owl/serve_drink.owl",
    "knowrob@a1773154/knowrob_actions/owl/serve_drink.owl",
    "roboearth/re_ontology/owl/serve_drink.owl",
    "knowrob@a1773154/knowrob_actions/owl/pancake-making.owl",
    "knowrob/knowrob_actions/owl/pancake-making.owl.in",
    "roboearth/re_ontology/owl/set_a_table.owl",
    "roboearth/re_ontology/owl/joystick_drive.owl",
]


def corpus_recipe(corpus, rel):
    from recompile.compiler.extract import extract_recipe
    from recompile.compiler.frontend import load

    rep = Reporter()
    onto = load(str(corpus / rel), [str(corpus)], rep)
    return extract_recipe(onto, rep)


def stated_pairs(r: Recipe, prefix: str = ""):
    """(before path, after path) of every ordering, recipe and sub-recipes."""
    names = {s.iri: (f"{prefix}/{s.name}" if prefix else s.name) for s in r.steps}
    out = [(names[o.before], names[o.after]) for o in r.orderings]
    for s in r.steps:
        if s.recipe is not None:
            out += stated_pairs(s.recipe, names[s.iri])
    return out


@pytest.mark.parametrize("rel", CORPUS_RECIPES)
def test_corpus_recipes_compile_and_runs_respect_their_orderings(corpus, rel):
    r = corpus_recipe(corpus, rel)
    plan, rep = plan_(r)
    assert not rep.has_errors
    assert all(sp.grounding.primitive is not None for sp in performed_steps(plan))
    pairs = stated_pairs(r)
    assert pairs or rel.endswith("set_a_table.owl")
    status, backend, out = run(compile_(r)[0])
    assert status == 0, out
    check_linear_extension(backend, pairs)
    assert len(backend.trace) == len(performed_steps(plan))


# --- every tree emitter handles every kind of block --------------------------------


def _every_kind():
    """A plan holding every kind of block: an N (Chains, Wait, Signal, Clear,
    Sequence) beside a drive (Timeout), a retried step (Retry), a sub-recipe
    and an abstract step (Perform), unordered (Parallel)."""
    sub = recipe("Sub", [step("Inner", "reach", [des("toLocation", "y")])])
    return plan_(recipe("Every", [*(step(x) for x in "abcd"), step("Go", "move", [des("toLocation", "x")]),
                                  step("Try", "wait", hints=[(T + "attempts", "2")]), step("Sub", recipe=sub),
                                  step("Odd", "unknown")],
                        [("a", "c"), ("b", "c"), ("b", "d")]))[0]


def _kinds(value) -> set[type]:
    """The classes of every block in a plan (or block), sub-recipes included."""
    if isinstance(value, RecipePlan):
        return _kinds(value.body)
    if isinstance(value, tuple):
        return set().union(*map(_kinds, value))
    if not isinstance(value, BLOCKS):
        return set()
    found = {type(value)}
    for f in dataclasses.fields(value):
        found |= _kinds(getattr(value, f.name))
    if isinstance(value, Perform) and value.step.recipe is not None:
        found |= _kinds(value.step.recipe)
    return found


TREE_EMITTERS = {"py_trees": tree_of, "xml": tree_xml, "cpl": plan_cpl, "text": render_tree,
                 "dot": tree_dot_lines}


@dataclasses.dataclass(frozen=True)
class _Unknown:
    """A block kind no emitter knows."""


def test_the_sample_plan_holds_every_kind_of_block():
    # A kind added to compiler/plan.py's Block must be added here too: then the
    # test below runs every emitter on it.
    assert _kinds(_every_kind()) == set(BLOCKS)


@pytest.mark.parametrize("emitter", sorted(TREE_EMITTERS))
def test_every_tree_emitter_handles_every_kind_of_block(emitter):
    TREE_EMITTERS[emitter](_every_kind())


@pytest.mark.parametrize("emitter", sorted(TREE_EMITTERS))
def test_every_tree_emitter_refuses_a_kind_it_does_not_know(emitter):
    # so the test above fails for a kind an emitter forgets, rather than the emitter skipping it
    plan = _every_kind()
    odd = RecipePlan(plan.recipe, Sequence((plan.body, _Unknown())), plan.steps)
    with pytest.raises(AssertionError):
        TREE_EMITTERS[emitter](odd)


def test_the_xml_reader_builds_every_kind_of_block_back():
    plan = _every_kind()
    read = read_plan(tree_xml(plan), "every.xml", Reporter())
    assert _kinds(read) == set(BLOCKS) - {Chains}  # a Chains block is written as the Parallel it joins
    assert render_tree(read) == render_tree(plan)


def test_a_thing_used_as_a_device_is_not_what_is_acted_on():
    from recompile.compiler.ir import Designator
    from recompile.compiler.primitives import without_devices

    # serve_drink.owl's grasp step: the gripper objectActedOn, the bottle deviceUsed
    gripper, bottle = Designator("objectActedOn", "class", "Gripper"), Designator("objectActedOn", "class", "Bottle")
    assert without_devices((gripper, bottle), {"Gripper"}, key=lambda d: d.value) == (bottle,)
    assert without_devices({"Gripper", "Bottle"}, {"Gripper"}) == ("Bottle",)
