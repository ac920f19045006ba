"""open_gripper, grasp, release: the parallel gripper, with physical contact checks.

grasp closes the fingers (force-limited position control) on `objectActedOn`
(or, when the step names none, as the corpus's CloseGripperForGrasping, on
whatever object is between the fingers) until both fingers touch it; only
then is it held (a fixed constraint to the tool frame, SimRobot.attach), so
it moves with the hand. Closing on nothing, or on a different object than
the one named, is a failure. open_gripper while holding something releases
it (the corpus's OpenGripperForHandover); release is the same.
"""
from __future__ import annotations

from recompile.compiler.ir import local_name

from ..grounding import GroundingFailure
from . import Failure, SimActivity, gripper_to, simulates

CLOSE_TIMEOUT = 3.0


@simulates("release")
@simulates("open_gripper")
class OpenGripper(SimActivity):
    """Lets go of what it holds, then opens; SUCCESS when open (at least 80 %), FAILURE when blocked."""

    def run(self):
        sim = self.sim
        if sim.holding is not None:
            sim.let_go()
        yield from gripper_to(sim, sim.spec.gripper_max_opening)
        if sim.robot.gripper_width() < 0.8 * sim.spec.gripper_max_opening:
            raise Failure(f"gripper blocked at {sim.robot.gripper_width() * 100:.1f} cm opening")


@simulates("grasp")
class Grasp(SimActivity):
    """SUCCESS once both fingers touch the object for 0.1 s (it is then held); FAILURE when nothing is
    between the fingers, the named object is not in the world, or the fingers close without it."""

    def plan(self) -> None:
        sim = self.sim
        tool, _ = sim.robot.tool_pose()
        try:
            named = sim.grounder.object(self.request.designators, near=tool, required=False)
        except GroundingFailure as exc:
            raise Failure(str(exc)) from None
        if named is not None and sim.world.bodies[named].kind != "object":
            named = None  # e.g. deviceUsed robotRightGripper, or furniture: not the thing to hold
        between = sim.object_between_fingers()
        if named is None:
            if self.request.designators.get("objectActedOn") and sim.grounder.object(
                    self.request.designators, roles=("objectActedOn",), required=False) is None:
                d = self.request.designators["objectActedOn"][0]
                raise Failure(f"object {local_name(d.value)} is not in the world")
            named = between
        if named is None:
            raise Failure("nothing between the fingers to grasp")
        if sim.holding is not None:
            raise Failure(f"the gripper already holds {local_name(sim.holding)}")
        self.target = named

    def run(self):
        sim = self.sim
        body = sim.world.bodies[self.target].body_id
        sim.robot.set_gripper_target(0.0)
        waited = 0.0
        touching = 0.0
        while waited < CLOSE_TIMEOUT:
            yield
            waited += sim.dt
            left, right = sim.robot.finger_contacts(body)
            touching = touching + sim.dt if left and right else 0.0
            if touching >= 0.1:  # both fingers squeeze it: it is held
                sim.grip(self.target)
                return
            if sim.robot.gripper_width() < 0.004:
                break
        what = local_name(self.target)
        if sim.robot.gripper_width() < 0.004:
            raise Failure(f"grasp holds nothing: the gripper closed without touching {what}")
        raise Failure(f"grasp of {what} failed: the fingers do not both touch it")
