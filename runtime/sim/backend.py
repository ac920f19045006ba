"""`SimBackend`: the primitives performed in PyBullet (compiler/backend.py's Backend).

One backend is one PyBullet client (DIRECT unless --gui) holding the world
built from a semantic map (world.py) and the robot (robot.py, the URDF of
runtime/robots). `start(request)` grounds and plans a primitive at once
(primitives/) and returns it as the Activity; `advance()`, called by the tick
loop after every tree tick, moves every running activity on by one control
period (`DT` = 1/60 s: the activities set the controllers' targets, then
physics takes `SUBSTEPS` = 3 steps of 1/180 s, with 20 solver iterations:
the cheapest setting under which every physical test still holds). `time`
is simulated seconds.
Nothing is random but the noise of what the robot observes, drawn from the
backend's own generator seeded by its `Perturbation` (runtime/perturbation.py),
and every query sorts, so two runs with the same perturbation end in the same state.

Also kept here: what the robot holds (and where each held object was picked
up, which grounding needs), the grip on a door handle, timing statistics of
the planners for benchmarks/sim.py, and the pictures (record.py), written by
`close()` after the run.
"""
from __future__ import annotations

import math
import os
import sys

import numpy as np

from recompile.compiler.diagnostics import Abort, Reporter, Span
from recompile.compiler.ir import local_name
from recompile.compiler.backend import FAILURE, RUNNING, PrimitiveRequest
from recompile.compiler.world import SemanticMap, merge_subclasses
from recompile.runtime.learning.doors import DoorOpening, LearnedDoor
from recompile.runtime.perturbation import Perturbation
from recompile.runtime.robots import URDF_PATH, RobotDescriptionError, RobotSpec, urdf_of

from .grounding import Grounder, GroundingFailure
from .record import Camera, PictureError, Recorder, check_target, write_png
from .world import build_world

DT = 1.0 / 60.0
SUBSTEPS = 3
BETWEEN = 0.06  # m: an object this close to the tool frame is between the fingers


class Refused:
    """The Activity of a primitive the simulation does not have."""

    def __init__(self, reason: str):
        self.reason = reason

    def poll(self) -> str:
        return FAILURE

    def stop(self) -> None:
        pass


def _implementations(door_opening: str = "world") -> dict:
    """The simulation's activity for each primitive it performs, by the name
    compiler/primitives.py declares it under (what `PrimitiveRequest.name`
    carries): what primitives/ registers with `@simulates`, open_door the
    one of the strategy `door_opening` names. A primitive declared
    unavailable in the simulation is refused before the run (E0408); one a
    user declares and nothing here performs, at its start (`Refused`)."""
    from .primitives import implementations  # placo and ruckig (IK, trajectories): with the first run

    return {name: variants.get(door_opening, variants[""]) for name, variants in implementations().items()}


class SimBackend:
    """The simulation in the world `semantic_map` (compiler/world.py); `urdf` None for
    the bundled robot; `subclasses` the recipe's class ancestry, added to the world's;
    `door_opening` how open_door works (runtime/learning/doors.py; default: along the
    simulator's own joint). After compliant openings, `learned` holds what they observed.
    `perturbation` (runtime/perturbation.py) puts the robot's start off, a followed model's
    hinge off and noise on what the robot observes of handles; None: no offsets, the default
    observation noise, seed 0."""

    def __init__(self, semantic_map, reporter: Reporter | None = None, urdf=None, start_pose=None,
                 gui: bool = False, subclasses=None, snapshot: str | None = None, record: str | None = None,
                 door_opening: DoorOpening | None = None, perturbation: Perturbation | None = None):
        # The simulator's libraries load with the first backend, after `prepare`'s and the
        # world's checks, which a bad picture target or world fails without them.
        import pybullet as p

        from recompile.runtime.motion.ik import ArmIK

        from .robot import SimRobot

        self.p = p
        self.reporter = reporter if reporter is not None else Reporter()
        self.client, windowed = -1, False
        if gui:
            # PyBullet's window exits the whole process when there is no X server, so look first.
            if sys.platform.startswith("linux") and not os.environ.get("DISPLAY"):
                self.reporter.warning("W0704", "--gui: no display (DISPLAY is not set); running without the window")
            else:
                self.client = p.connect(p.GUI)
                windowed = self.client >= 0
                if self.client < 0:
                    self.reporter.warning("W0704", "--gui: PyBullet could not open its window; running without it")
        if self.client < 0:
            self.client = p.connect(p.DIRECT)
        cid = self.client
        p.resetSimulation(physicsClientId=cid)
        p.setPhysicsEngineParameter(fixedTimeStep=DT / SUBSTEPS, numSolverIterations=20, deterministicOverlappingPairs=1,
                                    physicsClientId=cid)
        p.setGravity(0, 0, -9.81, physicsClientId=cid)
        plane = p.createCollisionShape(p.GEOM_PLANE, physicsClientId=cid)
        floor_vis = p.createVisualShape(p.GEOM_BOX, halfExtents=[6, 6, 0.001], rgbaColor=(0.93, 0.93, 0.9, 1),
                                        physicsClientId=cid)
        self.floor = p.createMultiBody(0, plane, floor_vis, physicsClientId=cid)
        if not windowed:  # offscreen, the floor is the pictures' white background: a third of the cost (record.py)
            p.changeVisualShape(self.floor, -1, rgbaColor=(0, 0, 0, 0), physicsClientId=cid)
        self.world = build_world(semantic_map, cid, self.reporter)
        spec = RobotSpec.from_urdf(urdf or URDF_PATH)
        if start_pose is None:  # in the map's room, when it poses one (world.py)
            start_pose = self.world.start_pose(spec.footprint_radius)
        self.perturbation = perturbation or Perturbation.none()
        start_pose = tuple(float(v + d) for v, d in zip(start_pose, self.perturbation.base_offset()))
        self.rng = self.perturbation.observation_rng()  # this run's observation noise, its own generator
        self.handle_noise = self.perturbation.handle_noise
        self.robot = SimRobot(cid, spec.urdf_path, base_pose=start_pose, spec=spec)
        self.spec = spec
        self.ik = ArmIK(spec.urdf_path, spec)
        self.grounder = Grounder(self.world, merge_subclasses(semantic_map.subclasses, subclasses or {}))
        self.activities: list = []
        self.steps = 0
        self.holding: str | None = None
        self.held: dict[str, np.ndarray] = {}
        self.perceived: dict[str, str] = {}
        self.stats: list[tuple[str, float]] = []
        self._door_grip: int | None = None
        self.springs: list = []  # compliant holds (compliance.Grip): each applies its force every physics step
        self.door_opening = door_opening or DoorOpening()
        self.learned: tuple[LearnedDoor, ...] = ()
        self._primitives = _implementations(self.door_opening.strategy)
        self.snapshot, self.recorder = snapshot, None
        self._camera, self._caption = None, ""
        if snapshot or record:
            self._camera = Camera(p, cid, [b.body_id for b in self.world.bodies.values()] + [self.robot.body_id])
            if record:
                self.recorder = Recorder(record, self._camera)
                self._capture()
        self._check_start()

    def _check_start(self) -> None:
        x, y, _ = self.robot.base_pose()
        from recompile.runtime.motion.placement import box_distance  # casadi: only when placing

        for name, box in zip(self.world.obstacle_names(), self.world.obstacles()):
            if box_distance(x, y, box) < self.spec.footprint_radius:
                self.reporter.warning("W0705", f"the robot starts inside {local_name(name)} at ({x:.2f}, {y:.2f})",
                                      Span(self.world.map.path, 1, 1))

    # --- Backend protocol ----------------------------------------------------
    @property
    def time(self) -> float:
        return self.steps * DT

    def start(self, request: PrimitiveRequest):
        cls = self._primitives.get(request.name)
        if cls is None:
            return Refused(f"primitive {request.name} is not available in the simulation")
        activity = cls(self, request)
        activity.begin()
        if activity.status == RUNNING:
            self.activities.append(activity)
        return activity

    def advance(self) -> None:
        for activity in list(self.activities):
            activity.tick(DT)
        self.activities = [a for a in self.activities if a.status == RUNNING]
        self.robot.step_control()
        for _ in range(SUBSTEPS):
            for spring in self.springs:  # external forces last one physics step each
                spring.apply(DT / SUBSTEPS)
            self.p.stepSimulation(physicsClientId=self.client)
        self.steps += 1
        if self.recorder is not None and self.steps % self.recorder.every == 0:
            self._capture()

    def _capture(self) -> None:
        """A frame of the recording: the running steps captioned, the camera on the
        robot and what they act on (the last caption stays between two steps)."""
        running = self.activities
        if running:
            self._caption = "  |  ".join(f"{a.request.options.get('path', a.request.step)}  {a.request.name}"
                                         for a in running)
        x, y, _ = self.robot.base_pose()
        points = [(x, y, 0.5)]
        for a in running:
            focus = self._focus(a.request)
            if focus is not None:
                points.append(tuple(self.world.center(focus)))
        self.recorder.capture(self._caption, points)

    def _focus(self, request) -> str | None:
        """The body a request is about: what it acts on, else what its location is relative to."""
        try:
            found = self.grounder.object(request.designators, required=False)
            if found is None:
                for role in sorted(request.designators):
                    for d in request.designators[role]:
                        ref = self.grounder.reference(d) if d.facts else None
                        if ref is not None:
                            return ref[1]
            return found
        except GroundingFailure:
            return None

    def close(self) -> None:
        """After the run (runtime/run.py calls it): write the snapshot and the
        recording, if asked for, and disconnect. Closing twice does nothing."""
        if self.client < 0:
            return

        try:
            if self.snapshot:
                write_png(self.snapshot, self._camera.frame())
            if self.recorder is not None:
                self.recorder.write()
        except (PictureError, OSError) as exc:
            self.reporter.error("E0705", f"cannot write picture: {exc}")
        self.p.disconnect(physicsClientId=self.client)
        self.client = -1

    finish = close

    # --- what primitives use -------------------------------------------------
    dt = DT

    def hold_still(self) -> None:
        """Freeze base and arm where they are (a halted or failed primitive)."""
        self.robot.set_base_target(*self.robot.base_pose())
        self.robot.set_arm_target(self.robot.arm_q())

    def shoulder(self) -> np.ndarray:
        x, y, yaw = self.robot.base_pose()
        ox, oy, oz = self.spec.shoulder_offset
        return np.array([x + ox * math.cos(yaw) - oy * math.sin(yaw), y + ox * math.sin(yaw) + oy * math.cos(yaw), oz])

    def held_height(self) -> float:
        if self.holding is None:
            return 0.0
        lo, hi = self.world.aabb(self.holding)
        return float(hi[2] - lo[2])

    def object_between_fingers(self) -> str | None:
        tool, _ = self.robot.tool_pose()
        best = None
        for iri in sorted(self.world.bodies):
            if self.world.bodies[iri].kind != "object":
                continue
            d = float(np.linalg.norm(self.world.center(iri) - tool))
            if d < BETWEEN and (best is None or d < best[0]):
                best = (d, iri)
        return best[1] if best else None

    def grip(self, iri: str) -> None:
        self.held[iri] = self.world.center(iri)
        self.robot.attach(self.world.bodies[iri].body_id)
        self.holding = iri

    def let_go(self) -> None:
        self.robot.detach()
        if self.holding is not None:
            self.held.pop(self.holding, None)
        self.holding = None

    def hold_door(self, door: str) -> None:
        """Grip the door at its handle: a point-to-point constraint between the tool and the panel."""
        p, b = self.p, self.world.bodies[door]
        tool, _ = self.robot.tool_pose()
        com = np.array(b.handle) - np.array(b.inertial)  # constraint frames are relative to the link's centre of mass
        handle = self.world.handle_point(door)
        com = com + self._in_link(door, tool - handle)
        self._door_grip = p.createConstraint(self.robot.body_id, self.robot.tool_link, b.body_id, b.link,
                                             p.JOINT_POINT2POINT, (0, 0, 0), (0, 0, 0), com.tolist(),
                                             physicsClientId=self.client)
        p.changeConstraint(self._door_grip, maxForce=300, physicsClientId=self.client)

    def _in_link(self, door: str, v) -> np.ndarray:
        _, orn = self.world.hinge_frame(door)
        rot = np.array(self.p.getMatrixFromQuaternion(orn)).reshape(3, 3)
        return rot.T @ np.asarray(v)

    def door_hold_force(self) -> float:
        """The force the hold of hold_door applies now (N; 0 when it holds nothing)."""
        if self._door_grip is None:
            return 0.0
        return float(np.linalg.norm(self.p.getConstraintState(self._door_grip, physicsClientId=self.client)[:3]))

    def let_go_door(self) -> None:
        if self._door_grip is not None:
            self.p.removeConstraint(self._door_grip, physicsClientId=self.client)
        self._door_grip = None

    def object_classes(self) -> tuple[str, ...]:
        """Every class of the world's bodies, sorted (for the simulated robot's self-model,
        compiler.srdl.selfmodel_for_sim, which perceives the world through ground truth)."""
        return tuple(sorted({c for b in self.world.bodies.values() for t in b.types for c in self.world.map.ancestry(t)}))

    def final_state(self) -> tuple:
        """Every body's pose, every door's angle and every robot joint (for comparing runs)."""
        return self.world.state() + (("robot", tuple(float(v) for v in self.robot.joint_state())),)


def prepare(snapshot: str | None, record: str | None, reporter: Reporter) -> None:
    """Before the world is read for `--run`: --snapshot / --record checked (a bad
    target is E0704 and `Abort`). (PyBullet's banner on import is the command's
    to silence: src/recompile/cli.py.)"""
    for picture, suffixes in ((snapshot, (".png",)), (record, (".gif", ".mp4"))):
        if picture:
            try:
                check_target(picture, suffixes)
            except PictureError as exc:
                reporter.error("E0704", str(exc))
                raise Abort() from None


def make_backend(semantic_map: SemanticMap, reporter: Reporter, *, robot: str | None = None, gui: bool = False,
                 subclasses=None, snapshot: str | None = None, record: str | None = None,
                 door_opening: DoorOpening | None = None, perturbation: Perturbation | None = None) -> SimBackend:
    """The simulation for `recompile RECIPE --run` in the world `semantic_map`
    (read by the compiler side), with `robot` (--robot: a URDF, or an SRDL
    self-model with its URDF beside it under the same name; any other
    self-model is for matching only and the bundled robot runs). A bad URDF
    is a diagnostic and `Abort`."""
    urdf = urdf_of(robot)
    if urdf is not None:
        try:
            RobotSpec.from_urdf(urdf)
        except RobotDescriptionError as exc:
            reporter.error("E0706", str(exc), Span(urdf, 1, 1))
            raise Abort() from None
    return SimBackend(semantic_map, reporter, urdf=urdf, gui=gui, subclasses=subclasses,
                      snapshot=snapshot, record=record, door_opening=door_opening, perturbation=perturbation)
