"""perceive and wait: the primitives that move nothing.

perceive succeeds when the object its `objectActedOn` names (or one of the
class it names) is in the world: the simulation's perception is ground
truth, so it looks for one control period and reports the body it found;
an object the world does not have is a failure. wait lets simulated time
pass (`options["duration"]` seconds, default 1).
"""
from __future__ import annotations

from ..grounding import GroundingFailure
from . import Failure, SimActivity, simulates


@simulates("perceive")
class Perceive(SimActivity):
    """SUCCESS after one control period when the object is in the world; FAILURE when it is not."""

    def plan(self) -> None:
        sim = self.sim
        tool, _ = sim.robot.tool_pose()
        try:
            self.found = sim.grounder.object(self.request.designators, roles=("objectActedOn", "deviceUsed"),
                                             near=tool)
        except GroundingFailure as exc:
            raise Failure(str(exc)) from None

    def run(self):
        yield
        self.sim.perceived[self.request.step] = self.found


@simulates("wait")
class Wait(SimActivity):
    """SUCCESS after `duration` simulated seconds; FAILURE when the duration is not a number."""

    def plan(self) -> None:
        try:
            self.duration = float(self.request.options.get("duration", 1.0))
        except ValueError:
            raise Failure(f"wait: duration {self.request.options.get('duration')!r} is not a number") from None
        self.timeout = self.duration + 1.0

    def run(self):
        t = 0.0
        while t + 1e-9 < self.duration:
            t += self.sim.dt
            yield
