"""Poses (compiler/poses.py) and their use by object models: relative poses
become global once the object's pose is known; broken chains are errors."""
from __future__ import annotations

import math

import pytest
from hypothesis import given
from hypothesis import strategies as st
from support import hinged_cabinet_ttl, room_with_cabinet_ttl

from recompile.compiler.diagnostics import Reporter
from recompile.compiler.frontend import load
from recompile.compiler.object_model import global_poses, placements
from recompile.compiler.object_reader import read_models
from recompile.compiler.poses import IDENTITY, Frame, PoseError, compose, inverse, resolve, rpy, translation
from recompile.compiler.semantic_map import read_map


def _model_and_map(tmp_path, quarter_turns=1, at=("2", "1", "0")):
    model_file, map_file = tmp_path / "cabinet.ttl", tmp_path / "room.ttl"
    model_file.write_text(hinged_cabinet_ttl())
    map_file.write_text(room_with_cabinet_ttl(yaw_quarter_turns=quarter_turns, at=at))
    reporter = Reporter()
    ontology = load(str(model_file), [], reporter, also=[str(map_file)])
    (model,) = read_models(ontology, reporter)
    semantic_map = read_map(ontology, reporter)
    assert not reporter.errors()
    return model, semantic_map


def test_the_hinge_and_the_handle_of_a_cabinet_rotated_a_quarter_turn(tmp_path):
    model, semantic_map = _model_and_map(tmp_path)
    (cabinet,) = placements(model, semantic_map.objects, semantic_map.subclasses)
    poses = global_poses(model, cabinet)
    by_name = {iri.rpartition("#")[2]: pose for iri, pose in poses.items()}
    # Rz(90°) takes (x, y) to (-y, x); then the cabinet's translation (2, 1, 0).
    # Hinge (0.2, -0.4, 0.5) in the cabinet -> (0.4, 0.2, 0.5) -> (2.4, 1.2, 0.5).
    assert translation(by_name["Hinge"]) == pytest.approx((2.4, 1.2, 0.5))
    # Handle: door (0.2, -0.2, 0.5) + (0, -0.15, 0.1) = (0.2, -0.35, 0.6) -> (0.35, 0.2, 0.6) -> (2.35, 1.2, 0.6).
    assert translation(by_name["Handle"]) == pytest.approx((2.35, 1.2, 0.6))
    assert rpy(by_name["Handle"]) == pytest.approx((0.0, 0.0, math.pi / 2))


def test_in_the_objects_own_frame_the_chain_is_composed_without_the_map(tmp_path):
    model, _ = _model_and_map(tmp_path)
    handle = next(p for p in model.parts if p.name == "Handle")
    assert translation(model.pose(handle.iri)) == pytest.approx((0.2, -0.35, 0.6))


def test_a_cycle_in_relative_to_is_an_error_at_the_matrix(tmp_path):
    path = tmp_path / "cabinet.ttl"
    # The door relative to its own handle, the handle relative to the door.
    text = hinged_cabinet_ttl().replace("re:DoorPose a knowrob:RotationMatrix3D ; knowrob:relativeTo re:TestCabinet",
                                        "re:DoorPose a knowrob:RotationMatrix3D ; knowrob:relativeTo re:Handle")
    path.write_text(text)
    reporter = Reporter()
    read_models(load(str(path), [], reporter), reporter)
    errors = reporter.errors()
    assert errors and all(e.code == "E0722" and "cycle" in e.message for e in errors)
    lines = {no for no, t in enumerate(text.splitlines(), 1) if t.startswith(("re:DoorPose", "re:HandlePose"))}
    assert {e.span.line for e in errors} <= lines


def test_a_missing_link_in_relative_to_is_an_error(tmp_path):
    path = tmp_path / "cabinet.ttl"
    path.write_text(hinged_cabinet_ttl(handle_relative_to="Nowhere"))
    reporter = Reporter()
    read_models(load(str(path), [], reporter), reporter)
    [error] = reporter.errors()
    assert error.code == "E0722" and "Nowhere, which has no pose" in error.message and error.span.line > 1


def test_resolve_names_the_chain_it_cannot_finish():
    frames = {"a": Frame("a", IDENTITY, "b"), "b": Frame("b", IDENTITY, None)}
    with pytest.raises(PoseError, match="a -> b is given in the map's frame"):
        resolve("a", frames, {}, {})
    assert resolve("a", frames, {}, {None: IDENTITY}) == IDENTITY


angles = st.floats(-math.pi, math.pi, allow_nan=False)
lengths = st.floats(-10.0, 10.0, allow_nan=False)


@st.composite
def rigid_poses(draw):
    """A rotation Rz(yaw) Ry(pitch) Rx(roll) and a translation."""
    roll, pitch, yaw = draw(angles), draw(angles), draw(angles)
    cr, sr, cp, sp, cy, sy = math.cos(roll), math.sin(roll), math.cos(pitch), math.sin(pitch), math.cos(yaw), \
        math.sin(yaw)
    r = ((cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr),
         (sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr),
         (-sp, cp * sr, cp * cr))
    t = (draw(lengths), draw(lengths), draw(lengths))
    return tuple(tuple(r[i]) + (t[i],) for i in range(3)) + ((0.0, 0.0, 0.0, 1.0),)


@given(st.lists(rigid_poses(), min_size=1, max_size=6))
def test_a_chain_composed_with_its_inverse_is_the_identity(chain):
    # The chain as relativeTo links: f0 relative to f1 relative to ... to the anchor.
    frames = {f"f{i}": Frame(f"f{i}", pose, f"f{i + 1}" if i + 1 < len(chain) else "object")
              for i, pose in enumerate(chain)}
    total = resolve("f0", frames, {}, {"object": IDENTITY})
    back = IDENTITY
    for pose in chain:  # (f_n ... f_1 f_0)^-1 = f_0^-1 f_1^-1 ... f_n^-1
        back = compose(back, inverse(pose))
    product = compose(back, total)
    for i in range(4):
        assert product[i] == pytest.approx(IDENTITY[i], abs=1e-9)
