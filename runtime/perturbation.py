"""Small seeded errors of a simulated run: physics that holds must hold under them.

A `Perturbation` is a value a caller hands to the simulation
(`SimBackend(..., perturbation=...)`, `Options.perturbation` for `--run`
and the experiment): from its `seed` alone it draws, with its own
`numpy.random.default_rng(seed)` (no process-wide state, so two runs in one
process do not disturb each other),

- the robot's start pose off by up to `base_xy` m in x and in y and
  `base_yaw_deg` degrees (uniform), as a base that is not quite where it
  was put;
- an articulation model's hinge off by up to `hinge_xy` m in x and in y and
  its axis tilted by up to `hinge_axis_deg` degrees (uniform, in a uniform
  direction), as a model learned by another robot is;
- Gaussian noise of `handle_noise` m on each coordinate of every handle
  position the robot observes (its joint readings through its kinematic
  model, compliance.Grip.observed; the grasp's perception of the closed
  handle too).

`Perturbation.none()` draws nothing (offsets 0) but keeps the default
observation noise, which a run without a perturbation has too.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

HANDLE_NOISE = 0.001  # m: the default observation noise (encoders and the arm's calibration)


@dataclass(frozen=True)
class Perturbation:
    seed: int = 0
    base_xy: float = 0.02
    base_yaw_deg: float = 2.0
    hinge_xy: float = 0.01
    hinge_axis_deg: float = 2.0
    handle_noise: float = HANDLE_NOISE

    def __post_init__(self):
        for name in ("base_xy", "base_yaw_deg", "hinge_xy", "hinge_axis_deg", "handle_noise"):
            value = getattr(self, name)
            if not (math.isfinite(value) and value >= 0):
                raise ValueError(f"perturbation {name} must be a finite number >= 0, got {value!r}")

    @classmethod
    def none(cls) -> Perturbation:
        """No offsets; the default observation noise, seed 0."""
        return cls(0, 0.0, 0.0, 0.0, 0.0, HANDLE_NOISE)

    def _draws(self, stream: int) -> np.random.Generator:
        # One generator per kind of error, so adding draws of one kind keeps the others' values.
        return np.random.default_rng((self.seed, stream))

    def base_offset(self) -> tuple[float, float, float]:
        """(dx, dy, dyaw rad) to add to the robot's start pose."""
        u = self._draws(1).uniform(-1.0, 1.0, 3)
        return (float(u[0] * self.base_xy), float(u[1] * self.base_xy), math.radians(float(u[2] * self.base_yaw_deg)))

    def hinge_error(self) -> tuple[np.ndarray, float, float]:
        """(centre offset, m, horizontal; axis tilt, rad; the tilt's direction, rad about z)."""
        g = self._draws(2)
        dx, dy = g.uniform(-1.0, 1.0, 2) * self.hinge_xy
        tilt = math.radians(float(g.uniform(0.0, 1.0)) * self.hinge_axis_deg)
        return np.array([dx, dy, 0.0]), tilt, float(g.uniform(0.0, 2 * math.pi))

    def observation_rng(self) -> np.random.Generator:
        """The generator of the handle observations' noise."""
        return self._draws(3)

    def perturb_hinge(self, centre, axis) -> tuple[np.ndarray, np.ndarray]:
        """A hinge (a point on it, its unit axis) with this perturbation's error."""
        offset, tilt, towards = self.hinge_error()
        axis = np.asarray(axis, dtype=float)
        side = np.cross(axis, (math.cos(towards), math.sin(towards), 0.0))
        if np.linalg.norm(side) < 1e-9:
            side = np.cross(axis, (1.0, 0.0, 0.0))
        side /= np.linalg.norm(side)
        tilted = axis * math.cos(tilt) + np.cross(side, axis) * math.sin(tilt)  # axis turned by `tilt` about `side`
        return np.asarray(centre, dtype=float) + offset, tilted / np.linalg.norm(tilted)
