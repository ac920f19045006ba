"""A URDF file, read: its links and joints (`Urdf`), the one reader of robot
descriptions. The compiler describes a URDF as an SRDL self-model from it
(compiler/srdl/urdf.py); the runtime reads its robot's limits, chain and
footprint from the same parse (runtime/robots `RobotSpec`). One error type,
`UrdfError`, located, for both: a file that is no URDF, and one the runtime
cannot drive.
"""
from __future__ import annotations

import math
import xml.etree.ElementTree as ET
from dataclasses import dataclass, field
from pathlib import Path


@dataclass(frozen=True)
class Joint:
    name: str
    type: str
    parent: str
    child: str
    axis: tuple[float, float, float]
    upper: float | None = None  # <limit upper=...>: metres for a prismatic joint, None when not given


@dataclass(frozen=True)
class Urdf:
    name: str
    links: tuple[str, ...]  # in file order
    joints: tuple[Joint, ...]
    # the links or joints a `<gazebo reference=...>` declares a force_torque sensor on, in file order
    force_torque: tuple[str, ...] = ()
    # The parsed <robot> element and the file's bytes, for readers of more than the
    # structure (the runtime's RobotSpec: limits, origins, collision shapes).
    document: ET.Element | None = field(default=None, compare=False, repr=False)
    source: bytes = field(default=b"", compare=False, repr=False)

    @property
    def root(self) -> str:
        children = {j.child for j in self.joints}
        roots = [link for link in self.links if link not in children]
        if len(roots) != 1:
            raise ValueError(f"URDF {self.name} has {len(roots)} root links ({', '.join(roots)}); expected one")
        return roots[0]

    def below(self, link: str) -> list[Joint]:
        return [j for j in self.joints if j.parent == link]

    def position(self, name: str) -> tuple[int, int]:
        """(line, column), 1-based, of the first `name="NAME"` in the file: where
        the element of that name starts, for a diagnostic; (0, 0) when absent."""
        i = self.source.find(f'name="{name}"'.encode("utf-8"))
        if i < 0:
            return 0, 0
        line_start = self.source.rfind(b"\n", 0, i) + 1
        return self.source.count(b"\n", 0, i) + 1, len(self.source[line_start:i].decode("utf-8", "replace")) + 1


class UrdfError(ValueError):
    """A file that cannot be read as a URDF, or (the runtime's) one that does not
    describe a robot it can drive: `path`, and `line` and `col` say where when
    known (1-based; 0 when it is the file as a whole)."""

    def __init__(self, message: str, path: Path | str = "", line: int = 0, col: int = 0):
        super().__init__(message)
        self.path, self.line, self.col = str(path), line, col


def read_urdf(path: str | Path) -> Urdf:
    """The links and joints of a URDF, with the parsed file; raises UrdfError
    (located when it can be) for a file that is not one, OSError when it
    cannot be read."""
    source = Path(path).read_bytes()
    try:
        root = ET.fromstring(source)
    except ET.ParseError as exc:
        line, col = exc.position
        raise UrdfError(f"not well-formed XML: {exc}", path, line, col + 1) from exc  # the cause: expat's words

    def named(el, what: str) -> str:
        name = el.get("name")
        if not name:
            raise UrdfError(f"a <{what}> without a name", path)
        return name

    if root.tag != "robot":
        raise UrdfError(f"the root element is <{root.tag}>, not <robot>", path)
    joints = []
    for j in root.findall("joint"):
        name = named(j, "joint")
        ends = [j.find(end) for end in ("parent", "child")]
        if any(e is None or not e.get("link") for e in ends):
            raise UrdfError(f"joint {name} lacks <parent link=...> or <child link=...>", path)
        axis_el = j.find("axis")
        try:
            axis = tuple(float(x) for x in (axis_el.get("xyz", "1 0 0") if axis_el is not None else "1 0 0").split())
        except ValueError:
            axis = ()
        if len(axis) != 3:
            raise UrdfError(f"joint {name}: <axis xyz=...> is not three numbers", path)
        joints.append(Joint(name, j.get("type") or "", ends[0].get("link"), ends[1].get("link"), axis,
                            _upper(j.find("limit"))))
    links = tuple(named(link, "link") for link in root.findall("link"))
    return Urdf(named(root, "robot"), links, tuple(joints),
                _force_torque(root, set(links) | {j.name for j in joints}, path), root, source)


def _force_torque(root, names: set[str], path) -> tuple[str, ...]:
    """Where the URDF's Gazebo extensions declare force-torque sensors (the
    ROS way: `<gazebo reference="J"><sensor type="force_torque">`)."""
    out = []
    for gz in root.findall("gazebo"):
        if not any(sensor.get("type") == "force_torque" for sensor in gz.iter("sensor")):
            continue
        ref = gz.get("reference")
        if ref not in names:
            raise UrdfError(f"a force_torque sensor's <gazebo reference={ref!r}> names no link or joint", path)
        out.append(ref)
    return tuple(out)


def _upper(limit) -> float | None:
    """A joint's finite upper limit, or None (no <limit>, or not a finite number)."""
    try:
        value = float(limit.get("upper")) if limit is not None and limit.get("upper") is not None else None
    except ValueError:
        return None
    return value if value is not None and math.isfinite(value) else None
