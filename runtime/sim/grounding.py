"""Designators -> bodies of the world and metric poses.

An object designator (`objectActedOn map:bottle1`, or a class such as
`knowrob:DrinkingBottle`) resolves to a body of the world built from the map;
an individual by compiler/world.py's `bind_object` (the binding the
compile-time check recorded in the map, else the same rule): its IRI, else
the body of the same name whose classes agree, else the one instance of its
class, so one recipe runs in any room.
A location designator is a Point2D/Point3D individual whose facts relate it
to an object; the relations the corpus recipes use become poses here:

- `inCenterOf X`: the hand at X's centre (the grasp pose);
- `inFrontOf-Generally X`: the hand 10 cm (plus X's radius) before X, on the
  line from the robot's shoulder to X (the pre-grasp pose);
- `aboveOf X`: the hand 15 cm over X's top (a held object 4 cm over it), over
  the point of the top nearest the robot, kept 15 cm inside the edge (a bed is
  too deep to reach its middle);
- `toTheSideOf X`: beside X, to the robot's right (or `side=left`), as far out
  as X is wide plus 10 cm, along the front of the furniture X stands on (so
  the pose stays on its top; CPL's "to reach" with a side);
- `inReachOf X`: for the base, a base pose from which X is reachable (the
  casadi placement, in the backend); for the hand, X itself.

An object inside a cabinet (hollow furniture, world.py) is approached
through the cabinet's opening: the hand points straight in along the
cabinet's axis (its -x, from its open front), "in front of" X is on that
axis out of the front by OUTSIDE (so a pre-grasp pose is never inside the
panels), and the base must stand where the arm reaches both poses so.

A hand pose without any relation (the corpus's `parkingpose`) is the arm's
park configuration. Poses refer to where X is now, except when the robot
holds X: then "in front of the bottle" means where the bottle was picked up,
raised by a lift clearance so the held bottle does not drag over its support.
Unresolvable designators raise `GroundingFailure` with a reason the run
summary prints.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from recompile.compiler.ir import Designator, local_name
from recompile.compiler.world import bind_object

PRE_GRASP = 0.10  # m before the object's surface
ABOVE = 0.15  # m over a top
HELD_ABOVE = 0.04  # m between a held object's bottom and the top under it
EDGE_INSET = 0.15  # m inside the edge of a large top
DOOR_ARC_DEG = 70  # how far open_door turns a door (it succeeds from 60)
LIFT_CLEARANCE = 0.06  # m: a held object's reference poses are raised by this
OUTSIDE = 0.06  # m: the pre-grasp pose of an object inside a cabinet is this far out of its front
OBJECT_ROLES = ("objectActedOn", "deviceUsed", "objectOfStateChange")
RELATIONS = ("inCenterOf", "inFrontOf-Generally", "aboveOf", "toTheSideOf", "inReachOf")


class GroundingFailure(Exception):
    """A designator that does not resolve; str() is the one-line reason."""


@dataclass(frozen=True)
class HandTarget:
    """Where the tool frame should go: position and 3x3 rotation, or the park pose."""

    position: np.ndarray | None
    approach: np.ndarray | None  # horizontal unit vector, the tool's z axis
    relation: str
    reference: str | None
    park: bool = False
    # Inside a cabinet: a point out before its opening, on the approach line; the
    # hand goes there first and then straight in (or out), never across the panels.
    via: np.ndarray | None = None


@dataclass(frozen=True)
class ReachGoal:
    """Where the base must stand: a world point the arm must reach."""

    point: np.ndarray
    reference: str
    relation: str
    # Tool poses (position, approach) the arm must reach from the base pose too: a door handle's arc.
    checks: tuple = ()


def _relations(d: Designator) -> list[tuple[str, str]]:
    """The designator's spatial facts as (relation local name, object IRI), in a fixed order."""
    out = []
    for prop, obj in d.facts:
        name = local_name(prop)
        if name in RELATIONS or name.startswith("inFrontOf"):
            out.append((name, obj))
    return sorted(out, key=lambda r: (RELATIONS.index(r[0]) if r[0] in RELATIONS else 99, r))


def stated_side(d: Designator, options) -> str | None:
    """'left', 'right' or 'front' when the designator (a `side` fact, as CPL's
    `(a location (to reach) (side :right))` translates) or the request's
    options say so, else None."""
    for prop, value in d.facts:
        if local_name(prop).lower() == "side":
            for side in ("left", "right", "front"):
                if local_name(str(value)).lower().endswith(side):
                    return side
    side = str(options.get("side", "")).lower()
    return side if side in ("left", "right", "front") else None


def _side(d: Designator, options) -> str:
    return "left" if stated_side(d, options) == "left" else "right"


class Grounder:
    """Grounds the designators of one request against the world and the robot's state.

    `held` maps an object IRI the robot holds to the centre it had when grasped;
    `subclasses` maps a class IRI to the IRIs of its known subclasses (the
    world's and the recipe's class ancestry, computed on the compiler side
    when their files were read), so `objectActedOn some Bottle` finds a
    DrinkingBottle.
    """

    def __init__(self, world, subclasses: dict[str, frozenset[str]] | None = None):
        self.world = world
        self.subclasses = subclasses or {}

    # --- objects -------------------------------------------------------------
    def object(self, designators, roles=OBJECT_ROLES, near=None, required=True) -> str | None:
        """The body a request acts on: the first role (in `roles` order) whose
        designator names or classifies a body of the world."""
        seen = []
        for role in roles:
            for d in designators.get(role, ()):
                iri = self._resolve(d, near)
                if iri is not None:
                    return iri
                seen.append(d)
        if not required:
            return None
        if not seen:
            raise GroundingFailure("the step names no object to act on")
        d = seen[0]
        what = local_name(d.value)
        if d.kind == "individual":
            raise GroundingFailure(f"object {what} is not in the world")
        raise GroundingFailure(f"no {what} in the world")

    def bound(self, iri: str, stated: tuple[str, ...] = ()) -> str | None:
        """The body a recipe's object stands for: as the compile-time check bound it
        (the world map's bindings), else by the same rule (world.bind_object)."""
        binding = self.world.map.bindings.get(iri)
        if binding is None:
            binding = bind_object(iri, stated, self.world.map, self.subclasses)
        body = binding.body
        return body if body is not None and self.world.body(body) is not None else None

    def _resolve(self, d: Designator, near) -> str | None:
        if d.kind == "individual":
            return self.bound(d.value, d.types)
        if d.kind == "class":
            found = self.world.instances(d.value, self.subclasses.get(d.value, frozenset()))
            found = [f for f in found if self.world.bodies[f].kind != "door"] or found
            if not found:
                return None
            if near is not None:  # the nearest instance, ties by IRI
                found.sort(key=lambda iri: (round(float(np.linalg.norm(self.world.center(iri)[:2] - near[:2])), 6), iri))
            return found[0]
        return None

    # --- locations -----------------------------------------------------------
    def location(self, designators, role="toLocation") -> Designator:
        ds = designators.get(role, ())
        if not ds:
            raise GroundingFailure(f"the step has no {role}")
        return ds[0]

    def reference(self, d: Designator) -> tuple[str, str] | None:
        """(relation, object IRI) of a location designator, or None when it has none."""
        rels = _relations(d)
        if not rels:
            return None
        relation, obj = rels[0]
        body = self.bound(obj)
        if body is None:
            raise GroundingFailure(f"{local_name(d.value)}: {relation} {local_name(obj)}, "
                                   f"but object {local_name(obj)} is not in the world")
        return relation, body

    def _anchor(self, iri: str, held: dict) -> np.ndarray:
        """Where a reference object is for pose purposes (see the module docstring)."""
        if iri in held:
            return np.asarray(held[iri], dtype=float) + np.array([0.0, 0.0, LIFT_CLEARANCE])
        return self.world.center(iri)

    def _top_point(self, iri: str, toward: np.ndarray) -> np.ndarray:
        """The point over `iri`'s top nearest `toward`, kept inside the edge."""
        lo, hi = self.world.aabb(iri)
        point = np.empty(3)
        for i in (0, 1):
            inset = min(EDGE_INSET, (hi[i] - lo[i]) / 2)
            point[i] = float(np.clip(toward[i], lo[i] + inset, hi[i] - inset))
        point[2] = float(hi[2])
        return point

    def container(self, iri: str, held: dict) -> str | None:
        """The cabinet an object is inside (for a held object: the one it was picked up from)."""
        if self.world.bodies[iri].kind != "object":
            return None
        where = np.asarray(held[iri], dtype=float) if iri in held else self.world.center(iri)
        return self.world.container_at(where)

    def through_opening(self, cabinet: str, anchor, radius: float):
        """(pre-grasp point, approach, point out before the opening) for an object at
        `anchor` inside `cabinet`: along the cabinet's axis, out of its front."""
        front = self.world.bodies[cabinet].front
        approach = -front
        to_face = float((self.world.front_face(cabinet) - anchor) @ front)
        pre = anchor + front * max(radius + PRE_GRASP, to_face + OUTSIDE)
        return pre, approach, pre + front * PRE_GRASP

    def hand_target(self, d: Designator, shoulder: np.ndarray, held: dict, options=None,
                    held_height: float = 0.0) -> HandTarget:
        """The tool pose a location designator means, seen from the shoulder at `shoulder`."""
        ref = self.reference(d)
        if ref is None:
            if d.facts and not any(local_name(p) in RELATIONS for p, _ in d.facts):
                names = ", ".join(sorted({local_name(p) for p, _ in d.facts}))
                raise GroundingFailure(f"{local_name(d.value)}: no spatial relation this robot understands ({names})")
            return HandTarget(None, None, "park", None, park=True)
        relation, obj = ref
        body = self.world.bodies[obj]
        anchor = self._anchor(obj, held)
        if body.kind == "furniture" or relation == "aboveOf":
            point = self._top_point(obj, shoulder) if body.kind == "furniture" else anchor.copy()
            if body.kind != "furniture":
                point[2] = self.world.top(obj)
            # An empty hand hovers 15 cm over the top; a held object is carried with its
            # bottom 4 cm over it, so that letting go sets it down rather than drops it.
            point[2] += (HELD_ABOVE + held_height / 2) if held_height else ABOVE
            return HandTarget(point, horizontal(point - shoulder), relation, obj)
        approach = horizontal(anchor - shoulder)
        radius = min(body.size[0], body.size[1]) / 2
        cabinet = self.container(obj, held)
        if cabinet is not None and relation != "toTheSideOf":
            pre, approach, via = self.through_opening(cabinet, anchor, radius)
            if relation == "inFrontOf-Generally" or relation.startswith("inFrontOf"):
                return HandTarget(pre, approach, relation, obj, via=via)
            return HandTarget(anchor.copy(), approach, relation, obj, via=pre)
        if relation == "inFrontOf-Generally" or relation.startswith("inFrontOf"):
            point = anchor - approach * (radius + PRE_GRASP)
        elif relation == "toTheSideOf":
            left = np.array([-approach[1], approach[0], 0.0])
            support = self.world.furniture_under(anchor)
            front = self.world.bodies[support].front if support else None
            if front is not None:  # beside it along its support's front, so it stays on that top
                along = np.array([-front[1], front[0], 0.0])
                left = along if along @ left >= 0 else -along
            sign = 1.0 if _side(d, options or {}) == "left" else -1.0
            point = anchor + sign * left * (max(body.size[0], body.size[1]) + PRE_GRASP)
        else:  # inCenterOf, inReachOf: at the object
            point = anchor.copy()
        return HandTarget(point, approach, relation, obj)

    def reach_goal(self, d: Designator, base_xy: np.ndarray, held: dict) -> ReachGoal:
        """What a base location designator (`inReachOf X`, ...) asks the arm to reach."""
        ref = self.reference(d)
        if ref is None:
            raise GroundingFailure(f"{local_name(d.value)} says nowhere: a base pose needs a relation such as "
                                   f"inReachOf")
        relation, obj = ref
        body = self.world.bodies[obj]
        door = self.world.door_of(obj)
        if door is not None and body.kind != "object":
            # At a piece of furniture with a door, the door is what the arm will work: stand where
            # the handle's whole arc (closed to open, and the pre-grasp before it) is reachable.
            checks = []
            for a in range(0, DOOR_ARC_DEG + 1, 10):
                normal = self.world.door_normal(door, math.radians(a))
                checks.append((self.world.handle_point(door, math.radians(a)), -normal))
            handle, inward = checks[0]
            checks.insert(0, (handle - inward * PRE_GRASP, inward))
            point = np.mean([c[0] for c in checks], axis=0)
            return ReachGoal(point, obj, relation, tuple(checks))
        elif body.kind == "furniture":
            toward = np.array([base_xy[0], base_xy[1], 0.0])
            point = self._top_point(obj, toward)
            point[2] += ABOVE
            return ReachGoal(point, obj, relation)
        point = self._anchor(obj, held)
        cabinet = self.container(obj, held)
        if cabinet is not None:
            # Inside a cabinet: stand where the arm reaches in through the opening, straight along its axis.
            pre, approach, via = self.through_opening(cabinet, point, min(body.size[0], body.size[1]) / 2)
            return ReachGoal(point, obj, relation, ((via, approach), (pre, approach), (point, approach)))
        return ReachGoal(point, obj, relation)


def horizontal(v) -> np.ndarray:
    v = np.array(v, dtype=float)
    v[2] = 0.0
    n = float(np.linalg.norm(v))
    if n < 1e-9:
        return np.array([1.0, 0.0, 0.0])
    return v / n


__all__ = ["Grounder", "GroundingFailure", "HandTarget", "ReachGoal", "horizontal", "stated_side"]
