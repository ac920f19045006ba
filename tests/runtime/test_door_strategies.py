"""open_door's strategies (runtime/sim/primitives/door_learned.py, compliance.py).

Robot 1 opens door1 of the bundled hospital room compliantly, with every
query that would tell it the door's joint or the door's link pose made to
raise while it opens (it observes the handle through its own joints);
the hinge it learns is compared with the simulated joint (2 cm, 5 degrees,
radius 2 cm). The learned hinge is written relative to cabinet1's class
(compiler/emit/articulation.py), read back as an object model and given to
robot 2 in a fresh simulation, which opens the door along the model's arc;
the same model mirrored (the hinge on the other edge) fails and says where
the model's hinge is, and a class without a model fails naming it. The
same compliant controller pulls a drawer (a prismatic joint built here) and
the fit says prismatic along the drawer's rail.
"""
from __future__ import annotations

import dataclasses
import math
import time

import numpy as np
import pybullet
import pytest
from support import ROOT, SIM_MAP as MAP, loc, perform, thing

from recompile.compiler.backend import FAILURE, SUCCESS
from recompile.compiler.diagnostics import Reporter
from recompile.compiler.emit.articulation import articulation_models, articulation_ttl, learned_hinge
from recompile.compiler.frontend import load
from recompile.compiler.object_reader import read_models
from recompile.compiler.poses import inverse
from recompile.compiler.semantic_map import read_map
from recompile.runtime.learning.doors import DoorOpening
from recompile.runtime.sim import compliance
from recompile.runtime.sim.backend import SimBackend
from recompile.runtime.sim.primitives.door_learned import CompliantOpenDoor
from recompile.runtime.sim.world import Body, World

pytestmark = pytest.mark.slow  # simulated door openings, grasps and hand-overs

RE = "http://www.roboearth.org/kb/roboearth.owl#"
DOOR = MAP + "door1"
CABINET = MAP + "cabinet1"


def backend(opening: DoorOpening) -> SimBackend:
    reporter = Reporter()
    semantic_map = read_map(load(str(ROOT / "runtime" / "worlds" / "hospital_room.owl"), [], reporter), reporter)
    return SimBackend(semantic_map, reporter, door_opening=opening)


def angle_between(a, b) -> float:
    a, b = np.asarray(a) / np.linalg.norm(a), np.asarray(b) / np.linalg.norm(b)
    return math.degrees(math.acos(min(1.0, abs(float(a @ b)))))


class Forbidden(AssertionError):
    pass


def guard_the_joint(monkeypatch, b: SimBackend, calls: list):
    """While CompliantOpenDoor.opening runs, every way to the door's joint raises."""
    active = [False]
    door_body = b.world.bodies[DOOR].body_id

    def forbid(name, original):
        def guarded(*args, **kw):
            if active[0]:
                calls.append(name)
                raise Forbidden(f"{name} called while opening compliantly")
            return original(*args, **kw)
        return guarded

    for name in ("door_angle", "handle_point", "door_normal", "hinge_frame", "_panel_centre"):
        monkeypatch.setattr(World, name, forbid(name, getattr(World, name)))
    get_state, get_states = pybullet.getJointState, pybullet.getJointStates
    # The door's link pose is the simulation's own business (the grip's spring, taking hold), never
    # what the robot observes: the handle it records is its joint readings through its kinematics.
    physics = [0]
    for name in ("__init__", "apply"):
        def in_physics(*args, _original=getattr(compliance.Grip, name), **kw):
            physics[0] += 1
            try:
                return _original(*args, **kw)
            finally:
                physics[0] -= 1
        monkeypatch.setattr(compliance.Grip, name, in_physics)
    get_link = pybullet.getLinkState
    monkeypatch.setattr(pybullet, "getLinkState", lambda body, *a, **kw: (
        forbid("getLinkState", get_link) if body == door_body and not physics[0] else get_link)(body, *a, **kw))
    monkeypatch.setattr(pybullet, "getJointState", lambda body, *a, **kw: (
        forbid("getJointState", get_state) if body == door_body else get_state)(body, *a, **kw))
    monkeypatch.setattr(pybullet, "getJointStates", lambda body, *a, **kw: (
        forbid("getJointStates", get_states) if body == door_body else get_states)(body, *a, **kw))

    class Guarded(Body):
        def __getattribute__(self, name):
            if name in ("hinge_sign", "inertial") and active[0]:
                calls.append(name)
                raise Forbidden(f"Body.{name} read while opening compliantly")
            return super().__getattribute__(name)

    b.world.bodies[DOOR].__class__ = Guarded
    opening = CompliantOpenDoor.opening

    def guarded_opening(self):
        active[0] = True
        try:
            return (yield from opening(self))
        finally:
            active[0] = False

    monkeypatch.setattr(CompliantOpenDoor, "opening", guarded_opening)


@pytest.fixture(scope="module")
def robot1():
    """Robot 1's compliant opening, and the simulated joint to judge it by."""
    b = backend(DoorOpening("compliant"))
    m = {"calls": [], "door_closed_centre": b.world.center(DOOR)}  # the closed panel's middle, for mirroring
    with pytest.MonkeyPatch.context() as monkeypatch:
        guard_the_joint(monkeypatch, b, m["calls"])
        perform(b, "move_base", loc("inReachOf", "door1"))
        t0 = time.perf_counter()
        a = perform(b, "open_door", thing(CABINET))
        m["wall"] = time.perf_counter() - t0
    m["result"] = (a.poll(), a.reason, b.world.door_angle(DOOR))
    body = b.world.bodies[DOOR]
    m["hinge"] = (*b.world.joint_axis(DOOR), float(np.hypot(*body.handle[:2])))
    m["learned"] = b.learned
    b.close()
    return m


def test_compliant_opening_opens_the_door_without_reading_its_joint(robot1):
    status, reason, angle = robot1["result"]
    assert status == SUCCESS, reason
    assert angle >= math.radians(60)
    assert robot1["calls"] == []


def test_the_learned_hinge_is_the_simulated_one(robot1):
    (learned,) = robot1["learned"]
    assert learned.door == DOOR and learned.carrier == CABINET
    assert learned.selection.kind == "rotational"
    model = learned.selection.model
    hinge, axis, radius = robot1["hinge"]
    assert angle_between(model.axis, axis) < 5
    assert float(np.dot(model.axis, axis)) > 0  # the opening turns positively about both
    centre = np.array(model.centre)
    off_axis = (centre - hinge) - axis * float((centre - hinge) @ axis)
    assert np.linalg.norm(off_axis) < 0.02
    assert model.radius == pytest.approx(radius, abs=0.02)
    assert len(learned.positions) >= 30
    # observed through the robot's joints with 1 mm of noise a coordinate: the residual is that noise
    assert 0.0005 < model.rms < 0.003


@pytest.fixture(scope="module")
def models(robot1, tmp_path_factory):
    """The learned hinge shared as an object model of cabinet1's class, and read back."""
    (learned,) = robot1["learned"]
    cls = learned.carrier_classes[0]
    hinge = learned_hinge(learned.selection.model, learned.positions[0])
    text = articulation_ttl(hinge, learned.carrier_pose, cls, learned.door, RE) + f"""
@prefix re: <{RE}> .
re:ObjModelHospitalCabinet a re:RoboEarthObjRecModelPlanar ; re:roboearthObjID "cabinet.hospital" ;
    re:providesModelFor <{cls}> .
"""
    path = tmp_path_factory.mktemp("door") / "cabinet.ttl"
    path.write_text(text, encoding="utf-8")
    reporter = Reporter()
    read = read_models(load(str(path), [], reporter), reporter)
    assert not reporter.errors(), reporter.render()
    return cls, articulation_models(read), learned.carrier_pose


def open_with_model(models_map):
    b = backend(DoorOpening("model", models_map))
    perform(b, "move_base", loc("inReachOf", "door1"))
    t0 = time.perf_counter()
    a = perform(b, "open_door", thing(CABINET))
    result = (a.poll(), a.reason, b.world.door_angle(DOOR), time.perf_counter() - t0)
    b.close()
    return result


def test_robot2_opens_the_door_along_the_downloaded_model(models):
    cls, read, _ = models
    status, reason, angle, wall = open_with_model(read)
    assert status == SUCCESS, reason
    assert angle >= math.radians(60)


def test_a_mirrored_model_fails_and_says_where_its_hinge_is(models, robot1):
    cls, read, carrier_pose = models
    h = read[cls]
    # Reflect the hinge in the panel's middle plane (in the cabinet's frame): the other edge, turning the other way.
    inv = np.array(inverse(carrier_pose))
    middle = inv[:3, :3] @ robot1["door_closed_centre"] + inv[:3, 3]
    u = np.array(h.closed) - np.array(h.centre)
    u[2] = 0.0
    u /= np.linalg.norm(u)

    def reflect(point):
        return tuple(np.array(point) - 2 * float((np.array(point) - middle) @ u) * u)

    mirrored = dataclasses.replace(h, centre=reflect(h.centre), closed=reflect(h.closed), axis=tuple(-np.array(h.axis)))
    status, reason, angle, _ = open_with_model({cls: mirrored})
    assert status == FAILURE
    assert "modelled arc" in reason and "to the right of the handle; is it the right one?" in reason, reason
    assert angle < math.radians(20)


def test_without_a_model_for_the_carrier_it_fails_naming_the_class():
    b = backend(DoorOpening("model", {RE + "IkeaExpedit2x4": None}))
    a = perform(b, "open_door", thing(CABINET))
    assert (a.poll(), a.reason) == (FAILURE, "no articulation model for Cabinet-PieceOfFurniture")
    assert b.world.door_angle(DOOR) < math.radians(1)
    b.close()
    with pytest.raises(ValueError, match="not one of"):
        DoorOpening("guess")


def add_drawer(b: SimBackend, position, yaw: float):
    """A drawer front on a prismatic joint (its rail along the front's
    outward normal, at `yaw`), with a vertical handle bar, on a fixed base:
    returns (body, the handle as the robot sees it, the rail's direction)."""
    p, cid = pybullet, b.client
    front = np.array([math.cos(yaw), math.sin(yaw), 0.0])
    orn = p.getQuaternionFromEuler((0, 0, yaw))
    panel = p.createCollisionShapeArray([p.GEOM_BOX, p.GEOM_BOX], halfExtents=[[0.01, 0.2, 0.1], [0.0075, 0.0075, 0.05]],
                                        collisionFramePositions=[[0, 0, 0], [0.05, 0, 0]], physicsClientId=cid)
    body = p.createMultiBody(0.0, -1, -1, basePosition=list(position), baseOrientation=orn, linkMasses=[1.0],
                             linkCollisionShapeIndices=[panel], linkVisualShapeIndices=[-1],
                             linkPositions=[[0, 0, 0]], linkOrientations=[[0, 0, 0, 1]],
                             linkInertialFramePositions=[[0, 0, 0]], linkInertialFrameOrientations=[[0, 0, 0, 1]],
                             linkParentIndices=[0], linkJointTypes=[p.JOINT_PRISMATIC], linkJointAxis=[[1, 0, 0]],
                             physicsClientId=cid)
    p.changeDynamics(body, 0, jointLowerLimit=0.0, jointUpperLimit=0.4, jointDamping=0.5, physicsClientId=cid)
    p.setJointMotorControl2(body, 0, p.VELOCITY_CONTROL, targetVelocity=0, force=0.3, physicsClientId=cid)
    handle = np.array(position) + front * 0.05
    return body, compliance.Handle(body, 0, tuple(handle), tuple(front), "drawer"), front


def drive(b: SimBackend, steps):
    """Advance the simulation under a motion generator; its return value."""
    while True:
        try:
            next(steps)
        except StopIteration as done:
            return done.value
        b.advance()


def test_the_same_controller_pulls_a_drawer_and_learns_a_prismatic_joint():
    b = backend(DoorOpening("compliant"))
    yaw = math.radians(200)  # facing the robot at the origin, its rail 20 degrees off the robot's axis
    body, handle, rail = add_drawer(b, (0.85, 0.2, 0.6), yaw)
    grip = drive(b, compliance.take_handle(b, handle, compliance.grasp_plan(b, handle)))
    pulled = drive(b, compliance.pull_open(b, grip, angle=math.radians(70), travel=0.2))
    grip.release()
    travelled = pybullet.getJointState(body, 0, physicsClientId=b.client)[0]
    b.close()
    assert pulled.stopped == "opened"
    assert pulled.selection.kind == "prismatic"
    assert angle_between(pulled.selection.model.direction, rail) < 5
    assert float(np.dot(pulled.selection.model.direction, rail)) > 0
    assert travelled == pytest.approx(0.2, abs=0.03)
