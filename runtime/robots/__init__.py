"""Robot descriptions: the bundled mobile manipulator and what the runtime needs to know about it.

`URDF_PATH` is the default robot (recompile_mm.urdf, written by make_urdf.py);
pr2_like.urdf and amigo_like.urdf beside it are the RoboEarth experiment's two
robots (docs/robot.md), with their self-models (.owl).
`RobotSpec.from_urdf(path)` reads a URDF that follows the project's naming
convention (below) and returns the facts the motion library and the
simulation use: joint names by role, joint limits (position, velocity,
effort from the URDF; acceleration and jerk, which URDF cannot say, from
`DYNAMIC_LIMITS`), link names, the arm's shoulder position on the base, its
reachable annulus, the base footprint (its enclosing radius, and circles
covering its shapes as seen from above) and the gripper's opening.

Naming convention (a `--robot FILE` URDF must follow it):
- planar base: `base_x_joint` (prismatic, x), `base_y_joint` (prismatic, y),
  `base_yaw_joint` (revolute, z), from a fixed root link to `base_link`;
- arm: `arm_joint_1`, `arm_joint_2`, ... (revolute, in chain order); joint 2
  is the shoulder, the point reach is measured from;
- gripper: `left_finger_joint`, `right_finger_joint` (prismatic, 0 = closed,
  opening = sum of both), on `left_finger_link` / `right_finger_link`;
- `tool_frame`: the grasp centre between the fingers, z = approach direction,
  y = from the right finger towards the left one.
"""
from __future__ import annotations

import math
import xml.etree.ElementTree as ET
from dataclasses import dataclass, field
from importlib.resources import files
from pathlib import Path

from recompile.compiler.urdf import UrdfError, read_urdf

URDF_PATH = Path(str(files(__name__).joinpath("recompile_mm.urdf")))

BASE_JOINTS = ("base_x_joint", "base_y_joint", "base_yaw_joint")
FINGER_JOINTS = ("left_finger_joint", "right_finger_joint")
FINGER_LINKS = ("left_finger_link", "right_finger_link")
BASE_LINK, TOOL_LINK = "base_link", "tool_frame"

# Acceleration and jerk limits by joint role (URDF has no place for them):
# (acceleration, jerk) in m/s^2, m/s^3 or rad/s^2, rad/s^3.
DYNAMIC_LIMITS = {
    "base_linear": (0.8, 4.0),
    "base_yaw": (1.5, 8.0),
    "arm": (3.0, 20.0),
    "finger": (0.5, 5.0),
}


# The URDF cannot be read or does not follow the naming convention: the URDF
# reader's one error type (`path`, `line`, `col`), under the runtime's name.
RobotDescriptionError = UrdfError


@dataclass(frozen=True)
class JointLimit:
    lower: float
    upper: float
    velocity: float
    acceleration: float
    jerk: float
    effort: float


@dataclass(frozen=True)
class RobotSpec:
    """What the runtime knows about a robot, read from its URDF.

    Reach is measured from the shoulder (`shoulder_offset`, in the base frame
    at yaw 0): a target is reachable when its horizontal distance from the
    shoulder is at least `reach_min`, its 3-D distance at most `reach_max` and
    its height within `reach_z`; there the arm reaches it with a horizontal
    approach (tool z level, pointing away from the shoulder) and, below the
    shoulder, with a top-down one. These are conservative, not the outer
    envelope, because placement treats them as "surely reachable"
    (tests/runtime/test_ik.py checks that claim with the IK).
    """

    urdf_path: Path
    name: str
    base_joints: tuple[str, str, str]
    arm_joints: tuple[str, ...]
    finger_joints: tuple[str, str]
    finger_links: tuple[str, str]
    base_link: str
    tool_link: str
    limits: dict[str, JointLimit] = field(repr=False)
    shoulder_offset: tuple[float, float, float]
    arm_length: float          # shoulder -> tool frame, fully stretched
    reach_min: float
    reach_max: float
    reach_z: tuple[float, float]
    footprint_radius: float
    gripper_max_opening: float
    home_arm_q: tuple[float, ...]   # the "ready" pose: tool ahead of the chest, approach forward
    # (x, y, r) in the base frame: circles covering base_link from above, so a square
    # base is not taken for its enclosing circle (which sticks out 14 cm past a
    # PR2-like's front); () means the one circle of footprint_radius.
    footprint: tuple[tuple[float, float, float], ...] = ()

    def footprint_circles(self) -> tuple[tuple[float, float, float], ...]:
        return self.footprint or ((0.0, 0.0, self.footprint_radius),)

    @property
    def movable_joints(self) -> tuple[str, ...]:
        return self.base_joints + self.arm_joints + self.finger_joints

    def limit_arrays(self, joints) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(v_max, a_max, j_max) for the joints, in their order (for trajectory.plan)."""
        import numpy as np  # here, not at the top: a dry run asks this module only for the URDF's path

        lims = [self.limits[j] for j in joints]
        return (np.array([lim.velocity for lim in lims]), np.array([lim.acceleration for lim in lims]),
                np.array([lim.jerk for lim in lims]))

    @classmethod
    def from_urdf(cls, path: str | Path = URDF_PATH) -> "RobotSpec":
        """Read a URDF; raises RobotDescriptionError (located) for anything
        unreadable, malformed or not following the naming convention."""
        path = Path(path).resolve()
        try:
            return cls._from_urdf(path)
        except RobotDescriptionError:
            raise
        except (ValueError, TypeError, AttributeError, KeyError) as exc:
            # a missing attribute or child element, a number that is not one
            raise RobotDescriptionError(f"malformed robot description: {exc!r}", path) from exc

    @classmethod
    def _from_urdf(cls, path: Path) -> "RobotSpec":
        import numpy as np  # not at the top: a dry run asks this module only for the URDF's path

        try:
            urdf = read_urdf(path)
        except OSError as exc:
            raise RobotDescriptionError(f"cannot read robot description: {exc}", path) from exc
        except UrdfError as exc:
            if isinstance(exc.__cause__, ET.ParseError):  # said as a run says it (E0706)
                raise RobotDescriptionError(f"cannot parse robot description: {exc.__cause__}", path,
                                            exc.line, exc.col) from exc
            raise
        root = urdf.document

        def at(name: str) -> dict:
            """Where the element named `name` starts, for the diagnostic."""
            line, col = urdf.position(name)
            return {"line": line, "col": col}

        joints = {j.get("name"): j for j in root.iter("joint")}
        links = {lk.get("name"): lk for lk in root.iter("link")}
        arm = []
        while f"arm_joint_{len(arm) + 1}" in joints:
            arm.append(f"arm_joint_{len(arm) + 1}")
        missing = [n for n in BASE_JOINTS + FINGER_JOINTS if n not in joints]
        missing += [n for n in (BASE_LINK, TOOL_LINK) + FINGER_LINKS if n not in links]
        if len(arm) < 6:
            missing.append(f"arm_joint_1..arm_joint_6 (found {len(arm)})")
        if missing:
            raise RobotDescriptionError(f"not a recompile mobile manipulator, missing {', '.join(missing)}", path)

        limits = {}
        for name in BASE_JOINTS + tuple(arm) + FINGER_JOINTS:
            lim = joints[name].find("limit")
            if lim is None:
                raise RobotDescriptionError(f"joint {name} has no <limit>", path, **at(name))
            role = ("base_linear" if name in BASE_JOINTS[:2] else "base_yaw" if name == BASE_JOINTS[2]
                    else "finger" if name in FINGER_JOINTS else "arm")
            acc, jerk = DYNAMIC_LIMITS[role]
            try:
                limits[name] = JointLimit(float(lim.get("lower", -math.inf)), float(lim.get("upper", math.inf)),
                                          float(lim.get("velocity", 1.0)), acc, jerk,
                                          float(lim.get("effort", 100.0)))
            except ValueError as exc:
                raise RobotDescriptionError(f"joint {name}: bad <limit>: {exc}", path, **at(name)) from exc

        # Kinematic chain at zero configuration (all this robot's joints
        # have identity rpy, so offsets add up; a rotated chain would need
        # the full transforms, which from_urdf then refuses).
        parent_of = {j.find("child").get("link"): j for j in joints.values()}

        def origin(joint) -> np.ndarray:
            o = joint.find("origin")
            if o is not None and any(abs(float(a)) > 1e-9 for a in o.get("rpy", "0 0 0").split()):
                raise RobotDescriptionError(f"joint {joint.get('name')} has a rotated origin; "
                                            "only axis-aligned chains are supported", path, **at(joint.get("name")))
            return np.array([float(c) for c in (o.get("xyz", "0 0 0") if o is not None else "0 0 0").split()])

        def position_in_base(link: str) -> np.ndarray:
            pos = np.zeros(3)
            while link != BASE_LINK:
                if link not in parent_of:
                    raise RobotDescriptionError(f"link {link} is not below {BASE_LINK}", path, **at(link))
                joint = parent_of[link]
                pos += origin(joint)
                link = joint.find("parent").get("link")
            return pos

        shoulder = position_in_base(joints[arm[1]].find("child").get("link"))
        arm_length = float(np.linalg.norm(position_in_base(TOOL_LINK) - shoulder))
        # Footprint: the circle about the base centre enclosing every
        # collision shape of base_link, seen from above, and circles covering them.
        shapes = []
        for col in links[BASE_LINK].iter("collision"):
            o = col.find("origin")
            ox, oy = (float(c) for c in (o.get("xyz", "0 0 0") if o is not None else "0 0 0").split()[:2])
            yaw = float((o.get("rpy", "0 0 0") if o is not None else "0 0 0").split()[2])
            for cyl in col.iter("cylinder"):
                shapes.append(("cyl", ox, oy, yaw, float(cyl.get("radius")), 0.0))
            for box in col.iter("box"):
                sx, sy, _ = (float(c) for c in box.get("size").split())
                shapes.append(("box", ox, oy, yaw, sx, sy))
        footprint = max((math.hypot(ox, oy) + (a if kind == "cyl" else math.hypot(a, b) / 2)
                         for kind, ox, oy, _, a, b in shapes), default=0.0)
        opening = sum(limits[j].upper for j in FINGER_JOINTS)
        home = _home_pose(len(arm))
        return cls(
            urdf_path=path, name=urdf.name,
            base_joints=BASE_JOINTS, arm_joints=tuple(arm), finger_joints=FINGER_JOINTS,
            finger_links=FINGER_LINKS, base_link=BASE_LINK, tool_link=TOOL_LINK, limits=limits,
            shoulder_offset=tuple(float(c) for c in shoulder), arm_length=arm_length,
            # A stretched arm has no orientation freedom left, and a folded
            # one collides with itself: keep to the comfortable middle. The
            # fractions are checked for the bundled arm (tests/runtime/
            # test_ik.py); for another URDF they are an estimate.
            reach_min=round(0.47 * arm_length, 3), reach_max=round(0.82 * arm_length, 3),
            reach_z=(round(float(shoulder[2]) - 0.55 * arm_length, 3), round(float(shoulder[2]) + 0.45 * arm_length, 3)),
            footprint_radius=footprint, gripper_max_opening=opening, home_arm_q=home,
            footprint=covering_circles(shapes),
        )


FOOTPRINT_CELL = 0.17  # m: a box is covered by the circles round cells at most this wide


def _corners(kind, ox, oy, yaw, a, b):
    """A shape's outline points seen from above (a cylinder: 16 points round it)."""
    if kind == "cyl":
        return [(ox + a * math.cos(k * math.pi / 8), oy + a * math.sin(k * math.pi / 8)) for k in range(16)]
    c, s = math.cos(yaw), math.sin(yaw)
    return [(ox + c * u - s * v, oy + s * u + c * v) for u in (-a / 2, a / 2) for v in (-b / 2, b / 2)]


def _inside(point, kind, ox, oy, yaw, a, b) -> bool:
    px, py = point[0] - ox, point[1] - oy
    if kind == "cyl":
        return math.hypot(px, py) <= a + 1e-9
    c, s = math.cos(yaw), math.sin(yaw)
    return abs(c * px + s * py) <= a / 2 + 1e-9 and abs(-s * px + c * py) <= b / 2 + 1e-9


def covering_circles(shapes) -> tuple[tuple[float, float, float], ...]:
    """Circles (x, y, r) covering the top views of `shapes` ((kind, x, y, yaw, a, b): a cylinder
    of radius a, a box of a x b): a cylinder is its circle, a box the circumscribed circles of a
    grid of cells at most FOOTPRINT_CELL wide (they stick out of its sides by under 4 cm);
    a shape lying inside another is left out. Rounded to 0.1 mm, in the shapes' order."""
    kept = [sh for i, sh in enumerate(shapes)
            if not any(j != i and all(_inside(p, *other) for p in _corners(*sh)) and (j < i or sh != other)
                       for j, other in enumerate(shapes))]
    out = []
    for kind, ox, oy, yaw, a, b in kept:
        if kind == "cyl":
            out.append((ox, oy, a))
            continue
        nu, nv = max(1, math.ceil(a / FOOTPRINT_CELL - 1e-9)), max(1, math.ceil(b / FOOTPRINT_CELL - 1e-9))
        du, dv = a / nu, b / nv
        c, s = math.cos(yaw), math.sin(yaw)
        for i in range(nu):
            for j in range(nv):
                u, v = -a / 2 + du * (i + 0.5), -b / 2 + dv * (j + 0.5)
                out.append((ox + c * u - s * v, oy + s * u + c * v, math.hypot(du, dv) / 2))
    return tuple(tuple(round(float(x), 4) for x in circle) for circle in out)


def _home_pose(n: int) -> tuple[float, ...]:
    """Elbow bent, wrist level: the tool ahead of the chest, approach forward."""
    q = [0.0] * n
    q[1], q[3] = 0.2, 2.0         # shoulder leans forward, elbow well bent
    q[5] = math.pi / 2 - q[1] - q[3]   # pitches add up to 90 deg: tool z horizontal
    return tuple(round(v, 4) for v in q)


def urdf_of(robot: str | None) -> str | None:
    """The URDF a run drives for `--robot ROBOT`: a URDF as given, an SRDL
    self-model's URDF beside it under the same name, else None (no --robot,
    or a self-model for matching only): the bundled robot, `URDF_PATH`.
    (A self-model that records its URDF, sim:urdfFile, runs that one: the
    session resolves it first, `Session.run_urdf`.)"""
    if not robot:
        return None
    beside = Path(robot).with_suffix(".urdf")
    return robot if robot.lower().endswith(".urdf") else (str(beside) if beside.is_file() else None)


_DEFAULT: RobotSpec | None = None


def default_spec() -> RobotSpec:
    """The bundled robot's spec (parsed once)."""
    global _DEFAULT
    if _DEFAULT is None:
        _DEFAULT = RobotSpec.from_urdf(URDF_PATH)
    return _DEFAULT
