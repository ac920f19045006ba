"""Semantic environment map -> PyBullet scene.

Every posed object of the map (the world description of compiler/world.py)
becomes a body: furniture a static box standing on the floor (or, 60 cm or
more above it, wall-mounted where the map puts it), a small object (all sides under 35 cm) a
dynamic body (a cylinder when its class names a bottle, cup, can, glass or
mug) resting on whatever furniture is under it, and a door a thin panel on a
revolute joint of the furniture it is `hingedTo` (or a part of).  Maps are
written by hand and disagree with physics by centimetres (the corpus's bed
floats 15 cm up, its bottle stands half over the cabinet's edge, its door
hangs off the cabinet's side), so each object is settled onto its support and
each door onto its carrier's face; every such correction is a note, never a
silent change.  Rooms and the address chain are not built (a room's box would
enclose the robot).

Furniture with a door is a cabinet: a hollow box of 2 cm panels (back, sides,
top, bottom) whose front is open behind each door (the door's rectangle, 1 cm
smaller all round, so the closed door covers it), with a compartment floor at
each opening's lower edge; a small object inside stands on the floor or shelf
under it and can only be taken through the opening, once the door is open.
Other furniture is solid: an object inside it is put on its top (W0703).
"""
from __future__ import annotations

import math
import re
from dataclasses import dataclass, field

import numpy as np

from recompile.compiler.diagnostics import Reporter, a_or_an
from recompile.compiler.ir import local_name

from recompile.compiler.world import ClassDetails, MapObject, SemanticMap
from recompile.runtime.sim import placement

SMALL = 0.35  # m: objects with every side below this are movable things, not furniture
MOUNTED = 0.6  # m: furniture whose bottom is higher above the floor is wall-mounted and stays up
DOOR_THICKNESS = 0.02  # maps give doors depth 0
DOOR_OPEN_LIMIT = math.radians(110)
HANDLE_BAR = (0.015, 0.10)  # m: thickness and length of a door's handle bar
HANDLE_OUT = 0.045  # m from the panel's surface to the bar's centre
WALL = 0.02  # m: panels of a cabinet (furniture with a door), which is a hollow box
IN_COMPARTMENT = placement.IN_COMPARTMENT  # m: an object in a cabinet's compartment stands at most this far behind its front
OPENING_INSET = 0.01  # m: a door overlaps the frame of the opening behind it by this on every side
_ROUND = re.compile(r"bottle|cup|can\b|glass|mug|jug", re.I)
_PARTS = re.compile(r"handle|hinge|knob|joint", re.I)


def quat_from_matrix(r: np.ndarray) -> tuple[float, float, float, float]:
    """(x, y, z, w) of a rotation matrix, re-orthonormalised first (maps round their entries)."""
    u, _, vt = np.linalg.svd(np.asarray(r, dtype=float)[:3, :3])
    r = u @ vt
    if np.linalg.det(r) < 0:  # a mirrored frame: flip z to keep a rotation
        r[:, 2] = -r[:, 2]
    t = np.trace(r)
    if t > 0:
        s = math.sqrt(t + 1.0) * 2
        q = ((r[2, 1] - r[1, 2]) / s, (r[0, 2] - r[2, 0]) / s, (r[1, 0] - r[0, 1]) / s, 0.25 * s)
    else:
        i = int(np.argmax(np.diag(r)))
        j, k = (i + 1) % 3, (i + 2) % 3
        s = math.sqrt(1.0 + r[i, i] - r[j, j] - r[k, k]) * 2
        q = [0.0, 0.0, 0.0, (r[k, j] - r[j, k]) / s]
        q[i] = 0.25 * s
        q[j] = (r[j, i] + r[i, j]) / s
        q[k] = (r[k, i] + r[i, k]) / s
    n = math.sqrt(sum(c * c for c in q))
    return tuple(float(c / n) for c in q)  # type: ignore[return-value]


@dataclass
class Body:
    """A map object in the scene. `link` is -1 for a whole body, the joint
    index of a door on its carrier's multibody; `rotation` the map's 3x3."""

    iri: str
    kind: str  # "furniture", "object" or "door"
    body_id: int
    size: tuple[float, float, float]
    shape: str = "box"
    link: int = -1
    carrier: str | None = None
    rotation: np.ndarray = field(default_factory=lambda: np.eye(3))
    handle: tuple[float, float, float] | None = None  # door: handle point in the door's link frame
    hinge_sign: float = 1.0  # door: its joint axis is (0, 0, hinge_sign), so a positive angle opens it
    front: np.ndarray | None = None  # furniture: outward unit normal of its front (its +x), horizontal
    inertial: tuple[float, float, float] = (0.0, 0.0, 0.0)  # door: panel centre (its centre of mass) from the hinge
    types: tuple[str, ...] = ()
    # furniture with a door: a hollow box. `inner` the interior's world AABB (lo, hi);
    # `floors` the surfaces inside it things stand on: (top height, lo xy, hi xy), the
    # bottom panel and each compartment's floor (a shelf at the lower edge of a door's opening).
    inner: tuple | None = None
    floors: tuple = ()

    @property
    def name(self) -> str:
        return local_name(self.iri)

    @property
    def hollow(self) -> bool:
        return self.inner is not None


class World:
    """The scene built from a map, with the geometric queries grounding needs."""

    def __init__(self, client: int, semantic_map: SemanticMap):
        import pybullet as p  # here: the world description and placement are read without the simulator

        self.p = p
        self.client = client
        self.map = semantic_map
        self.bodies: dict[str, Body] = {}
        self.doors: dict[str, str] = {}  # carrier IRI -> door IRI

    # --- queries -----------------------------------------------------------
    def body(self, iri: str) -> Body | None:
        return self.bodies.get(iri)

    def pose(self, iri: str) -> tuple[np.ndarray, np.ndarray]:
        """Position and (x, y, z, w) orientation of a body (a door: its link frame = the hinge)."""
        b = self.bodies[iri]
        if b.link >= 0:
            st = self.p.getLinkState(b.body_id, b.link, computeForwardKinematics=1, physicsClientId=self.client)
            return np.array(st[4]), np.array(st[5])
        pos, orn = self.p.getBasePositionAndOrientation(b.body_id, physicsClientId=self.client)
        return np.array(pos), np.array(orn)

    def center(self, iri: str) -> np.ndarray:
        """Geometric centre (for objects and furniture the body origin; doors the panel centre)."""
        b = self.bodies[iri]
        lo, hi = self.aabb(iri)
        return (lo + hi) / 2 if b.kind == "door" else self.pose(iri)[0]

    def aabb(self, iri: str) -> tuple[np.ndarray, np.ndarray]:
        b = self.bodies[iri]
        lo, hi = self.p.getAABB(b.body_id, b.link, physicsClientId=self.client)
        return np.array(lo), np.array(hi)

    def top(self, iri: str) -> float:
        return float(self.aabb(iri)[1][2])

    def door_of(self, iri: str) -> str | None:
        """The door itself, or the door of a piece of furniture."""
        b = self.bodies.get(iri)
        if b is None:
            return None
        return iri if b.kind == "door" else self.doors.get(iri)

    def door_angle(self, door: str) -> float:
        """How far a door is open, radians (0 closed, positive open)."""
        b = self.bodies[door]
        return float(self.p.getJointState(b.body_id, b.link, physicsClientId=self.client)[0])

    def handle_point(self, door: str, angle: float | None = None) -> np.ndarray:
        """The handle in world coordinates, at the door's current angle or at `angle`."""
        b = self.bodies[door]
        hinge, orn = self.hinge_frame(door)
        rot = np.array(self.p.getMatrixFromQuaternion(orn)).reshape(3, 3)
        if angle is not None:  # rotate from the closed frame about the hinge axis
            closed = rot @ _rz(-b.hinge_sign * self.door_angle(door))
            rot = closed @ _rz(b.hinge_sign * angle)
        return hinge + rot @ np.array(b.handle)

    def door_normal(self, door: str, angle: float | None = None) -> np.ndarray:
        """Outward horizontal unit normal of the door's panel (at its angle, or at `angle`):
        the handle stands out of the panel's plane along it."""
        hinge, _ = self.hinge_frame(door)
        out = self.handle_point(door, angle) - hinge
        along = self._panel_centre(door, angle) - hinge
        along[2] = 0.0
        along /= np.linalg.norm(along) or 1.0
        n = out - along * float(out @ along)
        n[2] = 0.0
        return n / (np.linalg.norm(n) or 1.0)

    def _panel_centre(self, door: str, angle: float | None = None) -> np.ndarray:
        b = self.bodies[door]
        hinge, orn = self.hinge_frame(door)
        rot = np.array(self.p.getMatrixFromQuaternion(orn)).reshape(3, 3)
        if angle is not None:
            rot = rot @ _rz(-b.hinge_sign * self.door_angle(door)) @ _rz(b.hinge_sign * angle)
        return hinge + rot @ np.array(b.inertial)

    def hinge_frame(self, door: str) -> tuple[np.ndarray, tuple]:
        b = self.bodies[door]
        st = self.p.getLinkState(b.body_id, b.link, computeForwardKinematics=1, physicsClientId=self.client)
        return np.array(st[4]), st[5]

    def joint_axis(self, door: str) -> tuple[np.ndarray, np.ndarray]:
        """The simulator's own hinge of a door: a point on its axis and the unit axis the
        opening turns positively about. For judging what a robot learned, never for opening."""
        point, orn = self.hinge_frame(door)
        rot = np.array(self.p.getMatrixFromQuaternion(orn)).reshape(3, 3)
        return point, rot[:, 2] * self.bodies[door].hinge_sign

    def furniture_under(self, point) -> str | None:
        """The furniture with the highest top below `point`, under it."""
        best, top = None, -1.0
        for iri in sorted(self.bodies):
            if self.bodies[iri].kind != "furniture":
                continue
            lo, hi = self.aabb(iri)
            if lo[0] <= point[0] <= hi[0] and lo[1] <= point[1] <= hi[1] and top < hi[2] <= point[2]:
                best, top = iri, float(hi[2])
        return best

    def support_of(self, iri: str) -> str | None:
        """The furniture an object stands on (its top within 3 cm of the object's bottom)."""
        lo, hi = self.aabb(iri)
        c = (lo + hi) / 2
        best = None
        for other in sorted(self.bodies):
            b = self.bodies[other]
            if b.kind != "furniture" or other == iri:
                continue
            olo, ohi = self.aabb(other)
            if olo[0] <= c[0] <= ohi[0] and olo[1] <= c[1] <= ohi[1] and abs(ohi[2] - lo[2]) < 0.03:
                best = other
            for top, flo, fhi in b.floors:  # inside a cabinet, on its bottom or a shelf
                if flo[0] <= c[0] <= fhi[0] and flo[1] <= c[1] <= fhi[1] and abs(top - lo[2]) < 0.03:
                    best = other
        return best

    def container_at(self, point) -> str | None:
        """The hollow furniture (a cabinet) whose interior holds `point`, or None."""
        for iri in sorted(self.bodies):
            b = self.bodies[iri]
            if b.kind == "furniture" and b.inner is not None and \
                    np.all(np.asarray(b.inner[0]) < point) and np.all(np.asarray(point) < b.inner[1]):
                return iri
        return None

    def floor_under(self, iri: str, point) -> float | None:
        """Height of the highest surface inside hollow furniture `iri` at or below `point`."""
        best = None
        for top, lo, hi in self.bodies[iri].floors:
            if lo[0] <= point[0] <= hi[0] and lo[1] <= point[1] <= hi[1] and top <= point[2] + 0.01:
                best = top if best is None else max(best, top)
        return best

    def front_face(self, iri: str) -> np.ndarray:
        """A point of furniture `iri`'s front face (its +x side), at its centre."""
        b = self.bodies[iri]
        pos, _ = self.pose(iri)
        return pos + b.rotation[:, 0] * b.size[0] / 2

    def top_under(self, point, exclude: tuple[str, ...] = ()) -> float:
        """Height of the highest furniture top under `point` (x, y), or 0 (the floor);
        a 3-D point inside a cabinet: the cabinet's floor or shelf under it."""
        if len(point) > 2:
            inside = self.container_at(point)
            if inside is not None and inside not in exclude:
                floor = self.floor_under(inside, point)
                if floor is not None:
                    return floor
        top = 0.0
        for iri in sorted(self.bodies):
            b = self.bodies[iri]
            if b.kind != "furniture" or iri in exclude:
                continue
            lo, hi = self.aabb(iri)
            if lo[0] <= point[0] <= hi[0] and lo[1] <= point[1] <= hi[1]:
                top = max(top, float(hi[2]))
        return top

    def instances(self, cls: str, subclasses: frozenset[str] = frozenset()) -> list[str]:
        """Bodies whose map classes include `cls` (or one of its known subclasses)."""
        wanted = {cls} | set(subclasses)
        return [iri for iri in sorted(self.bodies)
                if wanted & set(self.bodies[iri].types) or iri in wanted]

    def obstacles(self, exclude: tuple[str, ...] = (), swing: bool = True) -> list[tuple[float, float, float, float, float]]:
        """Footprints the base must keep clear of, as placement wants them:
        (cx, cy, half_w, half_d, yaw). Furniture is its box; a door, with
        `swing`, the whole area its panel sweeps from where it is now to fully
        open (the robot should not stand where a door may swing), else the panel
        as it is now (what the base would bump into on its way). Same order
        as `obstacle_names()`."""
        return [box for _, box in self._obstacles(exclude, swing)]

    def obstacle_names(self, exclude: tuple[str, ...] = ()) -> list[str]:
        return [name for name, _ in self._obstacles(exclude, False)]

    def _obstacles(self, exclude, swing):
        out = []
        for iri in sorted(self.bodies):
            b = self.bodies[iri]
            if b.kind == "object" or iri in exclude:
                continue
            if b.kind == "furniture":
                pos, _ = self.pose(iri)
                yaw = math.atan2(b.rotation[1, 0], b.rotation[0, 0])
                out.append((iri, (float(pos[0]), float(pos[1]), b.size[0] / 2, b.size[1] / 2, yaw)))
            elif swing:
                hinge, _ = self.hinge_frame(iri)
                # from where it is now: an open door only swings further open (shutting it is the robot's act)
                now = min(max(self.door_angle(iri), 0.0), DOOR_OPEN_LIMIT)
                pts = [hinge] + [self.handle_point(iri, a) for a in np.linspace(now, DOOR_OPEN_LIMIT, 12)]
                plo, phi = self.aabb(iri)  # and the panel where it is now, beyond its handle
                lo, hi = np.minimum(np.min(pts, axis=0), plo), np.maximum(np.max(pts, axis=0), phi)
                c, h = (lo + hi) / 2, (hi - lo) / 2 + 0.02
                out.append((iri, (float(c[0]), float(c[1]), float(h[0]), float(h[1]), 0.0)))
            else:
                lo, hi = self.aabb(iri)
                c, h = (lo + hi) / 2, (hi - lo) / 2
                out.append((iri, (float(c[0]), float(c[1]), float(h[0]), float(h[1]), 0.0)))
        return out

    def start_pose(self, radius: float) -> tuple[float, float, float]:
        """Where the robot starts: in the map's room when it poses one (rooms are not
        built), at the point nearest the room's centre (a 10 cm grid, ties by angle)
        whose footprint of `radius` keeps 10 cm clear of the furniture and doors,
        facing the room's +x; else the origin."""
        from recompile.runtime.motion.placement import box_distance  # here: it loads casadi

        if not self.map.rooms:
            return (0.0, 0.0, 0.0)
        room = self.map.rooms[0]
        cx, cy = room.pose[0][3], room.pose[1][3]
        yaw = math.atan2(room.pose[1][0], room.pose[0][0])
        boxes = self.obstacles()
        for ring in range(0, 21):
            steps = max(1, 8 * ring)
            for k in range(steps):
                a = 2 * math.pi * k / steps
                x, y = cx + 0.1 * ring * math.cos(a), cy + 0.1 * ring * math.sin(a)
                if all(box_distance(x, y, box) >= radius + 0.1 for box in boxes):
                    return (round(x, 6), round(y, 6), yaw)
        return (cx, cy, yaw)

    def state(self) -> tuple:
        """Every body's pose and every door's angle, sorted by IRI (for comparing runs)."""
        out = []
        for iri in sorted(self.bodies):
            if self.bodies[iri].kind == "door":
                out.append((iri, (self.door_angle(iri),)))
            else:
                pos, orn = self.pose(iri)
                out.append((iri, tuple(float(v) for v in (*pos, *orn))))
        return tuple(out)


def _rz(a: float) -> np.ndarray:
    c, s = math.cos(a), math.sin(a)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def _rotation(o: MapObject) -> np.ndarray:
    r = np.array(o.pose, dtype=float)[:3, :3]
    u, _, vt = np.linalg.svd(r)
    return u @ vt


def classify(o: MapObject) -> str:
    """'door', 'part' (handles, hinges: geometry of their door), 'object' or 'furniture'."""
    if o.hinged_to or o.is_a("Door"):
        return "door"
    if o.is_a("Handle", "Hinge", "Knob", "Joint") or (_PARTS.search(o.name) and max(o.size) < SMALL):
        return "part"
    if max(o.size) < SMALL:
        return "object"
    return "furniture"


def build_world(semantic_map: SemanticMap, client: int, reporter: Reporter) -> World:
    """Create the scene in PyBullet client `client` (which must be empty but for a plane)."""
    world = World(client, semantic_map)
    posed = [o for o in semantic_map.objects if o.pose is not None]
    for o in semantic_map.objects:
        if o.pose is None and max(o.size) > 0 and not o.hinged_to:
            reporter.warning("W0701", f"{o.name} has no pose in the map (no SemanticMapPerception); not built", o.span)
    owners = {part: o.iri for o in semantic_map.objects for part in o.parts}
    kinds = {o.iri: classify(o) for o in posed}
    parts_of: dict[str, list[MapObject]] = {}
    for o in posed:
        if kinds[o.iri] == "part" and o.iri in owners:
            parts_of.setdefault(owners[o.iri], []).append(o)

    doors_by_carrier: dict[str, list[MapObject]] = {}
    for o in posed:
        if kinds[o.iri] != "door":
            continue
        carrier = o.hinged_to or owners.get(o.iri)
        if carrier is None or kinds.get(carrier) != "furniture":
            reporter.warning("W0702", f"door {o.name} is hinged to nothing in the map; built as a fixed panel", o.span)
            kinds[o.iri] = "furniture"
            continue
        doors_by_carrier.setdefault(carrier, []).append(o)

    # Furniture first, standing on the floor.
    for o in posed:
        if kinds[o.iri] != "furniture":
            continue
        rot = _facing_its_doors(o, _rotation(o), doors_by_carrier.get(o.iri, []), reporter)
        size = tuple(max(s, 0.02) for s in o.size)
        center = np.array([r[3] for r in o.pose[:3]])
        half_z = float((np.abs(rot) @ np.array(size))[2] / 2)
        gap = center[2] - half_z  # between the floor and the furniture's bottom
        # Parts of other furniture (drawers, shelves) stay where the map puts them, inside their owner.
        if o.iri not in owners and not o.is_a("Drawer") and (-0.01 > gap or 0.01 < gap < MOUNTED):
            reporter.note("N0701", f"{o.name} stands on the floor: centre height {center[2]:.3f} m "
                          f"-> {half_z:.3f} m", o.span)
            center[2] = half_z
        map_center = np.array([r[3] for r in o.pose[:3]])
        _add_furniture(world, o, center, rot, size, doors_by_carrier.get(o.iri, []), parts_of, reporter, map_center,
                       semantic_map)

    # Then small objects, settled onto the highest furniture beneath them.
    for o in posed:
        if kinds[o.iri] != "object":
            continue
        _add_object(world, o, reporter)
    return world


def _facing_its_doors(o: MapObject, rot, doors, reporter) -> np.ndarray:
    """The furniture's rotation, turned 180 degrees about z when every door of it
    faces the other way (KnowRob: an object's front is its +x; a door's front and
    its handle are on the side it opens to): fmi_hospital_room.owl's cabinet1
    looks at the wall behind it, while its door and handle face the room."""
    if not doors or not all(float(_rotation(d)[:, 0] @ rot[:, 0]) < -0.5 for d in doors):
        return rot
    reporter.note("N0743", f"{o.name} is turned 180 degrees to face where its door "
                  f"{', '.join(d.name for d in sorted(doors, key=lambda d: d.iri))} faces "
                  f"(the map's rotation puts its front at the back)", o.span)
    return rot @ np.diag([-1.0, -1.0, 1.0])


def _add_furniture(world: World, o: MapObject, center, rot, size, doors, parts_of, reporter, map_center,
                   semantic_map: SemanticMap) -> None:
    p, cid = world.p, world.client
    orn = quat_from_matrix(rot)
    half = [s / 2 for s in size]
    front = rot[:, 0].copy()
    front[2] = 0.0
    front = front / (np.linalg.norm(front) or 1.0)
    links: dict[str, list] = {k: [] for k in ("mass", "col", "vis", "pos", "orn", "ipos", "iorn", "parent",
                                              "type", "axis")}
    door_bodies, openings = [], []
    for door in sorted(doors, key=lambda d: d.iri):
        placed = _place_door(o, map_center, rot, size, door, parts_of.get(door.iri, []), reporter,
                             semantic_map.details(o), semantic_map.details(door))
        if placed is None:
            continue
        hinge_local, panel_local, dsize, sign, handle_local, axis, side = placed
        centre_local = np.array(hinge_local) + np.array(panel_local)
        openings.append((axis, side, centre_local, dsize))
        dhalf = [s / 2 for s in dsize]
        links["mass"].append(2.0)
        # The panel and a vertical handle bar the fingers can close around, one rigid link.
        bar = [HANDLE_BAR[0] / 2, HANDLE_BAR[0] / 2, HANDLE_BAR[1] / 2]
        links["col"].append(p.createCollisionShapeArray(
            [p.GEOM_BOX, p.GEOM_BOX], halfExtents=[dhalf, bar], collisionFramePositions=[panel_local, handle_local],
            physicsClientId=cid))
        links["vis"].append(p.createVisualShapeArray(
            [p.GEOM_BOX, p.GEOM_BOX], halfExtents=[dhalf, bar], visualFramePositions=[panel_local, handle_local],
            rgbaColors=[(0.55, 0.38, 0.22, 1), (0.8, 0.8, 0.85, 1)], physicsClientId=cid))
        links["pos"].append(hinge_local)
        links["orn"].append((0, 0, 0, 1))
        links["ipos"].append(panel_local)
        links["iorn"].append((0, 0, 0, 1))
        links["parent"].append(0)
        links["type"].append(p.JOINT_REVOLUTE)
        links["axis"].append((0, 0, sign))
        door_bodies.append((door, dsize, sign, handle_local, panel_local))
    inner, floors = None, ()
    if openings and not o.is_a("Drawer"):
        # A cabinet: panels around its interior, its front open behind each door.
        boxes, floor_boxes = _hollow_panels(size, openings)
        col = p.createCollisionShapeArray([p.GEOM_BOX] * len(boxes), halfExtents=[b[1] for b in boxes],
                                          collisionFramePositions=[b[0] for b in boxes], physicsClientId=cid)
        # Seen through an opening, the interior is shaded (a lining inside the back panel), so pictures show it.
        shown = boxes + _lining(size, openings)
        colours = [_colour(o)] * len(boxes) + [_INTERIOR] * (len(shown) - len(boxes))
        vis = p.createVisualShapeArray([p.GEOM_BOX] * len(shown), halfExtents=[b[1] for b in shown],
                                       visualFramePositions=[b[0] for b in shown],
                                       rgbaColors=colours, physicsClientId=cid)
        inner = placement.footprint(center, rot, [s - 2 * WALL for s in size])
        floors = []
        for c, ext in floor_boxes:
            lo, hi = placement.footprint(center + rot @ np.array(c), rot, 2 * np.array(ext))
            floors.append((float(hi[2]), tuple(float(v) for v in lo[:2]), tuple(float(v) for v in hi[:2])))
        floors = tuple(sorted(floors))
    else:
        col = p.createCollisionShape(p.GEOM_BOX, halfExtents=half, physicsClientId=cid)
        vis = p.createVisualShape(p.GEOM_BOX, halfExtents=half, rgbaColor=_colour(o), physicsClientId=cid)
    body_id = p.createMultiBody(0.0, col, vis, basePosition=center.tolist(), baseOrientation=orn,
                                linkMasses=links["mass"], linkCollisionShapeIndices=links["col"],
                                linkVisualShapeIndices=links["vis"], linkPositions=links["pos"],
                                linkOrientations=links["orn"], linkInertialFramePositions=links["ipos"],
                                linkInertialFrameOrientations=links["iorn"], linkParentIndices=links["parent"],
                                linkJointTypes=links["type"], linkJointAxis=links["axis"], physicsClientId=cid)
    world.bodies[o.iri] = Body(o.iri, "furniture", body_id, size, rotation=rot, front=front, types=o.types,
                               inner=inner, floors=floors)
    for j, (door, dsize, sign, handle_local, panel_local) in enumerate(door_bodies):
        # Doors stay where they are put (friction in the hinge) and stop at their limits.
        p.changeDynamics(body_id, j, jointLowerLimit=0.0, jointUpperLimit=DOOR_OPEN_LIMIT, jointDamping=0.5,
                         physicsClientId=cid)
        p.setJointMotorControl2(body_id, j, p.VELOCITY_CONTROL, targetVelocity=0, force=0.3, physicsClientId=cid)
        world.bodies[door.iri] = Body(door.iri, "door", body_id, dsize, link=j, carrier=o.iri, rotation=rot,
                                      handle=tuple(handle_local), hinge_sign=sign, types=door.types,
                                      inertial=tuple(panel_local))
        world.doors[o.iri] = door.iri


_INTERIOR = (0.33, 0.26, 0.2, 1)


def _lining(size, openings):
    """Thin visual plates just inside the panel opposite each opened face (no collision)."""
    half = np.array(size, dtype=float) / 2
    out = []
    for axis, side in sorted({(a, s) for a, s, _, _ in openings}):
        c, ext = np.zeros(3), half.copy() - WALL
        c[axis] = -side * (half[axis] - WALL - 0.002)
        ext[axis] = 0.001
        out.append((c.tolist(), ext.tolist()))
    return out


def _hollow_panels(size, openings):
    """The panels of a hollow box of `size` (in its own frame) whose faces are open
    behind each door: [(centre, half extents)], and the floors among them.

    Each face is a WALL-thick slab; a face with doors is cut into the pieces
    around the openings (each door's rectangle, OPENING_INSET smaller, so the
    closed door covers it); each opening gets a compartment floor at its lower
    edge (a shelf as wide as the opening, the box's depth) unless it is the
    bottom panel already.
    """
    half = np.array(size, dtype=float) / 2
    boxes, floors = [], []
    cuts: dict[tuple[int, float], list] = {}
    for axis, side, centre, dsize in openings:
        along = 1 - axis
        u = (centre[along] - dsize[along] / 2 + OPENING_INSET, centre[along] + dsize[along] / 2 - OPENING_INSET)
        z = (centre[2] - dsize[2] / 2 + OPENING_INSET, centre[2] + dsize[2] / 2 - OPENING_INSET)
        cuts.setdefault((axis, side), []).append((u, z))
    for axis in (0, 1, 2):
        for side in (-1.0, 1.0):
            rects = cuts.get((axis, side), [])
            if not rects:
                c = np.zeros(3)
                c[axis] = side * (half[axis] - WALL / 2)
                ext = half.copy()
                ext[axis] = WALL / 2
                boxes.append((c.tolist(), ext.tolist()))
                if axis == 2 and side < 0:
                    floors.append((c.tolist(), ext.tolist()))
                continue
            along = 1 - axis
            us = sorted({-half[along], half[along], *(float(np.clip(v, -half[along], half[along]))
                                                       for r in rects for v in r[0])})
            zs = sorted({-half[2], half[2], *(float(np.clip(v, -half[2], half[2])) for r in rects for v in r[1])})
            for z0, z1 in zip(zs, zs[1:]):
                run = None  # merge the free cells of a row into one panel
                for u0, u1 in list(zip(us, us[1:])) + [(None, None)]:
                    free = u0 is not None and not any(r[0][0] <= (u0 + u1) / 2 <= r[0][1] and
                                                      r[1][0] <= (z0 + z1) / 2 <= r[1][1] for r in rects)
                    if free:
                        run = (run[0], u1) if run else (u0, u1)
                        continue
                    if run and run[1] - run[0] > 1e-6 and z1 - z0 > 1e-6:
                        c, ext = np.zeros(3), np.zeros(3)
                        c[axis], ext[axis] = side * (half[axis] - WALL / 2), WALL / 2
                        c[along], ext[along] = (run[0] + run[1]) / 2, (run[1] - run[0]) / 2
                        c[2], ext[2] = (z0 + z1) / 2, (z1 - z0) / 2
                        boxes.append((c.tolist(), ext.tolist()))
                    run = None
            for (u0, u1), (z0, _) in rects:
                if z0 - WALL < -half[2] + WALL + 0.01:
                    continue  # the opening starts at the bottom panel: that is its floor
                c, ext = np.zeros(3), np.zeros(3)
                c[axis], ext[axis] = side * WALL / 2, half[axis] - WALL / 2  # from the back panel to the face
                c[along], ext[along] = (u0 + u1) / 2, (u1 - u0) / 2
                c[2], ext[2] = z0 - WALL / 2, WALL / 2
                boxes.append((c.tolist(), ext.tolist()))
                floors.append((c.tolist(), ext.tolist()))
    return boxes, floors


def _place_door(carrier: MapObject, center, rot, size, door: MapObject, parts, reporter,
                carrier_class: ClassDetails | None = None, door_class: ClassDetails | None = None):
    """Hinge and panel of a door in the carrier's frame, snapped onto the carrier's face.

    `center` is the carrier's centre as the map gives it, so a door keeps its
    place on its carrier when the carrier is settled onto the floor.
    The face is the one whose normal the door's own x axis (its thin side)
    points along; the panel is moved along the face until it fits (onto the
    nearest compartment of the carrier's class grid, when it has one); the
    hinge is the HingedJoint part's edge when the map poses one, else the edge
    the door's class says, else the panel's outer edge (furthest from the
    carrier's middle); the handle is the map's handle part when it is on the
    panel, else at the class's inset from the free edge (default 5 cm); the
    door opens outwards. Returns (hinge, panel centre relative to the hinge,
    size, axis sign, handle relative to the hinge, face axis, face side).
    """
    half = np.array(size) / 2
    d_rot = _rotation(door)
    d_center = np.array([r[3] for r in door.pose[:3]])
    local = rot.T @ (d_center - center)
    normal_local = rot.T @ d_rot[:, 0]
    axis = 0 if abs(normal_local[0]) >= abs(normal_local[1]) else 1
    # The side the door's front points to, else (a door seen edge-on) the side it is on.
    side = float(np.sign(normal_local[axis])) if abs(normal_local[axis]) > 0.5 else (1.0 if local[axis] >= 0 else -1.0)
    along = 1 - axis
    thick = door_class.thickness if door_class is not None and door_class.thickness else DOOR_THICKNESS
    width = min(max(door.size[1], 0.05), 2 * half[along])
    height = min(max(door.size[2], 0.05), 2 * half[2])
    dsize = [0.0, 0.0, height]
    dsize[axis] = thick
    dsize[along] = width
    snapped = local.copy()
    snapped[axis] = side * (half[axis] + thick / 2 + 0.002)
    if carrier_class is not None and carrier_class.grid is not None:
        snapped[along], snapped[2] = _compartment(carrier, door, half[along], half[2], local[along], local[2],
                                                  carrier_class, side * (1 if axis == 0 else -1), reporter)
    snapped[along] = float(np.clip(snapped[along], -(half[along] - width / 2), half[along] - width / 2))
    snapped[2] = float(np.clip(snapped[2], -(half[2] - height / 2), half[2] - height / 2))
    if np.linalg.norm(snapped - local) > 0.02:  # more than the panel's own thickness
        reporter.note("N0702", f"door {door.name} placed onto the face of {carrier.name} "
                      f"(moved {np.linalg.norm(snapped - local) * 100:.1f} cm)", door.span)
    hinge_pose = [q for q in parts if q.is_a("Hinge", "Joint") or "hinge" in q.name.lower()]
    outer = 1.0 if snapped[along] >= 0 else -1.0
    if hinge_pose:
        h_local = rot.T @ (np.array([r[3] for r in hinge_pose[0].pose[:3]]) - center)
        edge = 1.0 if h_local[along] >= snapped[along] else -1.0
    elif door_class is not None and door_class.hinge_edge == "inner":
        edge = -outer
    else:
        edge = outer
    hinge = snapped.copy()
    hinge[along] += edge * width / 2
    panel = snapped - hinge  # from the hinge to the panel centre
    u = np.zeros(3)
    u[along] = -edge
    n = np.zeros(3)
    n[axis] = side
    sign = 1.0 if np.cross(u, n)[2] > 0 else -1.0  # positive angle turns the panel out of the face
    handles = [q for q in parts if q.is_a("Handle", "Knob") or "handle" in q.name.lower()]
    on_panel = None
    if handles:
        # A part of the door: where the map puts it on the door, wherever the door was moved to.
        h = rot.T @ (np.array([r[3] for r in handles[0].pose[:3]]) - center) - local
        h[axis] = rot.T[axis] @ (np.array([r[3] for r in handles[0].pose[:3]]) - center) - snapped[axis]
        # Only on the panel's free half: a handle by the hinge could not swing the door.
        if abs(h[along]) <= width / 2 and abs(h[2]) <= height / 2 and -0.01 <= side * h[axis] <= 0.10 \
                and -edge * h[along] > 0:
            on_panel = h + panel
        else:
            reporter.note("N0744", f"{handles[0].name} is not on the free half of door {door.name}'s panel in "
                          f"the map ({-edge * h[along] * 100:.0f} cm from its centre towards the free edge, "
                          f"{side * h[axis] * 100:.0f} cm out of its face); the handle is put where "
                          f"{_class_of(door, door_class)} has it", handles[0].span)
    if on_panel is not None:
        h = on_panel
    else:  # a handle near the free edge, at the panel's middle
        inset = door_class.handle_inset if door_class is not None and door_class.handle_inset else 0.05
        h = panel.copy()
        h[along] = -edge * (width - inset)
    h[axis] = side * (thick / 2 + HANDLE_OUT)
    return hinge.tolist(), panel.tolist(), dsize, sign, h.tolist(), axis, side


def _class_of(o: MapObject, details: ClassDetails | None) -> str:
    return a_or_an(local_name(details.iri)) if details is not None else "a door"


def _compartment(carrier: MapObject, door: MapObject, half_along, half_z, u, z, details: ClassDetails,
                 rightward: float, reporter) -> tuple[float, float]:
    """The centre (along the face, height) of the compartment of the carrier's class
    grid nearest (u, z), in the carrier's frame; said in note N0745. `rightward`
    is +1 when the face's along axis points to the right of someone facing it."""
    columns, rows = details.grid
    cu = [-half_along + (i + 0.5) * 2 * half_along / columns for i in range(columns)]
    cz = [-half_z + (j + 0.5) * 2 * half_z / rows for j in range(rows)]
    i = min(range(columns), key=lambda k: (abs(cu[k] - u), k))
    j = min(range(rows), key=lambda k: (abs(cz[k] - z), k))
    column = i + 1 if rightward > 0 else columns - i
    why = ""
    wanted = details.door_compartment
    if wanted is not None and 1 <= wanted[0] <= columns and 1 <= wanted[1] <= rows and (column, j + 1) != wanted:
        why = f" (as the class has it; the map puts it in compartment {column}, row {j + 1})"
        column, j = wanted[0], wanted[1] - 1
        i = column - 1 if rightward > 0 else columns - column
    reporter.note("N0745", f"door {door.name} closes compartment {column} of {columns} from the left, row {j + 1} "
                  f"of {rows} from the bottom, of {carrier.name} ({_class_of(carrier, details)}){why}", door.span)
    return cu[i], cz[j]


def _furniture(world: World) -> list[placement.Furniture]:
    """The furniture of the scene built so far, in IRI order, as the placement
    geometry sees it (AABBs and front faces read from PyBullet)."""
    out = []
    for iri in sorted(world.bodies):
        b = world.bodies[iri]
        if b.kind != "furniture":
            continue
        lo, hi = world.aabb(iri)
        out.append(placement.Furniture(iri, lo, hi, b.inner, b.floors, b.front,
                                       world.front_face(iri) if b.front is not None else None))
    return out


def _report_placement(world: World, o: MapObject, where: placement.Placement, reporter) -> None:
    """The diagnostics of an object's placement: W0703 for each solid box it was
    found inside, then N0746 (moved onto a compartment's floor) or N0703 (moved
    to stand stably) when it moved more than 2 mm."""
    for iri in where.inside_solid:
        reporter.warning("W0703", f"{o.name} is inside {local_name(iri)}, which is built as a solid box; "
                         f"it is put on its top instead", o.span)
    if where.shift <= 0.002:
        return
    if where.bounds is not None:
        door = world.doors.get(where.support)
        behind = f" behind door {local_name(door)}" if door else ""
        reporter.note("N0746", f"{o.name} stands in {local_name(where.support)}'s compartment{behind} "
                      f"(moved {where.shift * 100:.1f} cm onto its floor)", o.span)
    else:
        on = local_name(where.support) if where.support else "the floor"
        reporter.note("N0703", f"{o.name} rests on {on} (moved {where.shift * 100:.1f} cm to stand stably)", o.span)


def _object_body(world: World, o: MapObject, size, round_: bool, position, rot) -> int:
    """A dynamic body for a small object: a cylinder (0.3 kg) when `round_`, else a
    box (0.2 kg), with high lateral friction so it stays where it is put."""
    p, cid = world.p, world.client
    radius = min(size[0], size[1]) / 2
    if round_:
        col = p.createCollisionShape(p.GEOM_CYLINDER, radius=radius, height=size[2], physicsClientId=cid)
        vis = p.createVisualShape(p.GEOM_CYLINDER, radius=radius, length=size[2], rgbaColor=_colour(o),
                                  physicsClientId=cid)
    else:
        col = p.createCollisionShape(p.GEOM_BOX, halfExtents=[s / 2 for s in size], physicsClientId=cid)
        vis = p.createVisualShape(p.GEOM_BOX, halfExtents=[s / 2 for s in size], rgbaColor=_colour(o),
                                  physicsClientId=cid)
    mass = 0.3 if round_ else 0.2
    body_id = p.createMultiBody(mass, col, vis, basePosition=position, baseOrientation=quat_from_matrix(rot),
                                physicsClientId=cid)
    p.changeDynamics(body_id, -1, lateralFriction=1.0, rollingFriction=0.001, spinningFriction=0.001,
                     physicsClientId=cid)
    return body_id


def _add_object(world: World, o: MapObject, reporter) -> None:
    """Adds a small object of the map as a dynamic body, settled onto its support
    (placement.place), with a note for every correction of the map's pose."""
    rot = _rotation(o)
    size = tuple(max(s, 0.03) for s in o.size)  # a map's 0 cm side is a body PyBullet cannot make
    center = np.array([r[3] for r in o.pose[:3]], dtype=float)
    round_ = bool(any(_ROUND.search(local_name(t)) for t in o.types) or _ROUND.search(o.name))
    where = placement.place(center, rot, size, round_, _furniture(world))
    _report_placement(world, o, where, reporter)
    body_id = _object_body(world, o, size, round_, where.position.tolist(), rot)
    world.bodies[o.iri] = Body(o.iri, "object", body_id, size, "cylinder" if round_ else "box", rotation=rot,
                               types=o.types)


def _colour(o: MapObject) -> tuple[float, float, float, float]:
    if o.is_a("Bed"):
        return (0.85, 0.88, 0.95, 1)
    if o.is_a("Bottle"):
        return (0.1, 0.5, 0.9, 1)
    if max(o.size) < SMALL:
        return (0.9, 0.4, 0.1, 1)
    return (0.72, 0.6, 0.45, 1)
