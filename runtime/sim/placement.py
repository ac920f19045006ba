"""Where a small object of the map stands: the placement geometry of the scene.

Pure functions over plain values (numpy arrays and the `Furniture` snapshot
below), so the support searches and the settling are testable without a
physics client; `world._add_object` takes the snapshot from PyBullet, calls
`place` and turns the result into notes and a body.

An object is put, in this order of preference:

1. inside a cabinet (hollow furniture whose interior holds its centre): on
   the floor or shelf under it, or, when it is not over a door's compartment,
   into the nearest one (`compartment_floor`);
2. on the highest furniture whose footprint (2 cm wider) holds its centre
   and whose top is below its middle (`furniture_below`);
3. on the top of a solid box that encloses it (`solid_around`; each one is a
   warning W0703 for the caller);

and then settled: its bottom just above that surface, no deeper than
`IN_COMPARTMENT` behind a compartment's front, kept inside the surface
(`settle`).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

IN_COMPARTMENT = 0.10  # m: an object in a cabinet's compartment stands at most this far behind its front
_REACH = 0.02  # m: a support's footprint holds an object's centre this far beyond its edge (maps round)
_ABOVE = 0.01  # m: a surface is under an object when at most this far above its centre
_CLEARANCE = 0.0005  # m: an object is put this far above its surface, so it drops onto it
_MARGIN = 0.01  # m: an object is kept this far inside its surface's edge


@dataclass(frozen=True)
class Furniture:
    """A piece of furniture as the placement sees it: its world AABB (`lo`, `hi`),
    and, for a cabinet, its interior (`inner`, (lo, hi)), its `floors`
    ((top height, lo xy, hi xy) each), the outward normal of its `front` and a
    point of its front face (`front_point`)."""

    iri: str
    lo: np.ndarray
    hi: np.ndarray
    inner: tuple | None = None
    floors: tuple = ()
    front: np.ndarray | None = None
    front_point: np.ndarray | None = None


@dataclass(frozen=True)
class Placement:
    """Where `place` puts an object: `position` its centre; `support` the IRI of
    the furniture it stands on (None: the floor); `bounds` the (lo, hi) of the
    cabinet floor it stands on (None: on a top or the floor); `elsewhere` True
    when it was moved into a compartment from another; `inside_solid` the solid
    boxes found enclosing it, in the order they were taken (each a W0703)."""

    position: np.ndarray
    support: str | None
    bounds: tuple[np.ndarray, np.ndarray] | None
    elsewhere: bool
    inside_solid: tuple[str, ...]
    shift: float


def footprint(center, rot, size) -> tuple[np.ndarray, np.ndarray]:
    """Axis-aligned box (lo, hi) of a box of `size` turned by `rot` about `center`."""
    half = np.abs(rot) @ (np.array(size) / 2)
    return np.asarray(center) - half, np.asarray(center) + half


def container_at(furniture: list[Furniture], point) -> Furniture | None:
    """The first cabinet (in the list's order) whose interior strictly holds `point`, or None."""
    for f in furniture:
        if f.inner is not None and np.all(np.asarray(f.inner[0]) < point) and np.all(np.asarray(point) < f.inner[1]):
            return f
    return None


def _floor_at(cabinet: Furniture, center) -> tuple[float, tuple | None]:
    """The highest of the cabinet's floors under `center` (top at most 1 cm above it):
    (its top, (lo, hi)), or (0.0, None) when none is."""
    top, bounds = 0.0, None
    for ftop, flo, fhi in cabinet.floors:
        if flo[0] <= center[0] <= fhi[0] and flo[1] <= center[1] <= fhi[1] and ftop <= center[2] + _ABOVE:
            if bounds is None or ftop >= top:
                top, bounds = ftop, (np.array(flo), np.array(fhi))
    return top, bounds


def _nearest_shelf(shelves, center, half_z):
    """The shelf whose top is nearest the object's bottom; among equal ones the least
    (by top, then lo, then hi)."""
    # The key world._add_object had before this module also named a distance to the
    # shelf's centre, but computed it from one floor for every shelf (a closure over
    # the loop's variables), so it never decided; dropped, behaviour kept.
    return min(shelves, key=lambda f: (abs(f[0] - (center[2] - half_z)), f))


def compartment_floor(cabinet: Furniture, center, half_z) -> tuple[float, tuple | None, bool]:
    """The surface inside `cabinet` an object centred at `center` stands on:
    (its top, (lo, hi), elsewhere). When the object is not over one of the
    doors' compartments (the floors above the lowest) it is put into the
    nearest one's, and `elsewhere` is True. (0.0, None, False) when the cabinet
    has no floor under it and no compartment."""
    top, bounds = _floor_at(cabinet, center)
    lowest = min((g[0] for g in cabinet.floors), default=None)
    shelves = [f for f in cabinet.floors if f[0] > lowest]  # the doors' compartments
    if shelves and (bounds is None or top <= lowest):
        # A map may put it in another compartment than a door's: into the nearest one's.
        ftop, flo, fhi = _nearest_shelf(shelves, center, half_z)
        return ftop, (np.array(flo), np.array(fhi)), True
    return top, bounds, False


def furniture_below(furniture: list[Furniture], center, top: float) -> tuple[str | None, float]:
    """The highest furniture whose footprint (2 cm wider) holds `center` and whose
    top is below it (at most 1 cm above) and at or above `top`: (its IRI, its top);
    (None, top) when there is none. Among equal tops the last in the list's order wins."""
    support = None
    for f in furniture:
        if f.lo[0] - _REACH <= center[0] <= f.hi[0] + _REACH and f.lo[1] - _REACH <= center[1] <= f.hi[1] + _REACH \
                and f.hi[2] <= center[2] + _ABOVE and f.hi[2] >= top:
            support, top = f.iri, float(f.hi[2])
    return support, top


def solid_around(furniture: list[Furniture], center, support: str | None, top: float
                 ) -> tuple[str | None, float, tuple[str, ...]]:
    """Furniture whose box strictly encloses `center` with a top above `top`, taken
    in the list's order, each raising the top: (support, top, the IRIs taken).
    Hollow furniture is a box here too: an object in a cabinet but over none of
    its floors is put on its top."""
    taken = []
    for f in furniture:
        if np.all(f.lo < center) and np.all(center < f.hi) and f.hi[2] > top:
            support, top = f.iri, float(f.hi[2])
            taken.append(f.iri)
    return support, top, tuple(taken)


def into_compartment(moved: np.ndarray, cabinet: Furniture, bounds, elsewhere: bool) -> np.ndarray:
    """`moved` no deeper than IN_COMPARTMENT behind the cabinet's front (where the arm
    reaches in) and, when `elsewhere`, across the middle of the compartment's width."""
    front = cabinet.front
    depth = float((cabinet.front_point - moved) @ front)
    if depth > IN_COMPARTMENT:
        moved = moved + front * (depth - IN_COMPARTMENT)
    if elsewhere:
        # Its place across another compartment means nothing in this one: the middle of its
        # width, not pressed against a side wall where no hand fits beside it.
        across = np.array([-front[1], front[0], 0.0])
        middle = (bounds[0] + bounds[1]) / 2
        moved[:2] += across[:2] * float((middle - moved[:2]) @ across[:2])
    return moved


def settle(center, half_z: float, top: float, margin: float, surface=None, cabinet: Furniture | None = None,
           bounds=None, elsewhere: bool = False) -> np.ndarray:
    """The centre of an object of half height `half_z` put onto a surface at height
    `top` (its bottom 0.5 mm above it) and `margin` inside the surface's (lo, hi)
    `surface` (None: the floor, unbounded); in a `cabinet`'s compartment (on floor
    `bounds`) also pulled to its front."""
    moved = np.array(center, dtype=float).copy()
    moved[2] = top + half_z + _CLEARANCE
    if bounds is not None and cabinet is not None and cabinet.front is not None:
        moved = into_compartment(moved, cabinet, bounds, elsewhere)
    if surface is not None:
        flo, fhi = surface
        for i in (0, 1):
            moved[i] = float(np.clip(moved[i], flo[i] + margin, fhi[i] - margin))
    return moved


def margin_of(lo, hi, radius: float, round_: bool) -> float:
    """How far inside its surface's edge an object's centre is kept: its radius (a
    cylinder) or half its footprint's longer side (a box), and 1 cm more."""
    return (radius if round_ else max(hi[0] - lo[0], hi[1] - lo[1]) / 2) + _MARGIN


def place(center, rot, size, round_: bool, furniture: list[Furniture]) -> Placement:
    """Where an object of `size` (at least 3 cm a side) centred at `center`, turned by
    `rot`, stands among `furniture` (in IRI order): see the module's docstring for
    the order of the searches. Never fails; an object over nothing stands on the floor."""
    center = np.asarray(center, dtype=float)
    lo, hi = footprint(center, rot, size)
    half_z = (hi[2] - lo[2]) / 2
    by_iri = {f.iri: f for f in furniture}
    cabinet = container_at(furniture, center)
    support, top, bounds, elsewhere = None, 0.0, None, False
    if cabinet is not None:
        top, bounds, elsewhere = compartment_floor(cabinet, center, half_z)
        if bounds is not None:
            support = cabinet.iri
    taken: tuple[str, ...] = ()
    if bounds is None:
        support, top = furniture_below(furniture, center, top)
        support, top, taken = solid_around(furniture, center, support, top)
    surface = bounds if bounds is not None else (
        (by_iri[support].lo, by_iri[support].hi) if support is not None else None)
    margin = margin_of(lo, hi, min(size[0], size[1]) / 2, round_)
    moved = settle(center, half_z, top, margin, surface, by_iri.get(support) if bounds is not None else None,
                   bounds, elsewhere)
    return Placement(moved, support, bounds, elsewhere, taken, float(np.linalg.norm(moved - center)))
