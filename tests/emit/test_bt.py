"""The behaviour-tree compiler (compiler/emit/bt.py, compiler/primitives.py).

Also the IR-building helpers the other behaviour-tree tests import:
`step`, `recipe`, `serve_a_drink`, `run` (compile and run on the dry-run
backend).
"""
from __future__ import annotations

import itertools

import py_trees
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from recompile.compiler.diagnostics import Abort, Reporter
from recompile.compiler.emit.bt import build_tree, plan_recipe, render_tree
from recompile.compiler.emit.tree_dot import tree_dot, tree_dot_lines
from recompile.compiler.ir import Designator, Ordering, Recipe, Step
from recompile.compiler.primitives import DEFAULT, Registry, conflicts
from recompile.runtime.dryrun import DryRunBackend
from recompile.runtime.leaves import AbstractAction, PrimitiveAction, WaitFor
from recompile.runtime.run import run_tree
from support import (BUNDLED, CLASSES, GOLDEN, K, KINDS, R, T, bundled_output, chain, check_golden, codes, compile_,
                     des, partial_orders, recipe, run, serve_a_drink, step)


def leaves_of(tree):
    return [n for n in tree.root.iterate() if isinstance(n, (PrimitiveAction, AbstractAction))]


# --- grounding ------------------------------------------------------------------


def test_steps_are_grounded_through_their_class_hierarchy():
    tree, _ = compile_(serve_a_drink())
    got = {n.name: n.primitive for n in leaves_of(tree)}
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
    tree, rep = compile_(recipe("R", [s]))
    assert leaves_of(tree)[0].primitive == "grasp"
    assert "N0402" in codes(rep)


def test_users_extend_the_registry_with_a_rule_nearer_than_the_table():
    reg = Registry.default()
    reg.add_rule(T + "Juggling", "wait")
    s = step("Juggle", "unknown")
    assert reg.ground(s).primitive.name == "wait"
    assert DEFAULT.ground(s).primitive is None  # the default registry is untouched


def test_a_step_without_primitive_is_abstract_with_a_warning_naming_its_ancestors():
    tree, rep = compile_(recipe("R", [step("BakeACake", "bake")]))
    [leaf] = leaves_of(tree)
    assert isinstance(leaf, AbstractAction)
    [w] = [d for d in rep.diagnostics if d.code == "W0401"]
    assert "BakeACake" in w.message
    assert any("BakeACake <- Baking <- PreparingFoodOrDrink" in n for n in w.notes)


def test_running_a_tree_with_an_abstract_action_is_an_error_before_the_first_tick():
    tree, _ = compile_(recipe("R", [step("A", "wait"), step("B", "unknown")], [("A", "B")]))
    status, backend, out = run(tree)
    assert status == 1 and backend.trace == [] and out == ""


def test_leaves_inherit_what_their_recipe_acts_on():
    tree, rep = compile_(serve_a_drink())
    grasp = next(n for n in leaves_of(tree) if n.primitive == "grasp")
    assert [d.value for d in grasp.defaults["objectActedOn"]] == [K + "DrinkingBottle"]
    assert "W0402" not in codes(rep)


def test_a_missing_required_designator_is_a_warning():
    tree, rep = compile_(recipe("R", [step("Go", "move")]))
    [w] = [d for d in rep.diagnostics if d.code == "W0402"]
    assert "Go" in w.message and "toLocation" in w.message


# --- resources ------------------------------------------------------------------


def test_a_sided_device_refines_the_resources():
    tree, _ = compile_(serve_a_drink())
    got = {n.name: n.resources for n in leaves_of(tree)}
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
    tree, rep = compile_(r)
    assert isinstance(tree.root, py_trees.composites.Parallel)
    assert "N0401" not in codes(rep)


# --- order -> structure ---------------------------------------------------------


def test_a_chain_is_a_sequence_with_memory():
    tree, _ = compile_(serve_a_drink())
    root = tree.root
    assert isinstance(root, py_trees.composites.Sequence) and root.memory
    assert [c.name for c in root.children] == ["MoveBaseToGraspPose", "GraspBottle", "MoveBaseToHandoverPose",
                                               "HandoverObject", "OpenGripperForHandover"]
    assert root.children[1].recipe_name == "GraspBottle"


def test_series_parallel_orders_nest_sequence_and_parallel():
    # A ; (B || (C ; D)) ; E
    r = recipe("R", [step(x) for x in "ABCDE"], [("A", "B"), ("A", "C"), ("C", "D"), ("B", "E"), ("D", "E")])
    tree, rep = compile_(r)
    assert render_tree(tree.root) == (
        "[-] R  (recipe)\n"
        "├── --> A: wait\n"
        "├── [=] Parallel\n"
        "│   ├── --> B: wait\n"
        "│   └── [-] Sequence\n"
        "│       ├── --> C: wait\n"
        "│       └── --> D: wait\n"
        "└── --> E: wait\n")
    assert not any(isinstance(n, WaitFor) for n in tree.root.iterate())


def test_an_n_shaped_order_is_compiled_exactly_with_wait_nodes():
    # a<c, b<c, b<d: no nesting of Sequence/Parallel states exactly this.
    r = recipe("N", [step(x) for x in "abcd"], [("a", "c"), ("b", "c"), ("b", "d")])
    tree, rep = compile_(r)
    assert "N0403" in codes(rep)
    waits = [n for n in tree.root.iterate() if isinstance(n, WaitFor)]
    assert [w.steps for w in waits] == [("b",)]
    # d must not wait for a, and c must wait for both
    status, backend, _ = run(tree, durations={"a": 9, "b": 1, "c": 1, "d": 1})
    assert status == 0
    iv = {x: backend.interval(x) for x in "abcd"}
    assert iv["d"][0] < iv["a"][1]
    assert iv["c"][0] >= max(iv["a"][1], iv["b"][1])


def test_an_ordering_cycle_is_an_error():
    r = recipe("R", [step(x) for x in "ABC"], [("A", "B"), ("B", "C"), ("C", "A")])
    rep = Reporter()
    with pytest.raises(Abort):
        build_tree(r, rep)
    [e] = rep.errors()
    assert e.code == "E0402" and "A -> B -> C -> A" in e.message


def test_an_ordering_naming_no_step_is_an_error():
    r = recipe("R", [step("A")], [("A", "Ghost")])
    rep = Reporter()
    with pytest.raises(Abort):
        build_tree(r, rep)
    assert rep.errors()[0].code == "E0401" and "Ghost" in rep.errors()[0].message


def test_a_recipe_containing_itself_is_an_error():
    inner = recipe("Loop", [step("A")])
    outer = recipe("Loop", [step("Again", "serve", recipe=inner)])
    rep = Reporter()
    with pytest.raises(Abort):
        build_tree(outer, rep)
    assert rep.errors()[0].code == "E0403"


def test_primitives_that_ask_for_retries_and_timeouts_get_decorators():
    r = recipe("R", [step("Go", "move", [des("toLocation", "x")]), step("Look", "wait",
                                                                      hints=[(T + "attempts", "2")])])
    tree, _ = compile_(r)
    text = render_tree(tree.root)
    assert "-^- Go: Timeout 120 s" in text and "-^- Look: Retry x2" in text


def test_a_recipe_asks_for_a_timeout_with_a_literal_restriction():
    r = recipe("R", [step("Go", "move", [des("toLocation", "x"), des("timeout", "30", kind="literal")]),
                     step("Try", "reach", [des("toLocation", "y"), des("attempts", "4", kind="literal")])])
    tree, _ = compile_(r)
    text = render_tree(tree.root)
    assert "-^- Go: Timeout 30 s" in text and "-^- Try: Retry x4" in text
    assert "timeout=" not in text and "attempts=" not in text  # directives, not designators


def test_a_retried_step_succeeds_on_a_later_attempt():
    class Flaky(DryRunBackend):
        def start(self, request):
            act = super().start(request)
            act.fails = len(self.spans(request.step)) < 2
            return act

    tree, _ = compile_(recipe("R", [step("Look", "wait", hints=[(T + "attempts", "3")])]))
    backend = Flaky(default=1)
    status = run_tree(tree, backend, Reporter(), out=__import__("io").StringIO())
    assert status == 0 and [s.outcome for s in backend.trace] == ["failure", "success"]


def test_text_is_deterministic_and_free_of_ids():
    a = render_tree(compile_(serve_a_drink())[0].root)
    b = render_tree(compile_(serve_a_drink())[0].root)
    assert a == b and "0x" not in a and "uuid" not in a


def test_tree_dot_is_a_cluster_body_with_deterministic_ids():
    tree, _ = compile_(recipe("N", [step(x) for x in "abcd"], [("a", "c"), ("b", "c"), ("b", "d")]))
    lines = tree_dot_lines(tree, prefix="t")
    assert lines[0].startswith("t0 [label=")
    assert any("WaitFor\\nb" in line for line in lines)
    assert tree_dot(tree) == tree_dot(compile_(recipe("N", [step(x) for x in "abcd"],
                                                      [("a", "c"), ("b", "c"), ("b", "d")]))[0])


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
    plan = plan_recipe(r, Reporter())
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
    tree, rep = compile_(r)
    assert not rep.has_errors
    assert not any(isinstance(n, AbstractAction) for n in tree.root.iterate())
    pairs = stated_pairs(r)
    assert pairs or rel.endswith("set_a_table.owl")
    status, backend, out = run(tree)
    assert status == 0, out
    check_linear_extension(backend, pairs)
    assert len(backend.trace) == len(leaves_of(tree))


# --- golden files ---------------------------------------------------------------


def test_golden_tree_text_of_serve_a_drink(cli):
    check_golden("serve_a_drink.tree.txt", bundled_output(cli, "tree"))


def test_compiling_without_emit_prints_the_tree_and_diagnostics_only(cli):
    res = cli(str(BUNDLED))
    assert res.status == 0
    assert res.out == bundled_output(cli, "tree")


def test_the_tree_drawn_beside_the_recipe_is_valid_graphviz():
    import shutil
    import subprocess

    from recompile.compiler.emit.dot import digraph, recipe_cluster
    from recompile.compiler.emit.tree_dot import tree_cluster

    r = serve_a_drink()
    text = digraph(r.name, [recipe_cluster(r, "r"), tree_cluster(compile_(r)[0])])
    assert 'subgraph "cluster_bt" {' in text and "bt0 -> bt1;" in text
    if shutil.which("dot") is None:
        pytest.skip("Graphviz dot is not installed")
    proc = subprocess.run(["dot", "-Tsvg"], input=text.encode(), capture_output=True, timeout=60)
    assert proc.returncode == 0, proc.stderr.decode()
    assert b"GraspBottle" in proc.stdout
