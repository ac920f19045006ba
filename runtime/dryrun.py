"""The dry-run backend: primitives that only take time.

Every primitive completes after a number of ticks (per step name, else per
primitive name, else the primitive's nominal duration divided by `dt`), or
fails when asked to, so compiled trees run and are tested without the
simulator. It records when each step started and ended (in ticks): the
property tests check every run against the recipe's order with this trace.

    backend = DryRunBackend(durations={"ReachToApproachPose": 3, "grasp": 1},
                            fail={"CloseGripperForGrasping"})
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Iterable, Mapping

from recompile.compiler.backend import FAILURE, RUNNING, SUCCESS, PrimitiveRequest
from recompile.compiler.primitives import DEFAULT


@dataclass
class Span:
    """One execution of a step: ticks [start, end); end is None while running."""

    step: str
    primitive: str
    start: int
    end: int | None = None
    outcome: str = RUNNING  # RUNNING, SUCCESS, FAILURE or "stopped"
    path: str = ""  # sub-recipe steps / step, as in progress lines


class DryActivity:
    """A primitive in a dry run: RUNNING until its tick count is reached."""

    __slots__ = ("backend", "done_at", "fails", "span", "reason")

    def __init__(self, backend: "DryRunBackend", ticks: int, fails: bool, span: Span):
        self.backend = backend
        self.done_at = backend.tick + ticks
        self.fails = fails
        self.span = span
        self.reason = ""

    def poll(self) -> str:
        span = self.span
        if span.end is not None:
            return span.outcome
        if self.backend.tick < self.done_at:
            return RUNNING
        span.end = self.backend.tick
        if self.fails:
            self.reason = f"dry run: failure requested for {span.step}"
            span.outcome = FAILURE
        else:
            span.outcome = SUCCESS
        return span.outcome

    def stop(self) -> None:
        if self.span.end is None:
            self.span.end = self.backend.tick
            self.span.outcome = "stopped"


class DryRunBackend:
    """Backend whose primitives take `durations` ticks and fail for `fail`.

    `durations` and `fail` are keyed by step name or primitive name (step
    names win); `default` ticks (None: the primitive's nominal seconds / dt,
    at least 1) for the rest. `time` is `tick * dt` simulated seconds.
    """

    def __init__(self, durations: Mapping[str, int] | None = None, fail: Iterable[str] = (),
                 default: int | None = None, dt: float = 0.1):
        self.durations = dict(durations or {})
        self.fail = frozenset(fail)
        self.default = default
        self.dt = dt
        self.tick = 0
        self.trace: list[Span] = []

    @property
    def time(self) -> float:
        return self.tick * self.dt

    def ticks_for(self, request: PrimitiveRequest) -> int:
        if request.step in self.durations:
            return int(self.durations[request.step])
        if request.name in self.durations:
            return int(self.durations[request.name])
        if self.default is not None:
            return self.default

        prim = DEFAULT.primitives.get(request.name)
        return max(1, round(prim.seconds / self.dt)) if prim is not None else 1

    def start(self, request: PrimitiveRequest) -> DryActivity:
        span = Span(request.step, request.name, self.tick, path=request.options.get("path", request.step))
        self.trace.append(span)
        fails = request.step in self.fail or request.name in self.fail
        return DryActivity(self, self.ticks_for(request), fails, span)

    def advance(self) -> None:
        self.tick += 1

    # -- what the tests ask of a finished run ------------------------------

    def spans(self, step: str) -> list[Span]:
        return [s for s in self.trace if s.step == step]

    def started(self) -> list[str]:
        return [s.step for s in self.trace]

    def interval(self, path: str) -> tuple[int, int] | None:
        """First start and last end of a step, or of every leaf of a sub-recipe
        step (by path); None if it never ran."""
        spans = [s for s in self.trace if s.path == path or s.path.startswith(path + "/")]
        if not spans:
            return None
        ends = [s.end if s.end is not None else self.tick for s in spans]
        return min(s.start for s in spans), max(ends)
