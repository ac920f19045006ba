"""open_door without the simulator's joint: compliantly (learning it), or along a given model.

Both perceive the handle of the closed door (its position, with the
backend's observation noise, and the panel's normal) and take it with the
compliant hand (compliance.Grip). Then:

- `CompliantOpenDoor` pulls it open by equilibrium-point control
  (compliance.pull_open) until the arc fitted to the recorded handle
  positions says 70 degrees, reading neither the door's joint nor its
  hinge; the positions and the fitted model go to `SimBackend.learned`.
- `ModelOpenDoor` takes the articulation model of the door's carrier's
  class from the backend's `DoorOpening.models`, puts its hinge where the
  carrier stands (off by the backend's Perturbation, if it has one), plans
  the handle's arc about that axis from the perceived handle (arc.py: dense
  enough to stay within 0.5 mm of the circle) and tracks it as one motion;
  the hand's compliance takes up a model a centimetre off. FAILURE at once
  when the handle leaves the modelled arc by more than 3 cm, or by more
  than 1 cm with the grip over its limit: the door does not turn that way
  (saying where the model's hinge is); when the grip is over its limit with
  the handle on the arc, naming what resists (arc.what_resists: a contact,
  a joint at its limit); or when there is no model for the carrier's class.

Both then let go, back off, rise over the door and park the arm. SUCCESS
when the door's joint is at 60 degrees or more afterwards (the one reading
of the joint, the simulated judge; also read beforehand, as "the door is
seen to be open already": SUCCESS at once). FAILURE when there is no door,
the hand is full, or the handle or its arc is out of reach.
"""
from __future__ import annotations

import math

import numpy as np

from recompile.compiler.ir import local_name
from recompile.runtime.learning.doors import LearnedDoor, RoomHinge, hinge_in_room, pose_matrix

from .. import compliance
from . import Failure, SimActivity, simulates
from .arc import Arc, ArcUnreachable, follow_arc, plan_arc, what_resists
from .door import OPEN_ENOUGH, OPEN_TO, door_to_take, let_go_and_back_off

OFF_ARC = 0.03  # m: a handle further than this from the modelled arc does not follow it
ON_ARC = 0.01  # m: a handle this close to the arc follows it; a strained grip then meets some other resistance
PRISMATIC_TRAVEL = 0.25  # m: how far a handle on a line is pulled (a drawer)


class _HandleOpening(SimActivity):
    timeout = 60.0

    def plan(self) -> None:
        sim, world = self.sim, self.sim.world
        self.door = door = door_to_take(sim, self.request)
        body = world.bodies[door]
        self.carrier = body.carrier
        self.done_already = world.door_angle(door) >= OPEN_ENOUGH
        if self.done_already:
            return
        self.before_grasp()
        # What the robot sees of the closed door: where the handle is, which way the panel faces.
        seen = world.handle_point(door) + sim.rng.normal(0.0, sim.handle_noise, 3)
        self.handle = compliance.Handle(body.body_id, body.link, tuple(float(v) for v in seen),
                                        tuple(world.door_normal(door)), local_name(door))
        self.grasp = compliance.grasp_plan(sim, self.handle)
        self.plan_opening()

    def before_grasp(self) -> None:
        """What a strategy checks before the handle is looked at."""

    def plan_opening(self) -> None:
        """What a strategy plans beyond the grasp."""

    def carrier_pose(self):
        pos, orn = self.sim.world.pose(self.carrier)
        return pose_matrix(pos, np.array(self.sim.p.getMatrixFromQuaternion(orn)).reshape(3, 3))

    def run(self):
        if self.done_already:
            return
        yield from self.opening()
        angle = self.sim.world.door_angle(self.door)
        if angle < OPEN_ENOUGH:
            raise Failure(f"door {local_name(self.door)} is at {math.degrees(angle):.0f} deg, not open "
                          f"({self.why_not()})")

    def opening(self):
        """Take the handle, open, let go and back off (never reading the door's joint)."""
        sim = self.sim
        grip = yield from compliance.take_handle(sim, self.handle, self.grasp)
        try:
            normal = yield from self.open_with(grip)
        finally:
            grip.release()
        yield from let_go_and_back_off(sim, self.door, normal)

    def open_with(self, grip):
        """Open the door held by `grip`; returns the panel's outward normal at the end."""
        raise NotImplementedError

    def why_not(self) -> str:
        return "the handle slipped?"


@simulates("open_door", "compliant")
class CompliantOpenDoor(_HandleOpening):
    """SUCCESS when the door's joint is at 60 degrees or more after the compliant pull
    (see the module docstring for FAILURE)."""

    def open_with(self, grip):
        self.pulled = yield from compliance.pull_open(self.sim, grip, angle=OPEN_TO, travel=PRISMATIC_TRAVEL)
        if self.pulled.selection is not None:
            world = self.sim.world
            self.sim.learned += (LearnedDoor(self.door, self.carrier, tuple(world.bodies[self.carrier].types),
                                             self.carrier_pose(), self.pulled.positions, self.pulled.selection),)
        return self.pulled.normal

    def why_not(self) -> str:
        p = self.pulled
        estimate = f"{math.degrees(p.opening):.0f} deg" if p.selection and p.selection.kind == "rotational" \
            else f"{p.opening * 100:.0f} cm"
        because = {"force": f"the grip pulled {p.force:.0f} N", "reach": "the handle left the arm's reach",
                   "time": "time ran out", "opened": "the fitted arc said open"}[p.stopped]
        return f"the compliant pull stopped at an estimated {estimate}: {because}"


@simulates("open_door", "model")
class ModelOpenDoor(_HandleOpening):
    """SUCCESS when the door's joint is at 60 degrees or more after following the
    modelled arc (see the module docstring for FAILURE)."""

    def before_grasp(self) -> None:
        classes = sorted(self.sim.world.bodies[self.carrier].types)
        models = self.sim.door_opening.models
        self.model = next((models[c] for c in classes if c in models), None)
        if self.model is None:
            named = ", ".join(local_name(c) for c in classes) or local_name(self.carrier)
            raise Failure(f"no articulation model for {named}")

    def plan_opening(self) -> None:
        sim = self.sim
        hinge = hinge_in_room(self.model, self.carrier_pose())
        self.hinge = RoomHinge(*sim.perturbation.perturb_hinge(hinge.centre, hinge.axis))
        c, axis = self.hinge.centre, self.hinge.axis
        h0, n0 = np.array(self.handle.point), np.array(self.handle.normal)
        self.arc = Arc(c + axis * float((h0 - c) @ axis), axis, h0, n0)  # the axis's point in the handle's plane
        self.arc_centre = self.arc.centre
        try:
            self.path = plan_arc(sim, self.arc, 0.0, OPEN_TO, self.grasp.approach[-1])
        except ArcUnreachable as exc:
            raise Failure(f"cannot follow the handle of {local_name(self.door)} along the modelled arc "
                          f"beyond {math.degrees(exc.reached):.0f} deg: {exc.reason} ({self.why_not()})") from None
        self.end_normal = self.arc.normal(OPEN_TO)

    def open_with(self, grip):
        for _ in follow_arc(self.sim, self.path):
            off = self.arc.off(grip.point())
            if off > OFF_ARC or grip.strained(self.sim.dt):
                along = f"after {math.degrees(self._along(grip.point())):.0f} deg along the modelled arc"
                if off > ON_ARC:  # the door went another way than the model's
                    raise Failure(f"{local_name(self.door)} did not follow the articulation model: {along} the "
                                  f"handle is {off * 100:.1f} cm off it and the grip pulls {grip.force():.0f} N "
                                  f"({self.why_not()})")
                raise Failure(f"{local_name(self.door)} resisted the pull along the articulation model: {along}, "
                              f"the handle on it ({off * 100:.1f} cm off), the grip pulls {grip.force():.0f} N: "
                              f"{what_resists(self.sim, grip, self.arc)}")
            yield
        return self.end_normal

    def _along(self, point) -> float:
        """How far `point` (the handle) has gone along the modelled arc (rad)."""
        a, b = np.array(self.handle.point) - self.arc_centre, np.asarray(point) - self.arc_centre
        return math.atan2(float(np.cross(a, b) @ self.hinge.axis), float(a @ b))

    def why_not(self) -> str:
        """Where the model puts the hinge, as the robot facing the door sees it."""
        n0 = np.array(self.handle.normal)
        right = np.cross(-n0, (0.0, 0.0, 1.0))
        side = float((self.arc_centre - np.array(self.handle.point)) @ right)
        return (f"the model's hinge is {abs(side) * 100:.0f} cm to the {'right' if side > 0 else 'left'} "
                f"of the handle; is it the right one?")
