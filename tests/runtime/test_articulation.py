"""Articulation learning (runtime/learning/articulation.py): the candidate
models fitted to noisy handle positions, and the one BIC selects."""
from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings, strategies as st

from recompile.runtime.learning.articulation import select


def unit(v):
    v = np.asarray(v, dtype=float)
    return v / np.linalg.norm(v)


def door(centre, axis, radius, opening, n, noise, seed):
    """Handle positions of a door turning `opening` rad about `axis` through `centre`."""
    axis = unit(axis)
    u = unit(np.cross(axis, [1.0, 0.0, 0.0] if abs(axis[0]) < 0.9 else [0.0, 1.0, 0.0]))
    v = np.cross(axis, u)
    t = np.linspace(0.0, opening, n)
    p = np.asarray(centre) + radius * (np.outer(np.cos(t), u) + np.outer(np.sin(t), v))
    return p + np.random.default_rng(seed).normal(0.0, noise, p.shape)


def angle_between(a, b):
    return math.degrees(math.acos(min(1.0, abs(float(np.dot(unit(a), unit(b)))))))


def distance_to_line(point, origin, direction):
    d = np.asarray(point) - np.asarray(origin)
    return float(np.linalg.norm(d - np.dot(d, unit(direction)) * unit(direction)))


def test_a_door_is_rotational_with_its_hinge_radius_and_opening():
    # A cabinet door: hinge vertical at (1.2, 0.4), handle 0.35 m from it, opened 80 degrees.
    p = door([1.2, 0.4, 0.9], [0, 0, 1], 0.35, math.radians(80), 200, 0.002, seed=1)
    chosen = select(p)
    assert chosen.kind == "rotational"
    m = chosen.model
    assert distance_to_line(m.centre, [1.2, 0.4, 0.9], [0, 0, 1]) < 0.02
    assert angle_between(m.axis, [0, 0, 1]) < 5
    assert m.axis[2] > 0  # the opening is positive about it (counter-clockwise seen from above)
    assert m.radius == pytest.approx(0.35, abs=0.01)
    assert m.minimum == pytest.approx(0.0, abs=0.02) and m.maximum == pytest.approx(math.radians(80), abs=0.03)
    assert [c.bic for c in chosen.candidates] == sorted(c.bic for c in chosen.candidates)


def test_a_door_opening_clockwise_has_its_axis_pointing_down():
    p = door([0.0, 0.0, 0.0], [0, 0, -1], 0.4, math.radians(60), 100, 0.002, seed=2)
    m = select(p).model
    assert m.axis[2] < -0.99 and m.maximum == pytest.approx(math.radians(60), abs=0.03)


def test_a_drawer_is_prismatic_and_a_handle_that_stays_is_rigid():
    rng = np.random.default_rng(3)
    travel = np.linspace(0.0, 0.3, 150)
    drawer = np.array([0.5, 0.2, 0.6]) + np.outer(travel, unit([1, 0.2, 0])) + rng.normal(0, 0.002, (150, 3))
    chosen = select(drawer)
    assert chosen.kind == "prismatic"
    assert angle_between(chosen.model.direction, [1, 0.2, 0]) < 2
    assert chosen.model.maximum == pytest.approx(0.3, abs=0.01)
    still = np.array([0.5, 0.2, 0.6]) + rng.normal(0, 0.002, (80, 3))
    assert select(still).kind == "rigid"


@settings(max_examples=60, deadline=None)
@given(cx=st.floats(-3, 3), cy=st.floats(-3, 3), cz=st.floats(0, 2),
       ax=st.floats(-1, 1), ay=st.floats(-1, 1), az=st.floats(-1, 1),
       radius=st.floats(0.15, 0.8), opening=st.floats(math.radians(60), math.radians(120)),
       n=st.integers(60, 200), seed=st.integers(0, 2 ** 16))
def test_any_hinge_is_recovered_within_2_cm_and_5_degrees(cx, cy, cz, ax, ay, az, radius, opening, n, seed):
    # A door opened 60 degrees or more, observed at 60 or more positions with 2 mm noise.
    if math.hypot(ax, ay, az) < 0.3:
        return  # no direction to speak of
    p = door([cx, cy, cz], [ax, ay, az], radius, opening, n, 0.002, seed)
    chosen = select(p)
    assert chosen.kind == "rotational"
    m = chosen.model
    assert distance_to_line(m.centre, [cx, cy, cz], [ax, ay, az]) < 0.02
    assert angle_between(m.axis, [ax, ay, az]) < 5
    assert abs(m.radius - radius) < 0.02
    assert abs(m.maximum - opening) < math.radians(5)


@pytest.mark.parametrize("bad", [[[0, 0, 0]], [[0, 0], [1, 1]], [[0, 0, float("nan")], [1, 1, 1]]])
def test_too_few_or_broken_positions_are_refused(bad):
    with pytest.raises(ValueError):
        select(bad)
