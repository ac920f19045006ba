"""Articulation models learned from observed handle positions (Sturm,
Stachniss, Burgard: "A Probabilistic Framework for Learning Kinematic
Models of Articulated Objects", JAIR 2011).

While a robot opens a door compliantly it records where the handle is;
`select(positions)` fits the candidate models to those positions and picks
the one with the lowest Bayesian information criterion,

    BIC = -2 log L + k log n,

the likelihood of the positions under the model with isotropic Gaussian
noise of `sigma` metres (the sensing and control error; Sturm et al. take
it as given too, rather than estimate it, so a perfect fit does not make
the likelihood unbounded), k the model's parameters, n the observations:

- `Rigid` (k = 3): the handle does not move; its position.
- `Prismatic` (k = 5): a line, a point on it and its direction (a drawer);
  the range travelled along it.
- `Rotational` (k = 6): a circle, its centre, the axis direction and the
  radius (a door on a hinge); the range of angles it turned through.

The models of motion are candidates only when some position is more than
`MOTION` noise widths from the positions' mean: a handle that stays put
within its noise is rigid, however well a tiny circle fits the noise.
How well the axis is found depends on the arc: its direction is fixed by the
arc's sagitta against the noise, so a door opened 60 degrees or more over a
few dozen positions gives it within a few degrees (tests/runtime).

The rotational fit: the plane of the positions by SVD (its normal is the
axis), an algebraic (Kasa) circle fit in that plane, then Gauss-Newton
refinement of centre, axis and radius on the true geometric residual (the
distance of each position to the circle in 3-D). Only numpy; every fit is a
few vectorised passes, so 200 positions take a few milliseconds.
Positions only: orientations would add nothing to tell a hinge from a rail
here, and a handle's orientation is often not observed.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

SIGMA = 0.005  # metres: the positions' noise the likelihood assumes
MOTION = 4.0  # positions all within this many sigmas of their mean did not move


@dataclass(frozen=True)
class Rigid:
    position: tuple[float, float, float]
    rms: float  # root-mean-square distance of the positions to the model (m)
    bic: float
    k = 3


@dataclass(frozen=True)
class Prismatic:
    origin: tuple[float, float, float]  # the first position's foot on the line
    direction: tuple[float, float, float]  # unit; positive from the first to the last position
    minimum: float  # travel along `direction` from `origin` (m): its range
    maximum: float
    rms: float
    bic: float
    k = 5


@dataclass(frozen=True)
class Rotational:
    centre: tuple[float, float, float]  # on the axis, in the plane of the circle
    axis: tuple[float, float, float]  # unit; the opening turns positively about it (right hand)
    radius: float  # m
    minimum: float  # angle turned from the first position (rad): its range
    maximum: float
    rms: float
    bic: float
    k = 6


@dataclass(frozen=True)
class Selection:
    """The chosen model and every candidate fitted, best (lowest BIC) first."""

    model: Rigid | Prismatic | Rotational
    candidates: tuple[Rigid | Prismatic | Rotational, ...]

    @property
    def kind(self) -> str:
        return type(self.model).__name__.lower()


def _bic(residuals: np.ndarray, k: int, sigma: float) -> float:
    n = len(residuals)
    log_l = -0.5 * float(np.sum(residuals ** 2)) / sigma ** 2 - 1.5 * n * math.log(2 * math.pi * sigma ** 2)
    return -2.0 * log_l + k * math.log(n)


def _t(v) -> tuple[float, float, float]:
    return tuple(float(x) for x in v)


def fit_rigid(p: np.ndarray, sigma: float = SIGMA) -> Rigid:
    centre = p.mean(axis=0)
    r = np.linalg.norm(p - centre, axis=1)
    return Rigid(_t(centre), float(np.sqrt(np.mean(r ** 2))), _bic(r, Rigid.k, sigma))


def fit_prismatic(p: np.ndarray, sigma: float = SIGMA) -> Prismatic:
    mean = p.mean(axis=0)
    direction = np.linalg.svd(p - mean, full_matrices=False)[2][0]
    if np.dot(p[-1] - p[0], direction) < 0:
        direction = -direction
    s = (p - mean) @ direction
    r = np.linalg.norm(p - mean - np.outer(s, direction), axis=1)
    origin = mean + s[0] * direction
    travel = s - s[0]
    return Prismatic(_t(origin), _t(direction), float(travel.min()), float(travel.max()),
                     float(np.sqrt(np.mean(r ** 2))), _bic(r, Prismatic.k, sigma))


def _basis(axis: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Two unit vectors spanning the plane normal to `axis`."""
    helper = np.array([1.0, 0.0, 0.0]) if abs(axis[0]) < 0.9 else np.array([0.0, 1.0, 0.0])
    u = np.cross(axis, helper)
    u /= np.linalg.norm(u)
    return u, np.cross(axis, u)


def _circle_residuals(params: np.ndarray, p: np.ndarray) -> np.ndarray:
    """Per position: (distance from the axis - radius, height above the circle's plane)."""
    centre, (theta, phi), radius = params[:3], params[3:5], params[5]
    axis = np.array([math.sin(theta) * math.cos(phi), math.sin(theta) * math.sin(phi), math.cos(theta)])
    d = p - centre
    h = d @ axis
    rho = np.linalg.norm(d - np.outer(h, axis), axis=1)
    return np.concatenate([rho - radius, h])


def _refine(params: np.ndarray, p: np.ndarray, iterations: int = 20) -> np.ndarray:
    """Gauss-Newton (numerical Jacobian, Levenberg damping) on the circle's residuals."""
    damping = 1e-6
    cost = float(np.sum(_circle_residuals(params, p) ** 2))
    for _ in range(iterations):
        r = _circle_residuals(params, p)
        jac = np.empty((len(r), len(params)))
        for j in range(len(params)):
            step = np.zeros_like(params)
            step[j] = 1e-7 * max(1.0, abs(params[j]))
            jac[:, j] = (_circle_residuals(params + step, p) - r) / step[j]
        jtj = jac.T @ jac
        delta = np.linalg.solve(jtj + damping * np.diag(np.diag(jtj) + 1e-12), -jac.T @ r)
        candidate = params + delta
        new_cost = float(np.sum(_circle_residuals(candidate, p) ** 2))
        if new_cost < cost:
            params, damping = candidate, damping * 0.3
            if cost - new_cost < 1e-12 * max(cost, 1e-12):
                break
            cost = new_cost
        else:
            damping *= 10.0
    return params


def fit_rotational(p: np.ndarray, sigma: float = SIGMA) -> Rotational | None:
    """The circle through the positions, or None when they fix no circle
    (fewer than 3, or all on one line)."""
    if len(p) < 3:
        return None
    mean = p.mean(axis=0)
    axis = np.linalg.svd(p - mean, full_matrices=False)[2][2]
    u, v = _basis(axis)
    x, y = (p - mean) @ u, (p - mean) @ v
    a = np.column_stack([x, y, np.ones_like(x)])
    (cx, cy, c), *_ = np.linalg.lstsq(a, x ** 2 + y ** 2, rcond=None)
    cx, cy = cx / 2, cy / 2
    radius2 = c + cx ** 2 + cy ** 2
    if not np.isfinite(radius2) or radius2 <= 0:
        return None
    centre = mean + cx * u + cy * v
    theta, phi = math.acos(max(-1.0, min(1.0, axis[2]))), math.atan2(axis[1], axis[0])
    params = _refine(np.array([*centre, theta, phi, math.sqrt(radius2)]), p)
    centre, (theta, phi), radius = params[:3], params[3:5], float(abs(params[5]))
    axis = np.array([math.sin(theta) * math.cos(phi), math.sin(theta) * math.sin(phi), math.cos(theta)])
    centre = centre + ((p - centre) @ axis).mean() * axis  # into the plane of the positions
    u, v = _basis(axis)
    d = p - centre
    angles = np.unwrap(np.arctan2(d @ v, d @ u))
    turned = angles - angles[0]
    if turned[-1] < 0:  # turn the axis so the opening is positive about it
        axis, turned = -axis, -turned
    r = _circle_residuals(np.array([*centre, math.acos(max(-1.0, min(1.0, axis[2]))),
                                    math.atan2(axis[1], axis[0]), radius]), p)
    residuals = np.hypot(r[:len(p)], r[len(p):])
    return Rotational(_t(centre), _t(axis), radius, float(turned.min()), float(turned.max()),
                      float(np.sqrt(np.mean(residuals ** 2))), _bic(residuals, Rotational.k, sigma))


def select(positions, sigma: float = SIGMA) -> Selection:
    """Fit every candidate model to `positions` (n x 3, metres, in the order
    observed) and choose by BIC. Raises ValueError for fewer than 2 positions
    or non-finite ones."""
    p = np.asarray(positions, dtype=float)
    if p.ndim != 2 or p.shape[1] != 3 or len(p) < 2:
        raise ValueError(f"need at least 2 positions of 3 coordinates, got an array of shape {p.shape}")
    if not np.all(np.isfinite(p)):
        raise ValueError("positions must be finite")
    fits = [fit_rigid(p, sigma)]
    # A model of motion needs motion: positions that stay within a few noise
    # widths of one place are rigid, whatever circle or line fits their noise.
    if np.max(np.linalg.norm(p - p.mean(axis=0), axis=1)) > MOTION * sigma:
        fits += [m for m in (fit_prismatic(p, sigma), fit_rotational(p, sigma)) if m is not None]
    fits.sort(key=lambda m: (m.bic, m.k))  # a tie goes to the simpler model
    return Selection(fits[0], tuple(fits))
