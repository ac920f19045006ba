"""RoboEarth object models: the `ObjectModel` records (object_reader.py reads
them from the front end's graph, and so is the one of the two that needs rdflib).

An object model (`cabinet_model.owl`, `object_model.owl`) is an individual
that `roboearth:providesModelFor` a class: a recognition model
(`RoboEarthObjRecModelPlanar`, ...) with its identifier (`roboearthObjID`,
`class.id`), the algorithm that created it and can use it
(`createdByAlgorithm`), its creation time (`creationDateTime`) and its links
(`linkToRecognitionModel` the binary, `linkToCADModel`, `linkToImageData`,
knowrob's `pathToCadModel`, ...). The class it models is described with its
articulation:

- parts: `properPhysicalParts`, asserted on individuals or as class
  restrictions (`IkeaExpedit2x4 subClassOf properPhysicalParts some
  IkeaExpeditDoor1`), followed transitively (the property is transitive);
- joints: parts typed `HingedJoint` / `PrismaticJoint` (or a subclass),
  connecting their parent (`connectedTo-Rigidly`) to their child
  (`hingedTo`, `prismaticallyConnectedTo`), with `turnRadius` and
  `minJointValue` / `maxJointValue` (radians for a hinge, metres for a
  prismatic joint);
- poses: each part's and joint's `orientation` (or its latest perception's
  `eventOccursAt`), a `RotationMatrix3D` `relativeTo` another thing or
  matrix, chained (handle -> door -> cabinet);
- dimensions: `depthOfObject`, `widthOfObject`, `heightOfObject`.

Every number is read in SI units (compiler/units.py; errors E0720 at the
literal). Things placed relative to a part of the model without being
listed as parts (the corpus's drawer handle is relative to the drawer's
matrix only) are parts of the model too, with no whole. `ObjectModel.pose`
turns a relative pose into a global one once the object's pose is known
(compiler/poses.py): the map gives the cabinet's pose, the model the
hinge's relative to the cabinet class.
"""
from __future__ import annotations

from collections.abc import Iterable, Mapping
from dataclasses import dataclass

from .diagnostics import Span
from .ir import local_name
from .poses import IDENTITY, Frame, Pose, resolve


@dataclass(frozen=True)
class Link:
    """A link to a file: `kind` its property's local name, `owner` the model or part that gives it."""

    kind: str
    url: str
    owner: str


@dataclass(frozen=True)
class Part:
    """The modelled object or one of its parts: a class (`IkeaExpeditDoor1`)
    or an individual. `whole` is what it is a part of (None: the object, or a
    thing only placed relative to a part); `size` is (depth, width, height)
    in metres, None when not given; `frame` is its pose as written."""

    iri: str
    types: tuple[str, ...]
    is_class: bool
    whole: str | None
    size: tuple[float | None, float | None, float | None] | None
    frame: Frame | None
    hinged_to: str | None = None
    span: Span | None = None

    @property
    def name(self) -> str:
        return local_name(self.iri)


@dataclass(frozen=True)
class Joint:
    """A joint of the object: `kind` "hinged" or "prismatic", connecting
    `parent` to `child`; `limits` (min, max) in radians (hinged) or metres
    (prismatic); `turn_radius` in metres."""

    iri: str
    kind: str
    types: tuple[str, ...]
    parent: str | None
    child: str | None
    turn_radius: float | None
    limits: tuple[float | None, float | None]
    frame: Frame | None
    span: Span | None = None

    @property
    def name(self) -> str:
        return local_name(self.iri)


@dataclass(frozen=True)
class ObjectModel:
    """One object model: the individual `iri` that provides a model for
    `classes`. `frames` are every pose its parts' chains pass through,
    `frame_of` which frame is whose (a part -> its matrix)."""

    iri: str
    identifier: str | None
    types: tuple[str, ...]
    classes: tuple[str, ...]
    algorithm: str | None
    created: str | None
    links: tuple[Link, ...]
    parts: tuple[Part, ...]
    joints: tuple[Joint, ...]
    frames: tuple[Frame, ...]
    frame_of: tuple[tuple[str, str], ...]
    span: Span | None = None

    @property
    def name(self) -> str:
        return self.identifier or local_name(self.iri)

    @property
    def recognition_model(self) -> str | None:
        """The link to the recognition model's binary, if the model has one."""
        return next((link.url for link in self.links if link.kind == "linkToRecognitionModel"), None)

    def pose(self, iri: str, placement: Pose = IDENTITY, placed: str | None = None) -> Pose:
        """The pose of a part or joint (or any frame of the model) when the
        modelled object is at `placement`: relative to the object's own frame
        by default; in the map when `placement` is the pose a map gives the
        object's instance. `placed` is that instance's IRI (a chain may end
        at the instance itself). Raises poses.PoseError for a cycle or a
        missing link in `relativeTo`."""
        return resolve(iri, {f.iri: f for f in self.frames}, dict(self.frame_of), self.anchors(placement, placed))

    def anchors(self, placement: Pose, placed: str | None = None) -> dict[str | None, Pose]:
        """What a chain may end at: the modelled classes (and the instance
        `placed`) at `placement`; when placed, the map's frame (None)."""
        anchors: dict[str | None, Pose] = {cls: placement for cls in self.classes}
        if placed is not None:  # the map's frame is the global one
            anchors[placed] = placement
            anchors[None] = IDENTITY
        return anchors


def global_poses(model: ObjectModel, instance) -> dict[str, Pose]:
    """The pose in the map of every posed part and joint of `model`, its object
    being the map object `instance` (compiler/world.py MapObject)."""
    frames, frame_of = {f.iri: f for f in model.frames}, dict(model.frame_of)  # once, not per part
    anchors, memo = model.anchors(instance.pose, instance.iri), {}
    return {t.iri: resolve(t.iri, frames, frame_of, anchors, memo) for t in (*model.parts, *model.joints)
            if t.frame is not None}


def placements(model: ObjectModel, objects: Iterable, subclasses: Mapping[str, frozenset[str]]) -> list:
    """The map objects (compiler/world.py MapObject) that are instances of a
    class the model is for (or of a subclass), with a pose; sorted by IRI."""
    wanted = set(model.classes) | {s for c in model.classes for s in subclasses.get(c, ())}
    return sorted((o for o in objects if o.pose is not None and wanted & set(o.types)), key=lambda o: o.iri)
