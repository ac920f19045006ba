"""The dry-run backend (runtime/dryrun.py)."""
from __future__ import annotations

from recompile.compiler.backend import FAILURE, RUNNING, SUCCESS, PrimitiveRequest
from recompile.runtime.dryrun import DryRunBackend


def req(step: str, name: str = "reach") -> PrimitiveRequest:
    return PrimitiveRequest(name, step, {}, (), {"path": f"R/{step}"})


def poll_until_done(backend, activity, limit=100):
    for _ in range(limit):
        status = activity.poll()
        if status != RUNNING:
            return status
        backend.advance()
    raise AssertionError("never finished")


def test_a_primitive_takes_its_configured_ticks():
    b = DryRunBackend(durations={"A": 3})
    act = b.start(req("A"))
    assert [act.poll() for _ in range(1)] == [RUNNING]
    b.advance(), b.advance()
    assert act.poll() == RUNNING
    b.advance()
    assert act.poll() == SUCCESS and act.poll() == SUCCESS
    [span] = b.trace
    assert (span.step, span.path, span.start, span.end, span.outcome) == ("A", "R/A", 0, 3, SUCCESS)


def test_step_durations_win_over_primitive_durations_and_defaults():
    b = DryRunBackend(durations={"A": 2, "grasp": 5}, default=7)
    assert b.ticks_for(req("A", "grasp")) == 2
    assert b.ticks_for(req("B", "grasp")) == 5
    assert b.ticks_for(req("C", "reach")) == 7


def test_without_configuration_the_nominal_duration_is_used():
    b = DryRunBackend(dt=0.5)
    assert b.ticks_for(req("Go", "move_base")) == 10  # 5 s nominal
    assert b.ticks_for(req("X", "no_such_primitive")) == 1


def test_failure_on_request_with_a_reason():
    b = DryRunBackend(fail={"A"}, default=2)
    act = b.start(req("A"))
    assert poll_until_done(b, act) == FAILURE
    assert "A" in act.reason
    ok = b.start(req("B"))
    assert poll_until_done(b, ok) == SUCCESS


def test_stopping_records_the_interruption():
    b = DryRunBackend(default=10)
    act = b.start(req("A"))
    b.advance()
    act.stop()
    assert (b.trace[0].end, b.trace[0].outcome) == (1, "stopped")
    assert act.poll() == "stopped"


def test_time_and_intervals():
    b = DryRunBackend(default=2, dt=0.25)
    a = b.start(req("A"))
    poll_until_done(b, a)
    c = b.start(PrimitiveRequest("reach", "C", {}, (), {"path": "R/Sub/C"}))
    poll_until_done(b, c)
    assert b.time == 1.0
    assert b.interval("R/Sub") == (2, 4)
    assert b.interval("R") == (0, 4)
    assert b.interval("R/Nothing") is None
