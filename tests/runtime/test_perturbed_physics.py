"""The physics holds under small seeded errors (runtime/perturbation.py), not by one machine's rounding.

Each door strategy (the simulator's joint, compliant, along a model), the
grasp and the hand-over run under ten seeded perturbations: the robot's
start pose up to 2 cm and 2 degrees off, a followed model's hinge up to
1 cm and 2 degrees off, 1 mm of noise on every handle observation. On the
cheapest setup that exercises them: the robot starts where move_base puts
it for the task (found once, unperturbed), plus the seed's offset; the
bottle's grasp starts with the door already open. Every run must succeed
with margin: the grip on the handle stays well under its force limit, the
learned hinge within 2 cm and 5 degrees of the simulated joint.
"""
from __future__ import annotations

import math

import numpy as np
import pybullet
import pytest
from support import ROOT, SIM_MAP as MAP, loc, perform, thing

from recompile.compiler.backend import FAILURE, RUNNING, SUCCESS, PrimitiveRequest
from recompile.compiler.diagnostics import Reporter
from recompile.compiler.emit.articulation import LearnedHinge
from recompile.compiler.frontend import load
from recompile.compiler.poses import inverse
from recompile.compiler.semantic_map import read_map
from recompile.runtime.learning.doors import DoorOpening, pose_matrix
from recompile.runtime.perturbation import Perturbation
from recompile.runtime.sim import compliance
from recompile.runtime.sim.backend import SimBackend
from recompile.runtime.sim.world import Body

DOOR, CABINET, BOTTLE, BED = MAP + "door1", MAP + "cabinet1", MAP + "bottle1", MAP + "bed1"

pytestmark = pytest.mark.slow  # simulated door openings, grasps and hand-overs

SEEDS = range(10)
MARGIN = 0.6 * compliance.FORCE_LIMIT  # N: the most a successful pull may ask of the grip


def semantic_map():
    reporter = Reporter()
    return read_map(load(str(ROOT / "runtime" / "worlds" / "hospital_room.owl"), [], reporter), reporter)


def backend(start=None, perturbation=None, opening=None) -> SimBackend:
    return SimBackend(semantic_map(), Reporter(), start_pose=start, perturbation=perturbation, door_opening=opening)


def open_the_door(b: SimBackend) -> None:
    """Set the door 80 degrees open (the state, not a motion: for the grasp's setup)."""
    body = b.world.bodies[DOOR]
    pybullet.resetJointState(body.body_id, body.link, math.radians(80), 0.0, physicsClientId=b.client)


@pytest.fixture(scope="module")
def poses():
    """Where move_base puts the robot for the door, the bottle and the bed; the door's true hinge
    relative to cabinet1, as an articulation model (centre, axis, closed handle, radius)."""
    b = backend()
    out = {}
    for key, target in (("door", "door1"), ("bottle", "bottle1"), ("bed", "bed1")):
        if key == "bottle":
            open_the_door(b)
        a = perform(b, "move_base", loc("inReachOf", target))
        assert a.poll() == SUCCESS, a.reason
        out[key] = b.robot.base_pose()
        if key == "door":
            point, axis = b.world.joint_axis(DOOR)
            closed = b.world.handle_point(DOOR, 0.0)
            pos, orn = b.world.pose(CABINET)
            inv = np.array(inverse(pose_matrix(pos, np.array(pybullet.getMatrixFromQuaternion(orn)).reshape(3, 3))))
            to_cab = lambda v, w=1.0: inv[:3, :3] @ np.asarray(v) + w * inv[:3, 3]  # noqa: E731
            radius = float(np.linalg.norm((closed - point) - axis * float((closed - point) @ axis)))
            out["model"] = LearnedHinge(tuple(to_cab(point)), tuple(to_cab(axis, 0.0)), tuple(to_cab(closed)),
                                        radius, 0.0, math.radians(70))
            out["classes"] = sorted(b.world.bodies[CABINET].types)
    b.close()
    return out


def watch_the_grip(monkeypatch):
    """Record the largest force any grip applies while it holds (the wrist sensor's readings)."""
    peak = [0.0]
    apply = compliance.Grip.apply

    def watched(self, dt):
        apply(self, dt)
        peak[0] = max(peak[0], self.force())

    monkeypatch.setattr(compliance.Grip, "apply", watched)
    return peak


def open_under(seed: int, poses, opening: DoorOpening, monkeypatch):
    b = backend(poses["door"], Perturbation(seed), opening)
    peak = watch_the_grip(monkeypatch)
    a = b.start(PrimitiveRequest("open_door", "open_door", thing(CABINET)))
    while a.poll() == RUNNING and b.time < 90:
        b.advance()
        peak[0] = max(peak[0], b.door_hold_force())  # the simulator's joint strategy holds the door rigidly
    result = {"status": a.poll(), "reason": a.reason, "angle": b.world.door_angle(DOOR), "peak": peak[0],
              "learned": b.learned, "joint": b.world.joint_axis(DOOR)}
    b.close()
    return result


def assert_opened_with_margin(r: dict) -> None:
    """The door opened past 60 degrees and the grip never pulled near its limit."""
    assert r["status"] == SUCCESS, r["reason"]
    assert r["angle"] >= math.radians(60)
    assert r["peak"] < MARGIN


@pytest.mark.parametrize("seed", SEEDS)
def test_the_simulators_joint_opens_the_door_under_perturbation(seed, poses, monkeypatch):
    r = open_under(seed, poses, DoorOpening("world"), monkeypatch)
    assert_opened_with_margin(r)


@pytest.mark.parametrize("seed", SEEDS)
def test_the_compliant_opening_learns_the_hinge_under_perturbation(seed, poses, monkeypatch):
    r = open_under(seed, poses, DoorOpening("compliant"), monkeypatch)
    assert_opened_with_margin(r)
    (learned,) = r["learned"]
    model = learned.selection.model
    assert learned.selection.kind == "rotational"
    point, axis = r["joint"]
    assert math.degrees(math.acos(min(1.0, abs(float(np.dot(model.axis, axis)))))) < 5
    d = np.array(model.centre) - point
    assert np.linalg.norm(d - axis * float(d @ axis)) < 0.02
    # the fit's residual is the observation noise (1 mm a coordinate), not a wrong circle
    assert model.rms < 3 * Perturbation(seed).handle_noise


@pytest.mark.parametrize("seed", SEEDS)
def test_following_a_model_a_centimetre_off_opens_the_door(seed, poses, monkeypatch):
    models = {c: poses["model"] for c in poses["classes"]}
    r = open_under(seed, poses, DoorOpening("model", models), monkeypatch)
    assert_opened_with_margin(r)


@pytest.mark.parametrize("seed", SEEDS)
def test_the_grasp_and_the_hand_over_under_perturbation(seed, poses):
    b = backend(poses["bottle"], Perturbation(seed))
    open_the_door(b)
    steps = [("reach", loc("inFrontOf-Generally", "bottle1")), ("open_gripper", {}),
             ("reach", loc("inCenterOf", "bottle1")), ("grasp", thing(BOTTLE)), ("lift", thing(BOTTLE)),
             ("reach", loc(name="parkingpose")), ("move_base", loc("inReachOf", "bed1")),
             ("hand_over", loc("aboveOf", "bed1"))]
    for name, designators in steps:
        a = perform(b, name, designators)
        assert a.poll() == SUCCESS, f"{name}: {a.reason}"
        if name == "lift":
            assert b.robot.finger_contacts(b.world.bodies[BOTTLE].body_id) == (True, True)
    for _ in range(60):
        b.advance()
    assert b.holding is None and b.world.support_of(BOTTLE) == BED
    b.close()


def test_a_blocked_door_names_what_blocks_it_not_the_model(poses):
    """The handle stays on the modelled arc while a post in the door's swing stops the panel:
    the failure says what the door touches, not that the model is wrong."""
    models = {c: poses["model"] for c in poses["classes"]}
    b = backend(poses["door"], Perturbation.none(), DoorOpening("model", models))
    hinge, _ = b.world.joint_axis(DOOR)
    at = hinge + 0.5 * (b.world.handle_point(DOOR, math.radians(40)) - hinge)  # the panel's middle at 40 degrees
    shape = pybullet.createCollisionShape(pybullet.GEOM_BOX, halfExtents=[0.02, 0.02, 0.3], physicsClientId=b.client)
    post = pybullet.createMultiBody(0.0, shape, -1, basePosition=[at[0], at[1], 0.3], physicsClientId=b.client)
    b.world.bodies[MAP + "post1"] = Body(MAP + "post1", "furniture", post, (0.04, 0.04, 0.6))
    a = perform(b, "open_door", thing(CABINET))
    angle = b.world.door_angle(DOOR)
    b.close()
    assert a.poll() == FAILURE
    assert "resisted the pull along the articulation model" in a.reason, a.reason
    assert "door1 touches post1" in a.reason, a.reason
    assert "is it the right one?" not in a.reason
    assert angle < math.radians(45)


def test_a_perturbation_is_its_seed_and_nothing_else():
    a, b = Perturbation(3), Perturbation(3)
    assert a.base_offset() == b.base_offset() and a.base_offset() != Perturbation(4).base_offset()
    dx, dy, dyaw = a.base_offset()
    assert abs(dx) <= 0.02 and abs(dy) <= 0.02 and abs(dyaw) <= math.radians(2)
    centre, axis = a.perturb_hinge((1.0, 2.0, 0.5), (0.0, 0.0, 1.0))
    assert np.linalg.norm(centre[:2] - (1.0, 2.0)) <= 0.01 * math.sqrt(2) and centre[2] == 0.5
    assert math.degrees(math.acos(float(axis[2]))) <= 2.0 + 1e-9
    assert Perturbation.none().base_offset() == (0.0, 0.0, 0.0)
    with pytest.raises(ValueError, match="base_xy"):
        Perturbation(0, base_xy=-1.0)


def test_the_same_seed_gives_the_same_run(poses, monkeypatch):
    """The noise comes from the backend's own seeded generator: two runs of one seed observe the
    same handle positions; another seed observes others."""
    first, again, other = (open_under(seed, poses, DoorOpening("compliant"), monkeypatch) for seed in (5, 5, 6))
    assert first["learned"][0].positions == again["learned"][0].positions
    assert first["learned"][0].positions != other["learned"][0].positions
