"""What the gripper can hold: the grasp steps of a Plan against the world of the run.

A step performed by the `grasp` primitive whose `objectActedOn` is an object
of the world (an individual the semantic map has) cannot succeed, and is
refused before the robot moves, when the object is
- fixed (E0708): a door or anything hinged to something, or furniture: one
  of its classes, or of their ancestors in the map's and the recipe's class
  hierarchy, names furniture, a cabinet, a bed, a table, a shelf, a counter
  or a wall (`Cabinet-PieceOfFurniture`);
- wider than the gripper opens (E0709): a parallel gripper closes across
  the object, so its narrowest horizontal side (the smaller of the map's
  depth and width) must fit the gripper's widest opening.
Sizes the map does not give (0) and class designators (any bottle: the run
picks one) are not judged: no error without the numbers. The opening is the
robot's that runs (`Gripper`, with where the figure comes from).
"""
from __future__ import annotations

import re
from collections.abc import Mapping
from dataclasses import dataclass

from .diagnostics import Reporter, a_or_an, display_path
from .ir import Designator, local_name
from .plan import RecipePlan, StepPlan, performed_steps
from .srdl.urdf import UrdfError, gripper_openings, read_urdf
from .world import MapObject, SemanticMap

FIXED = re.compile(r"Furniture|Cabinet|Cupboard|Bed\b|Bed-|Table|Shelf|Counter|Wall|Door", re.I)


@dataclass(frozen=True)
class Gripper:
    """A gripper's widest opening in metres, and where that figure comes from."""

    name: str
    opening: float
    source: str


def grasp_steps(plan: RecipePlan):
    """Every step of the plan (and its sub-recipes') that the grasp primitive performs."""
    for sp in performed_steps(plan):
        if sp.grounding.primitive is not None and sp.grounding.primitive.name == "grasp":
            yield sp


def ancestry(types, subclasses: Mapping[str, frozenset[str]]) -> set[str]:
    """The classes and every class a subclass table puts above them."""
    out = set(types)
    out.update(c for c, subs in subclasses.items() if subs & out)
    return out


def fixed_kind(obj: MapObject, subclasses: Mapping[str, frozenset[str]]) -> str | None:
    """Why `obj` is fixed in the world ("a Cabinet-PieceOfFurniture", "hinged to cabinet1"), or None."""
    if obj.hinged_to:
        return f"hinged to {local_name(obj.hinged_to)}"
    own = sorted(obj.types)
    for t in own:
        if FIXED.search(local_name(t)):
            return a_or_an(local_name(t))
    for t in sorted(ancestry(own, subclasses) - set(own)):
        if FIXED.search(local_name(t)):
            return f"{a_or_an(local_name(own[0]))}, a kind of {local_name(t)}"
    return None


def _size(obj: MapObject) -> str:
    depth, width, height = obj.size
    return f"{depth:.2f} m deep, {width:.2f} m wide and {height:.2f} m high"


def check_grasps(plan: RecipePlan, world: SemanticMap, gripper: Gripper | None, reporter: Reporter,
                 subclasses: Mapping[str, frozenset[str]] | None = None) -> None:
    """Report every grasp of a fixed object (E0708) or of one wider than `gripper` opens (E0709)."""
    table = dict(world.subclasses)
    for cls, subs in (subclasses or {}).items():
        table[cls] = table.get(cls, frozenset()) | subs
    for sp in grasp_steps(plan):
        for d in sp.designators.get("objectActedOn", ()):
            obj = world.get(d.value) if d.kind == "individual" else None
            if obj is not None:
                _judge(sp, d, obj, world, gripper, table, reporter)


def _judge(sp: StepPlan, d: Designator, obj: MapObject, world: SemanticMap, gripper: Gripper | None,
           subclasses, reporter: Reporter) -> None:
    span, where = d.span or sp.step.span, display_path(world.path)
    narrowest = min(obj.size[:2])
    fits = gripper is None or narrowest <= 0 or narrowest <= gripper.opening
    size_note = () if fits else (f"{obj.name} is {_size(obj)} in {where}",
                                 f"the {_gripper(gripper)} opens {gripper.opening:.2f} m: {gripper.source}")
    fixed = fixed_kind(obj, subclasses)
    if fixed is not None:
        reporter.error("E0708", f"step {sp.path} grasps {obj.name}, but {obj.name} is {fixed}: fixed in the "
                       f"world, the gripper cannot take it", span,
                       notes=size_note + (f"<{obj.iri}> in {where}",
                                          "grasp an object of the world, or open it (OpeningADoor)"))
    elif not fits:
        wide = "deep" if obj.size[0] < obj.size[1] else "wide"
        reporter.error("E0709", f"step {sp.path} grasps {obj.name}, but {obj.name} is {narrowest:.2f} m {wide}; "
                       f"the {_gripper(gripper)} opens {gripper.opening:.2f} m", span, notes=size_note)


def _gripper(gripper: Gripper) -> str:
    return "gripper" if gripper.name in ("", "GripperComposition") else f"gripper {gripper.name}"


def gripper_of_urdf(path: str) -> Gripper | None:
    """The widest-opening gripper of a URDF (its prismatic finger joints' upper limits), or None."""
    try:
        openings = gripper_openings(read_urdf(path))
    except (UrdfError, OSError):
        return None
    if not openings:
        return None
    name, palm, opening = max(openings, key=lambda o: (o[2], o[0]))
    return Gripper(name, opening, f"the upper limits of the finger joints below {palm} in {display_path(path)}")


__all__ = ["Gripper", "check_grasps", "fixed_kind", "grasp_steps", "gripper_of_urdf"]
