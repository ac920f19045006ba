"""Rigid poses and chains of them: KnowRob's `RotationMatrix3D ... relativeTo X`.

A pose is a 4x4 homogeneous matrix, row major (`m00`..`m33`), as in
compiler/world.py. A `Frame` is one written pose and what it is relative
to: another frame (a matrix), a thing that has a frame (a class or an
individual whose `orientation` is a matrix), or an anchor, a thing whose
pose is given from outside (the object class of a model, placed by a map).
`resolve` walks the chain from a frame to an anchor and composes the poses
on the way: the handle relative to the door relative to the cabinet, the
cabinet where a map has it, gives the handle's pose in the map. A cycle or
a link to nothing is a `PoseError` naming the chain.
"""
from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass

from .diagnostics import Span
from .ir import local_name

Pose = tuple[tuple[float, float, float, float], ...]

IDENTITY: Pose = ((1.0, 0.0, 0.0, 0.0), (0.0, 1.0, 0.0, 0.0), (0.0, 0.0, 1.0, 0.0), (0.0, 0.0, 0.0, 1.0))


@dataclass(frozen=True)
class Frame:
    """A pose as written: `iri` (the matrix), `pose`, and `relative_to` (the
    IRI it is relative to; None: the map's own frame)."""

    iri: str
    pose: Pose
    relative_to: str | None
    span: Span | None = None


class PoseError(ValueError):
    """A `relativeTo` chain that does not end at a known pose; `span` is
    where the frame that breaks it is written."""

    def __init__(self, message: str, span: Span | None = None):
        super().__init__(message)
        self.span = span


def compose(a: Pose, b: Pose) -> Pose:
    """a · b: the pose b, given in a's frame, in the frame a is given in."""
    return tuple(tuple(sum(a[i][k] * b[k][j] for k in range(4)) for j in range(4)) for i in range(4))


def inverse(a: Pose) -> Pose:
    """The inverse of a rigid pose: (R, t) -> (Rᵀ, -Rᵀ t)."""
    r = [[a[j][i] for j in range(3)] for i in range(3)]
    t = [-sum(r[i][k] * a[k][3] for k in range(3)) for i in range(3)]
    return tuple(tuple(r[i]) + (t[i],) for i in range(3)) + ((0.0, 0.0, 0.0, 1.0),)


def translation(a: Pose) -> tuple[float, float, float]:
    return (a[0][3], a[1][3], a[2][3])


def rpy(a: Pose) -> tuple[float, float, float]:
    """Roll, pitch, yaw (radians) of a pose's rotation, R = Rz(yaw) Ry(pitch)
    Rx(roll) as ROS and KnowRob use them; at pitch ±90° roll is taken as 0."""
    pitch = math.asin(max(-1.0, min(1.0, -a[2][0])))
    if abs(a[2][0]) < 1.0 - 1e-9:
        return (math.atan2(a[2][1], a[2][2]), pitch, math.atan2(a[1][0], a[0][0]))
    return (0.0, pitch, math.atan2(-a[0][1], a[1][1]))


def resolve(start: str, frames: Mapping[str, Frame], frame_of: Mapping[str, str],
            anchors: Mapping[str | None, Pose], memo: dict[str, Pose] | None = None) -> Pose:
    """The pose of `start` (a frame's IRI, or a thing's: `frame_of` maps a
    thing to its frame) in the frame of the anchors: the composition of every
    pose along its `relativeTo` chain. A frame relative to nothing is in the
    map's frame: it resolves only when an anchor says where that is (key
    None). Raises PoseError on a cycle or a chain ending at a thing with no
    pose. `memo` (kept by the caller for one set of anchors) remembers every
    frame's resolved pose, so resolving many parts of one object composes
    each frame once."""
    chain: list[Frame] = []
    seen: list[str] = []
    node: str | None = start
    while True:
        if memo is not None and node in memo:
            pose = memo[node]
            break
        if node in anchors:
            pose = anchors[node]
            break
        if node is None:
            raise PoseError(f"{_names(seen)} is given in the map's frame, and no map places it",
                            chain[-1].span if chain else None)
        if node in seen:
            raise PoseError(f"the poses relative to each other form a cycle: {_names(seen + [node])}",
                            chain[-1].span if chain else None)
        seen.append(node)
        if node in frames:
            chain.append(frames[node])
            node = frames[node].relative_to
        elif node in frame_of:
            node = frame_of[node]
        else:
            where = f"{_names(seen[:-1])} is relative to " if len(seen) > 1 else ""
            raise PoseError(f"{where}{local_name(node)}, which has no pose", chain[-1].span if chain else None)
    for frame in reversed(chain):
        pose = compose(pose, frame.pose)
        if memo is not None:
            memo[frame.iri] = pose
    return pose


def _names(iris: list[str]) -> str:
    return " -> ".join(local_name(i) for i in iris)
