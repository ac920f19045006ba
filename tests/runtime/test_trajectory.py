"""ruckig trajectories: start and end at the right states, respect every limit, arrive together."""
from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from recompile.runtime.motion.trajectory import TrajectoryError, plan, unwrap_to, wrap_angle
from recompile.runtime.robots import default_spec

SAMPLES = 400


def _check_limits(traj, v_max, a_max, j_max):
    ts = np.linspace(0, traj.duration, SAMPLES)
    qs, vs, accs = zip(*(traj.at(t) for t in ts))
    vs, accs = np.array(vs), np.array(accs)
    assert np.all(np.abs(vs) <= np.asarray(v_max) * (1 + 1e-6) + 1e-9)
    assert np.all(np.abs(accs) <= np.asarray(a_max) * (1 + 1e-6) + 1e-9)
    # jerk by finite differences of the sampled acceleration
    if traj.duration > 0:
        dt = ts[1] - ts[0]
        jerk = np.diff(accs, axis=0) / dt
        assert np.all(np.abs(jerk) <= np.asarray(j_max) * (1 + 1e-3) + 1e-6)
    return np.array(qs)


def test_arm_move_starts_and_ends_at_rest_at_the_given_positions():
    spec = default_spec()
    v, a, j = spec.limit_arrays(spec.arm_joints)
    q0 = np.array(spec.home_arm_q)
    q1 = q0 + np.array([0.8, -0.5, 1.2, -0.9, 0.3, 0.6, -1.5])
    traj = plan(q0, q1, v, a, j)
    start, end = traj.at(0), traj.at(traj.duration)
    np.testing.assert_allclose(start[0], q0, atol=1e-9)
    np.testing.assert_allclose(start[1], 0, atol=1e-9)
    np.testing.assert_allclose(end[0], q1, atol=1e-9)
    np.testing.assert_allclose(end[1], 0, atol=1e-9)
    np.testing.assert_allclose(end[2], 0, atol=1e-9)
    # after the end the trajectory stays at rest at the goal
    np.testing.assert_allclose(traj.at(traj.duration + 5)[0], q1, atol=1e-9)
    _check_limits(traj, v, a, j)


def test_joints_are_synchronised_no_joint_arrives_early():
    traj = plan([0, 0], [1.0, 0.1], [1, 1], [2, 2], [10, 10])
    # the short joint is slowed down: halfway in time both are half-way, and
    # shortly before the end the short one has not arrived yet
    q, _, _ = traj.at(traj.duration / 2)
    assert q[0] == pytest.approx(0.5, abs=1e-6) and q[1] == pytest.approx(0.05, abs=1e-6)
    q, dq, _ = traj.at(0.9 * traj.duration)
    assert q[1] < 0.1 - 1e-4 and dq[1] > 0


def test_duration_is_time_optimal_for_a_single_joint():
    # rest-to-rest over distance d with v, a, j: with d large the profile
    # reaches v_max and the duration is d/v + v/a + a/j
    d, v, a, j = 5.0, 1.0, 2.0, 10.0
    traj = plan([0], [d], [v], [a], [j])
    assert traj.duration == pytest.approx(d / v + v / a + a / j, rel=1e-6)


def test_moving_start_state_is_continued_smoothly():
    traj = plan([0.0], [1.0], [1.0], [2.0], [10.0], v0=[0.5], a0=[0.3])
    q, dq, ddq = traj.at(0)
    assert dq[0] == pytest.approx(0.5) and ddq[0] == pytest.approx(0.3)
    assert traj.at(traj.duration)[0][0] == pytest.approx(1.0)


def test_zero_distance_has_zero_duration():
    traj = plan([0.3, -0.2], [0.3, -0.2], [1, 1], [1, 1], [1, 1])
    assert traj.duration == 0
    np.testing.assert_allclose(traj.at(1.0)[0], [0.3, -0.2])


@pytest.mark.parametrize("bad", [dict(v_max=[0.0]), dict(a_max=[-1.0]), dict(j_max=[math.inf])])
def test_invalid_limits_are_refused_with_a_reason(bad):
    args = dict(q0=[0.0], q1=[1.0], v_max=[1.0], a_max=[1.0], j_max=[1.0]) | bad
    with pytest.raises(TrajectoryError, match="must be positive"):
        plan(**args)


def test_non_finite_goal_is_refused():
    with pytest.raises(TrajectoryError, match="finite"):
        plan([0.0], [math.nan], [1.0], [1.0], [1.0])


vectors = st.lists(st.floats(-3, 3, allow_nan=False), min_size=3, max_size=3)
limits = st.lists(st.floats(0.2, 4.0), min_size=3, max_size=3)


@settings(max_examples=40)
@given(q0=vectors, q1=vectors, v=limits, a=limits, j=st.lists(st.floats(1.0, 40.0), min_size=3, max_size=3))
def test_any_rest_to_rest_plan_respects_limits_and_ends_at_goal(q0, q1, v, a, j):
    traj = plan(q0, q1, v, a, j)
    qs = _check_limits(traj, v, a, j)
    np.testing.assert_allclose(qs[-1], q1, atol=1e-7)
    np.testing.assert_allclose(qs[0], q0, atol=1e-9)
    lo, hi = traj.peak()
    # rest to rest: no overshoot beyond the start and goal
    assert np.all(lo >= np.minimum(q0, q1) - 1e-7) and np.all(hi <= np.maximum(q0, q1) + 1e-7)


@given(target=st.floats(-20, 20), current=st.floats(-20, 20))
def test_unwrap_turns_the_short_way(target, current):
    u = unwrap_to(target, current)
    assert abs(u - current) <= math.pi + 1e-9
    assert math.isclose(math.cos(u), math.cos(target), abs_tol=1e-9)
    assert math.isclose(math.sin(u), math.sin(target), abs_tol=1e-9)
    assert -math.pi < wrap_angle(target) <= math.pi
