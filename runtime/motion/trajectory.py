"""Jerk-limited, time-optimal joint trajectories (ruckig, offline).

`plan(q0, q1, v_max, a_max, j_max, v0, a0)` computes, in one call, the
fastest trajectory from state (q0, v0, a0) to rest at q1 that respects the
velocity, acceleration and jerk limits of every joint, with all joints
synchronised so they arrive together (ruckig's time synchronisation). The
primitives then sample it with `at(t)` once per control period and hand the
position and velocity to the position controller: planning is one call in
`initialise()`, never a blocking loop.

Angles are planned as given: for a yaw joint call `unwrap_to(target, current)`
first so the base turns the short way.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from ruckig import InputParameter, Result, Ruckig, Synchronization
from ruckig import Trajectory as _RuckigTrajectory


class TrajectoryError(ValueError):
    """The limits or states are invalid (ruckig refused them)."""


@dataclass
class Trajectory:
    """A planned joint trajectory. `at(t)` clamps t to [0, duration]: before
    the start it is the start state, after the end it is at rest at q1."""

    q0: np.ndarray
    q1: np.ndarray
    duration: float
    _traj: _RuckigTrajectory

    @property
    def dofs(self) -> int:
        return len(self.q0)

    def at(self, t: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(q, dq, ddq) at time t since the start."""
        t = min(max(float(t), 0.0), self.duration)
        q, dq, ddq = self._traj.at_time(t)[:3]
        return np.asarray(q, dtype=float), np.asarray(dq, dtype=float), np.asarray(ddq, dtype=float)

    at_time = at

    def peak(self) -> tuple[np.ndarray, np.ndarray]:
        """Per-joint (min, max) position reached (ruckig's exact extrema)."""
        ext = self._traj.position_extrema
        return np.array([e.min for e in ext]), np.array([e.max for e in ext])


def plan(q0, q1, v_max, a_max, j_max, v0=None, a0=None) -> Trajectory:
    """The time-optimal trajectory from (q0, v0, a0) to rest at q1.

    All arguments are sequences of one length (the joints); v0/a0 default to
    zero. Raises TrajectoryError if ruckig rejects the input (non-positive
    limits, a start velocity or acceleration beyond the limits, ...)."""
    q0 = np.asarray(q0, dtype=float).ravel()
    q1 = np.asarray(q1, dtype=float).ravel()
    n = len(q0)
    vectors = {"q1": q1, "v_max": v_max, "a_max": a_max, "j_max": j_max,
               "v0": np.zeros(n) if v0 is None else v0, "a0": np.zeros(n) if a0 is None else a0}
    vectors = {k: np.broadcast_to(np.asarray(v, dtype=float), (n,)).copy() for k, v in vectors.items()}
    for key in ("v_max", "a_max", "j_max"):
        if not np.all(vectors[key] > 0) or not np.all(np.isfinite(vectors[key])):
            raise TrajectoryError(f"{key} must be positive and finite, got {vectors[key].tolist()}")
    if not (np.all(np.isfinite(q0)) and np.all(np.isfinite(q1))):
        raise TrajectoryError("start and goal positions must be finite")
    # A start state slightly beyond the limits (a tracking overshoot) is
    # clamped: ruckig would otherwise plan a brake-then-move profile, which
    # is fine, but would refuse a start acceleration over the limit.
    a0 = np.clip(vectors["a0"], -vectors["a_max"], vectors["a_max"])

    inp = InputParameter(n)
    inp.current_position = q0.tolist()
    inp.current_velocity = vectors["v0"].tolist()
    inp.current_acceleration = a0.tolist()
    inp.target_position = q1.tolist()
    inp.target_velocity = [0.0] * n
    inp.target_acceleration = [0.0] * n
    inp.max_velocity = vectors["v_max"].tolist()
    inp.max_acceleration = vectors["a_max"].tolist()
    inp.max_jerk = vectors["j_max"].tolist()
    inp.synchronization = Synchronization.Time

    traj = _RuckigTrajectory(n)
    try:
        result = Ruckig(n).calculate(inp, traj)
    except RuntimeError as exc:   # ruckig throws on invalid input
        raise TrajectoryError(f"ruckig rejected the trajectory: {exc}") from exc
    if result not in (Result.Working, Result.Finished):
        raise TrajectoryError(f"ruckig could not compute the trajectory ({result.name})")
    return Trajectory(q0=q0, q1=q1, duration=float(traj.duration), _traj=traj)


def wrap_angle(a: float) -> float:
    """a in (-pi, pi]."""
    a = math.fmod(a + math.pi, 2 * math.pi)
    if a <= 0:
        a += 2 * math.pi
    return a - math.pi


def unwrap_to(target: float, current: float) -> float:
    """The angle equal to `target` modulo 2 pi that is closest to `current`."""
    return current + wrap_angle(target - current)
