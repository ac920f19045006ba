"""The learned hinge in KnowRob's vocabulary (compiler/emit/articulation.py):
observed in one room, fitted (runtime/learning), written relative to the
cabinet, read back by compiler/object_model.py and placed in another room
by that room's cabinet pose: the hinge is where the door really turns."""
from __future__ import annotations

import math

import numpy as np
import pytest
from support import hinged_cabinet_ttl

from recompile.compiler.diagnostics import Reporter
from recompile.compiler.emit.articulation import LearnedHinge, articulation_ttl
from recompile.compiler.frontend import load
from recompile.compiler.ir import local_name
from recompile.compiler.object_reader import read_models
from recompile.compiler.poses import compose
from recompile.runtime.learning.articulation import select

RE = "http://www.roboearth.org/kb/roboearth.owl#"


def placed(yaw_deg, x, y, z=0.0):
    c, s = math.cos(math.radians(yaw_deg)), math.sin(math.radians(yaw_deg))
    return ((c, -s, 0.0, x), (s, c, 0.0, y), (0.0, 0.0, 1.0, z), (0.0, 0.0, 0.0, 1.0))


# The true hinge, relative to the cabinet: vertical, at (0.3, -0.4, 0.5); the
# handle 0.35 m from it along the cabinet's -y when the door is closed.
TRUE_HINGE = placed(-90, 0.3, -0.4, 0.5)


def observed_handle(cabinet_pose, opening=math.radians(85), n=120, noise=0.002, seed=7):
    """Handle positions in the map while the door opens about the true hinge."""
    hinge = compose(cabinet_pose, TRUE_HINGE)
    t = np.linspace(0.0, opening, n)
    local = np.column_stack([0.35 * np.cos(t), 0.35 * np.sin(t), np.zeros(n), np.ones(n)])
    world = (np.array(hinge) @ local.T).T[:, :3]
    return world + np.random.default_rng(seed).normal(0.0, noise, world.shape)


def learned(cabinet_pose) -> LearnedHinge:
    p = observed_handle(cabinet_pose)
    chosen = select(p)
    assert chosen.kind == "rotational"
    m = chosen.model
    return LearnedHinge(m.centre, m.axis, tuple(p[0]), m.radius, m.minimum, m.maximum)


def test_a_hinge_learned_in_one_room_is_right_in_another(tmp_path):
    room1 = placed(90, 2.0, 1.0)  # the first robot's cabinet
    ttl = articulation_ttl(learned(room1), room1, RE + "TestCabinet", RE + "Door", RE)
    path = tmp_path / "cabinet.ttl"
    path.write_text(hinged_cabinet_ttl() + "\n" + ttl, encoding="utf-8")
    reporter = Reporter()
    (model,) = read_models(load(str(path), [], reporter), reporter)
    assert not reporter.errors(), reporter.render()
    hinge = next(j for j in model.joints if j.name == "LearnedHinge")
    assert hinge.kind == "hinged" and local_name(hinge.child) == "Door" and local_name(hinge.parent) == "TestCabinet"
    assert hinge.turn_radius == pytest.approx(0.35, abs=0.01)
    assert hinge.limits[0] == pytest.approx(0.0, abs=0.02) and hinge.limits[1] == pytest.approx(math.radians(85), abs=0.03)

    room2 = placed(180, 5.0, 3.0, 0.1)  # the second robot's cabinet, elsewhere and turned
    got, want = np.array(model.pose(hinge.iri, room2)), np.array(compose(room2, TRUE_HINGE))
    assert np.linalg.norm(got[:3, 3] - want[:3, 3]) < 0.02  # on the axis, at the handle's height
    axis_error = math.degrees(math.acos(min(1.0, float(got[:3, 2] @ want[:3, 2]))))
    assert axis_error < 5
    # x points at the closed handle: the handle at joint value 0 is where it was
    closed = got[:3, 3] + hinge.turn_radius * got[:3, 0]
    assert np.linalg.norm(closed - (want[:3, 3] + 0.35 * want[:3, 0])) < 0.02


def test_the_written_numbers_are_plain_and_the_hinge_needs_an_axis():
    h = LearnedHinge((0.0, 0.0, 0.0), (0.0, 0.0, 1.0), (0.3, 0.0, 0.0), 0.3, 0.0, 1.0)
    ttl = articulation_ttl(h, placed(0, 0, 0), RE + "C", RE + "D", RE)
    assert '"-0.0"' not in ttl and "e-1" not in ttl
    with pytest.raises(ValueError):
        articulation_ttl(LearnedHinge((0, 0, 0), (0, 0, 0), (1, 0, 0), 1, 0, 1), placed(0, 0, 0), RE + "C", RE + "D", RE)


def test_removing_a_learned_hinge_leaves_the_model_as_it_was_before():
    from rdflib import Graph
    from rdflib.compare import isomorphic

    from recompile.compiler.emit.articulation import remove_hinge

    h = LearnedHinge((0.0, 0.0, 0.0), (0.0, 0.0, 1.0), (0.3, 0.0, 0.0), 0.3, 0.0, 1.0)
    before = Graph().parse(data=hinged_cabinet_ttl(), format="turtle")
    with_hinge = Graph().parse(data=hinged_cabinet_ttl() + "\n" + articulation_ttl(
        h, placed(0, 0, 0), RE + "TestCabinet", RE + "Door", RE, name="TestLearnedHinge"), format="turtle")
    added = len(with_hinge) - len(before)
    assert remove_hinge(with_hinge, RE + "TestLearnedHinge") == added > 0
    assert isomorphic(with_hinge, before)
    assert remove_hinge(with_hinge, RE + "TestLearnedHinge") == 0  # nothing left to remove


def test_a_downloaded_hinge_is_followed_unless_the_robot_is_told_to_learn(tmp_path):
    from types import SimpleNamespace

    from recompile.runner import COMPLIANT, door_opening

    h = LearnedHinge((0.0, 0.0, 0.0), (0.0, 0.0, 1.0), (0.3, 0.0, 0.0), 0.3, 0.0, 1.0)
    path = tmp_path / "cabinet.ttl"
    path.write_text(hinged_cabinet_ttl() + "\n" + articulation_ttl(
        h, placed(0, 0, 0), RE + "TestCabinet", RE + "Door", RE, name="TestLearnedHinge"), encoding="utf-8")
    with_model = load(str(path), [], Reporter())

    def session(capabilities, supplied, learn=False):
        return SimpleNamespace(options=SimpleNamespace(match=SimpleNamespace(robot="robot.owl"),
                                                       run=SimpleNamespace(learn=learn)),
                               from_xml=False, robot=SimpleNamespace(capabilities=frozenset(capabilities)),
                               downloads=SimpleNamespace(supplied=supplied))

    assert door_opening(session({COMPLIANT}, [with_model])).strategy == "model"
    assert door_opening(session({COMPLIANT}, [with_model], learn=True)).strategy == "compliant"
    assert door_opening(session({COMPLIANT}, [])).strategy == "compliant"
    assert door_opening(session((), [with_model], learn=True)).strategy == "model"  # it cannot learn
    assert door_opening(session((), [])) is None
