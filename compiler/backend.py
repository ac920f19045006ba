"""The contract between behaviour-tree leaves and what performs the primitives.

Declared on the compiler side, beside the primitives it names
(compiler/primitives.py), because the compiled leaves (compiler/emit/leaves.py)
call it; the runtime implements it. A leaf never moves anything itself. In
`initialise()` it asks the backend to `start` a `PrimitiveRequest` and gets an
`Activity`; each `update()` polls the activity; `terminate()` on interruption
calls `stop()`. Backends: `runtime.dryrun.DryRunBackend` (ticks only) and the
simulation (`runtime.sim.SimBackend`, PyBullet). The tick loop (runtime/run.py)
calls `backend.advance()` once after every tree tick, which is where the
simulation steps physics by one control period.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Mapping, Protocol

from .ir import Designator

RUNNING, SUCCESS, FAILURE = "running", "success", "failure"


@dataclass(frozen=True)
class PrimitiveRequest:
    """What a leaf asks for: primitive `name` (see compiler/primitives.py),
    for the step named `step`, with its designators by role local name
    (`objectActedOn`, `toLocation`, `fromLocation`, `deviceUsed`, ...) and the
    robot resources it occupies (`base`, `arm`, `gripper`, ...)."""

    name: str
    step: str
    designators: Mapping[str, tuple[Designator, ...]] = field(default_factory=dict)
    resources: tuple[str, ...] = ()
    options: Mapping[str, str] = field(default_factory=dict)


class Activity(Protocol):
    """A primitive in progress. `poll()` returns RUNNING, SUCCESS or FAILURE;
    after FAILURE, `reason` says why in one line a user understands."""

    reason: str

    def poll(self) -> str: ...

    def stop(self) -> None: ...


class Backend(Protocol):
    """What performs primitives: `start` one (raising, or returning an
    Activity that fails, when it cannot), `advance` the world by one control
    period, and tell the simulated `time`."""

    def start(self, request: PrimitiveRequest) -> Activity: ...

    def advance(self) -> None: ...

    @property
    def time(self) -> float: ...  # simulated seconds since the start
