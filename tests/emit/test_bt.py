"""The py_trees emitter (compiler/emit/bt.py) and its leaves
(compiler/emit/leaves.py): the behaviours a Plan becomes, and how they run on
the dry-run backend. The IR-building helpers are in tests/support.py."""
from __future__ import annotations

import io

import py_trees

from recompile.compiler.diagnostics import Reporter
from recompile.compiler.emit.bt import tree_of
from recompile.compiler.emit.leaves import AbstractAction, PrimitiveAction, SetFlags, SimTimeout, WaitForFlag
from recompile.runtime.dryrun import DryRunBackend
from recompile.runtime.run import run_tree
from support import T, compile_, des, plan_, recipe, run, serve_a_drink, step


def leaves_of(tree):
    return [n for n in tree.root.iterate() if isinstance(n, (PrimitiveAction, AbstractAction))]


def test_a_chain_is_a_sequence_with_memory_and_a_sub_recipe_a_subtree_named_after_its_step():
    tree, _ = compile_(serve_a_drink())
    root = tree.root
    assert isinstance(root, py_trees.composites.Sequence) and root.memory and root.name == "ServeADrink"
    assert [c.name for c in root.children] == ["MoveBaseToGraspPose", "GraspBottle", "MoveBaseToHandoverPose",
                                               "HandoverObject", "OpenGripperForHandover"]
    grasp = root.children[1]
    assert isinstance(grasp, py_trees.composites.Sequence) and len(grasp.children) == 6


def test_leaves_carry_the_plans_primitive_designators_resources_and_path():
    plan, _ = plan_(serve_a_drink())
    tree = tree_of(plan)
    close = next(n for n in leaves_of(tree) if n.name == "CloseGripperForGrasping")
    assert (close.primitive, close.path, close.resources) == ("grasp", "GraspBottle/CloseGripperForGrasping",
                                                              ("gripper:right",))
    assert set(close.defaults) == {"deviceUsed", "objectActedOn"}


def test_unordered_steps_on_separate_grippers_are_a_parallel():
    r = recipe("R", [step("L", "open_gripper", [des("deviceUsed", "leftGripper")]),
                     step("Rt", "open_gripper", [des("deviceUsed", "rightGripper")])])
    tree, _ = compile_(r)
    assert isinstance(tree.root, py_trees.composites.Parallel)
    assert [c.name for c in tree.root.children] == ["L", "Rt"]


def test_an_abstract_step_is_an_abstract_action_and_running_it_is_refused_before_the_first_tick():
    tree, _ = compile_(recipe("R", [step("A", "wait"), step("B", "unknown")], [("A", "B")]))
    assert [type(n) for n in leaves_of(tree)] == [PrimitiveAction, AbstractAction]
    status, backend, out = run(tree)
    assert status == 1 and backend.trace == [] and out == ""


def test_an_n_shaped_order_runs_exactly_with_a_blackboard_flag():
    # a<c, b<c, b<d: no nesting of Sequence/Parallel states exactly this.
    r = recipe("N", [step(x) for x in "abcd"], [("a", "c"), ("b", "c"), ("b", "d")])
    tree, _ = compile_(r)
    waits = [n for n in tree.root.iterate() if isinstance(n, WaitForFlag)]
    sets = [(n.flags, n.value) for n in tree.root.iterate() if isinstance(n, SetFlags)]
    assert [w.flag for w in waits] == ["done_b"] and sets == [(("done_b",), False), (("done_b",), True)]
    assert tree.root.children[0].name == "done_b := false"  # cleared before anything runs
    # d must not wait for a, and c must wait for both
    status, backend, _ = run(tree, durations={"a": 9, "b": 1, "c": 1, "d": 1})
    assert status == 0
    iv = {x: backend.interval(x) for x in "abcd"}
    assert iv["d"][0] < iv["a"][1]
    assert iv["c"][0] >= max(iv["a"][1], iv["b"][1])


def test_retries_and_timeouts_are_decorators_around_the_step():
    r = recipe("R", [step("Go", "move", [des("toLocation", "x")]), step("Look", "wait",
                                                                      hints=[(T + "attempts", "2")])])
    tree, _ = compile_(r)
    go, look = tree.root.children
    assert isinstance(go, SimTimeout) and go.seconds == 120.0 and go.path == "Go" and go.primitive == "move_base"
    assert isinstance(look, py_trees.decorators.Retry) and look.num_failures == 2


def test_a_sub_recipe_with_a_timeout_reports_progress_by_its_path():
    inner = recipe("Inner", [step("A")])
    r = recipe("R", [step("Sub", "serve", [des("timeout", "5", kind="literal")], recipe=inner)])
    tree, _ = compile_(r)
    [timed] = tree.root.children
    assert isinstance(timed, SimTimeout) and (timed.path, timed.primitive) == ("Sub", "recipe")
    assert isinstance(timed.decorated, py_trees.composites.Sequence) and timed.decorated.name == "Sub"


def test_a_retried_step_succeeds_on_a_later_attempt():
    class Flaky(DryRunBackend):
        def start(self, request):
            act = super().start(request)
            act.fails = len(self.spans(request.step)) < 2
            return act

    tree, _ = compile_(recipe("R", [step("Look", "wait", hints=[(T + "attempts", "3")])]))
    backend = Flaky(default=1)
    status = run_tree(tree, backend, Reporter(), out=io.StringIO())
    assert status == 0 and [s.outcome for s in backend.trace] == ["failure", "success"]
