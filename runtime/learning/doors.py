"""How the simulated robot opens doors, and what it learns doing so.

`DoorOpening` is the backend's choice (SimBackend(..., door_opening=...)):

- "world": the simulator's own joint gives the handle's arc (the ground truth
  the bundled robot uses, primitives/door.py);
- "compliant": the robot pulls the handle compliantly without knowing the
  joint, records where the handle goes and fits an articulation model
  (compliance.py, primitives/door_learned.py); each opening leaves a
  `LearnedDoor` in `SimBackend.learned`;
- "model": the robot follows the arc of a given articulation model, `models`
  mapping a class IRI to a hinge relative to an object of that class (what
  compiler/emit/articulation.py's `articulation_models` reads from object
  models: anything with its `centre`, `axis`, `closed`, `radius`, `minimum`,
  `maximum`).

`hinge_in_room` puts such a relative hinge where an object stands.
"""
from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field

import numpy as np

from recompile.compiler.poses import Pose

from .articulation import Selection

STRATEGIES = ("world", "compliant", "model")


@dataclass(frozen=True)
class DoorOpening:
    strategy: str = "world"
    models: Mapping[str, object] = field(default_factory=dict)

    def __post_init__(self):
        if self.strategy not in STRATEGIES:
            raise ValueError(f"door opening strategy {self.strategy!r} is not one of {', '.join(STRATEGIES)}")


@dataclass(frozen=True)
class LearnedDoor:
    """What a compliant opening observed: the door, its carrier (the furniture
    it is hinged to), the carrier's classes and pose in the map (the pose a
    hinge is written relative to), the handle positions recorded and the fit."""

    door: str
    carrier: str
    carrier_classes: tuple[str, ...]
    carrier_pose: Pose
    positions: tuple[tuple[float, float, float], ...]
    selection: Selection


@dataclass(frozen=True)
class RoomHinge:
    """A hinge in the map: a point on the axis, the unit axis (the opening positive about it)."""

    centre: np.ndarray
    axis: np.ndarray


def pose_matrix(position, rotation) -> Pose:
    """A compiler Pose (4x4 rows) from a position and a 3x3 rotation."""
    r = np.asarray(rotation, dtype=float)
    return tuple(tuple(float(v) for v in (*r[i], position[i])) for i in range(3)) + ((0.0, 0.0, 0.0, 1.0),)


def hinge_in_room(hinge, object_pose: Pose) -> RoomHinge:
    """A hinge given relative to an object, where the object stands at `object_pose`."""
    m = np.array(object_pose, dtype=float)
    axis = m[:3, :3] @ np.asarray(hinge.axis, dtype=float)
    return RoomHinge(m[:3, :3] @ np.asarray(hinge.centre, dtype=float) + m[:3, 3], axis / np.linalg.norm(axis))
