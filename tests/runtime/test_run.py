"""`--run`: the tick loop, progress lines, summary, exit status (runtime/run.py)."""
from __future__ import annotations

import io
import re
import textwrap
import threading
from concurrent.futures import ThreadPoolExecutor


from recompile.compiler.diagnostics import Reporter
from recompile.compiler.backend import RUNNING
from recompile.compiler.emit.leaves import SetFlags
from recompile.runtime.dryrun import DryRunBackend
from recompile.runtime.run import run_tree
from support import BUNDLED, compile_, des, recipe, serve_a_drink, step

LINE = re.compile(r"^\[ *\d+\.\d\d s\] (\S+)  (\w+)  (started|success|failure: .+|stopped)$")
SUMMARY = re.compile(r"^success: (\w+) in (\d+\.\d) s simulated, (\d+\.\d) s wall \(real-time factor ([\d.]+|inf)\)$")


def run(tree, backend) -> tuple[int, list[str]]:
    out = io.StringIO()
    status = run_tree(tree, backend, Reporter(), out=out)
    return status, out.getvalue().splitlines()


def test_dry_run_of_a_corpus_recipe_from_the_command_line(cli, corpus):
    res = cli(str(corpus / "knowrob/knowrob_actions/owl/serve_drink.owl"), "-I", str(corpus), "--run", "--dry-run")
    assert res.status == 0, res.err
    *progress, summary = res.out.splitlines()
    assert all(LINE.match(line) for line in progress), progress
    m = SUMMARY.match(summary)
    assert m and m.group(1) == "ServeADrink"
    started = [LINE.match(x).group(1) for x in progress if x.endswith("started")]
    assert started[:3] == ["MoveBaseToGraspPose", "GraspObjectWithRightGripper/ReachToApproachPose",
                           "GraspObjectWithRightGripper/OpenGripperForGrasping"]
    assert len(started) == 10 and sum(x.endswith("success") for x in progress) == 10
    assert "Traceback" not in res.err


def test_run_prints_no_tree_unless_asked(cli):
    res = cli(str(BUNDLED), "--run", "--dry-run")
    assert res.status == 0 and not any(line.startswith("[-]") for line in res.out.splitlines())
    res = cli(str(BUNDLED), "--run", "--dry-run", "--emit", "tree")
    assert res.status == 0 and res.out.startswith("[-] ServeADrink  (recipe)\n")  # before the run: the summary is last
    assert res.out.rstrip("\n").splitlines()[-1].startswith("success: ServeADrink")


def test_progress_lines_give_simulated_time_path_and_primitive():
    tree, _ = compile_(serve_a_drink())
    status, lines = run(tree, DryRunBackend(default=2, dt=0.5))
    assert status == 0
    assert lines[:4] == ["[    0.00 s] MoveBaseToGraspPose  move_base  started",
                         "[    1.00 s] MoveBaseToGraspPose  move_base  success",
                         "[    1.00 s] GraspBottle/ReachToApproachPose  reach  started",
                         "[    2.00 s] GraspBottle/ReachToApproachPose  reach  success"]
    assert SUMMARY.match(lines[-1]).group(2) == "10.0"


def test_a_failing_step_ends_the_run_with_its_reason():
    tree, _ = compile_(serve_a_drink())
    status, lines = run(tree, DryRunBackend(default=1, fail={"CloseGripperForGrasping"}))
    assert status == 1
    assert lines[-1] == ("failure: step GraspBottle/CloseGripperForGrasping (grasp): "
                         "dry run: failure requested for CloseGripperForGrasping")
    assert not any("HandoverObject" in line for line in lines)


class Raising:
    """An activity that raises while running (a simulator bug)."""

    reason = ""

    def poll(self):
        raise RuntimeError("joint 7 exceeded its limit")

    def stop(self):
        pass


class Exploding(DryRunBackend):
    def start(self, request):
        act = super().start(request)
        if request.step == "HandoverObject":
            return Raising()
        if request.step == "Refuse":
            raise ValueError("no such arm")
        return act


def test_an_exception_inside_an_activity_is_that_steps_failure():
    tree, _ = compile_(serve_a_drink())
    status, lines = run(tree, Exploding(default=1))
    assert status == 1
    assert "HandoverObject  reach  failure: joint 7 exceeded its limit" in lines[-2]
    assert lines[-1] == "failure: step HandoverObject (reach): joint 7 exceeded its limit"


def test_an_exception_when_starting_is_that_steps_failure():
    tree, _ = compile_(recipe("R", [step("Refuse")]))
    status, lines = run(tree, Exploding(default=1))
    assert (status, lines[-1]) == (1, "failure: step Refuse (wait): no such arm")


def test_a_primitive_timeout_counts_simulated_time_and_stops_the_step():
    tree, _ = compile_(recipe("R", [step("Go", "move", [des("toLocation", "x")])]))
    backend = DryRunBackend(durations={"Go": 5000}, dt=0.1)
    status, lines = run(tree, backend)
    assert status == 1
    assert lines[-1] == "failure: step Go (move_base): timed out after 120 s"
    assert backend.trace[0].outcome == "stopped" and 1200 <= backend.trace[0].end <= 1202


def test_parallel_siblings_are_stopped_when_a_step_fails():
    tree, _ = compile_(recipe("R", [step("Go", "move", [des("toLocation", "x")]), step("Bad")]))
    backend = DryRunBackend(durations={"Go": 50, "Bad": 2}, fail={"Bad"})
    status, lines = run(tree, backend)
    assert status == 1 and "[    0.20 s] Go  move_base  stopped" in lines
    assert {s.step: s.outcome for s in backend.trace} == {"Go": "stopped", "Bad": "failure"}


def test_a_backend_that_breaks_between_ticks_fails_the_run():
    class Broken(DryRunBackend):
        def advance(self):
            raise OSError("physics server died")

    tree, _ = compile_(recipe("R", [step("A")]))
    status, lines = run(tree, Broken(default=3))
    assert (status, lines[-1]) == (1, "failure: the backend failed: physics server died")


def test_running_abstract_steps_is_refused_before_the_first_tick(cli, tmp_path):
    path = tmp_path / "juggle.owl"
    path.write_text(textwrap.dedent("""\
        Prefix: : <http://example.org/juggle.owl#>
        Prefix: knowrob: <http://knowrob.org/kb/knowrob.owl#>
        Ontology: <http://example.org/juggle.owl>
        Class: :Juggle
            SubClassOf: knowrob:Action
        Class: :WaitABit
            SubClassOf: knowrob:Waiting
        Class: :Show
            SubClassOf: knowrob:Action,
                knowrob:subAction some :Juggle,
                knowrob:subAction some :WaitABit
        """))
    res = cli(str(path), "--run", "--dry-run")
    assert res.status == 1
    assert res.out == ""  # not a single tick
    assert re.search(r"juggle\.owl:\d+:\d+: error: cannot run Show: no primitive performs step Juggle \[E0404\]",
                     res.err)
    assert "Traceback" not in res.err


POURING = """\
    Prefix: : <http://example.org/pour.owl#>
    Prefix: knowrob: <http://knowrob.org/kb/knowrob.owl#>
    Ontology: <http://example.org/pour.owl>
    Class: :PourIt
        SubClassOf: knowrob:Pouring
    Class: :PourAgain
        SubClassOf: knowrob:Pouring
    Class: :WaitABit
        SubClassOf: knowrob:Waiting
    Class: :Serve
        SubClassOf: knowrob:Action,
            knowrob:subAction some :WaitABit,
            knowrob:subAction some :PourIt,
            knowrob:subAction some :PourAgain
    """


def test_a_primitive_the_simulation_does_not_perform_is_refused_before_the_run(cli, tmp_path):
    path = tmp_path / "pour.owl"
    path.write_text(textwrap.dedent(POURING))
    res = cli(str(path), "--run")
    assert res.status == 1
    assert res.out == ""  # no world built, not a single tick
    [line] = [x for x in res.err.splitlines() if "E0408" in x]
    assert re.fullmatch(r".*pour\.owl:\d+:\d+: error: cannot run Serve in the simulation: it does not perform pour "
                        r"\(steps PourAgain, PourIt\) \[E0408\]", line), res.err
    assert "the simulation does not perform it yet" in res.err and "Traceback" not in res.err


def test_the_dry_run_performs_what_the_simulation_does_not(cli, tmp_path):
    path = tmp_path / "pour.owl"
    path.write_text(textwrap.dedent(POURING))
    res = cli(str(path), "--run", "--dry-run")
    assert res.status == 0 and "E0408" not in res.err
    assert res.out.splitlines()[-1].startswith("success: Serve")


def test_a_bt_cpp_xml_is_refused_at_the_node_the_simulation_does_not_perform(cli, tmp_path):
    path = tmp_path / "pour.xml"
    path.write_text('<?xml version="1.0"?>\n<root BTCPP_format="4" main_tree_to_execute="T">\n'
                    '  <BehaviorTree ID="T">\n    <Sequence>\n      <Wait name="W"/>\n'
                    '      <Crack name="C" objectActedOn="egg1"/>\n    </Sequence>\n  </BehaviorTree>\n</root>\n')
    res = cli(str(path), "--run")
    assert res.status == 1 and res.out == ""
    assert re.search(r"pour\.xml:6:7: error: cannot run T in the simulation: it does not perform crack \(step C\) "
                     r"\[E0408\]", res.err), res.err


def test_a_run_that_never_ends_gives_up():
    class Forever(Raising):
        def poll(self):
            return RUNNING

    class Stuck(DryRunBackend):
        def start(self, request):
            return Forever()

    tree, _ = compile_(recipe("R", [step("A")]))
    out = io.StringIO()
    status = run_tree(tree, Stuck(dt=1.0), Reporter(), out=out, max_seconds=30)
    assert status == 1 and out.getvalue().splitlines()[-1] == "failure: R did not finish within 30 s simulated"


def test_designators_reach_the_backend_through_the_blackboard():
    import py_trees

    from recompile.compiler.ir import Designator

    key = "steps/GraspBottle/ReachForObjectPose/toLocation"  # in the run's namespace
    got = {}

    class Spy(DryRunBackend):
        def start(self, request):
            got[request.step] = [d.value for d in request.designators.get("toLocation", ())]
            if request.step == "ReachToApproachPose":  # as perception would, while the recipe runs
                reach = next(n for n in tree.root.iterate() if getattr(n, "path", "") == "GraspBottle/ReachForObjectPose")
                writer = py_trees.blackboard.Client(name="perception", namespace=reach.run)
                writer.register_key(key, access=py_trees.common.Access.WRITE)
                writer.set(key, (Designator("toLocation", "individual", "seen-bottle-pose"),))
                writer.unregister(clear=False)
            return super().start(request)

    tree, _ = compile_(serve_a_drink())
    assert run_tree(tree, Spy(default=1), Reporter(), out=io.StringIO()) == 0
    assert got["ReachForObjectPose"] == ["seen-bottle-pose"]
    assert got["HandoverObject"] == ["http://example.org/test.owl#handPose-handover1"]


class Lockstep:
    """Runs that advance their clocks together: each `step` returns once every
    run still going has reached it (a run that ends `leave`s)."""

    def __init__(self, runs: int):
        self.cond = threading.Condition()
        self.going, self.arrived, self.round = runs, 0, 0

    def step(self) -> None:
        with self.cond:
            self.arrived += 1
            this = self.round
            self._maybe_next()
            assert self.cond.wait_for(lambda: self.round != this, timeout=30), "the other run is stuck"

    def leave(self) -> None:
        with self.cond:
            self.going -= 1
            self._maybe_next()

    def _maybe_next(self) -> None:
        if self.arrived and self.arrived >= self.going:
            self.arrived, self.round = 0, self.round + 1
            self.cond.notify_all()


def test_two_runs_of_one_recipe_in_two_threads_keep_their_own_flags():
    import py_trees

    # a<c, b<c, b<d: c waits for b through a flag. Both runs tick in step; b ends at
    # tick 1 in one and at tick 6 in the other, so a shared flag would start the
    # other's c before its b has ended.
    r = recipe("N", [step(x) for x in "abcd"], [("a", "c"), ("b", "c"), ("b", "d")])
    lockstep = Lockstep(2)
    namespaces = []

    class InStep(DryRunBackend):
        def start(self, request):
            namespaces.extend(n.run for n in trees[self.index].root.iterate() if isinstance(n, SetFlags))
            return super().start(request)

        def advance(self):
            super().advance()
            lockstep.step()

    def one_run(index: int):
        backend = InStep(durations={"a": 1, "b": 1 if index == 0 else 6, "c": 1, "d": 1})
        backend.index = index
        try:
            return run(trees[index], backend)[0], backend
        finally:
            lockstep.leave()

    trees = [compile_(r)[0] for _ in range(2)]
    with ThreadPoolExecutor(max_workers=2) as pool:
        results = list(pool.map(one_run, range(2)))
    for status, backend in results:
        assert status == 0
        assert backend.interval("c")[0] >= backend.interval("b")[1]
    assert results[1][1].interval("c")[0] >= 6
    assert len(set(namespaces)) == 2  # one namespace per run
    assert not [k for k in py_trees.blackboard.Blackboard.storage if k.startswith(tuple(namespaces))]
