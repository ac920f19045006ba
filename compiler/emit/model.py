"""`--emit model`: the object models of the input, as text or JSON.

`recompile MODEL.owl --emit model` prints each object model
(compiler/object_model.py): its identifier, the class it is for, the
recognition model's algorithm, creation time and links, then two tables,
the parts (as a tree: a part under its whole) and the joints, with each one's
size and its pose as written, relative to the frame named in the last
column. When a map in the input (several FILEs are merged) or `--world MAP`
has an instance of the class, a third table per instance gives every part's
and joint's pose in the map. Lengths are metres (four decimals), angles
degrees (one decimal; joint limits of a hinge too), poses x y z then roll
pitch yaw. Columns are aligned; rows follow the parts tree in name order, so
the output is deterministic. `--format json` gives the same as data, poses
as 4x4 row-major matrices, lengths in metres and angles in radians.
"""
from __future__ import annotations

import json
import math

from ..ir import local_name, to_data
from ..object_model import ObjectModel, Part, global_poses, placements
from ..poses import Pose, rpy, translation
from ..world import SemanticMap

SCHEMA = 1


def emit_model(models: tuple[ObjectModel, ...], world: SemanticMap | None, *, format: str = "text") -> str:
    """`--emit model`: the object models, each placed in `world` when it has
    instances of their classes, as text or JSON (`format="json"`)."""
    placed = {m.iri: placements(m, world.objects, world.subclasses) if world else [] for m in models}
    if format == "json":
        data = {"schema": SCHEMA, "map": world.path if world else None,
                "models": [_model_data(m, placed[m.iri]) for m in models]}
        return json.dumps(data, indent=2, ensure_ascii=False) + "\n"
    return "\n".join(_model_text(m, placed[m.iri], world is not None) for m in models)


def _names(iris) -> str:
    return ", ".join(local_name(i) for i in iris) or "-"


def _num(value: float | None, digits: int = 4) -> str:
    if value is None:
        return "-"
    text = f"{value:.{digits}f}"
    return text[1:] if text.startswith("-") and float(text) == 0 else text  # no "-0.000"


def _pose_cells(pose: Pose | None) -> list[str]:
    if pose is None:
        return ["-"] * 6
    return [_num(v) for v in translation(pose)] + [_num(math.degrees(a), 1) for a in rpy(pose)]


def _size(part: Part) -> str:
    return "-" if part.size is None else " x ".join(_num(s) for s in part.size)


def _table(header: list[str], rows: list[list[str]], numeric: set[int]) -> list[str]:
    """Aligned columns: text left, numbers right; two spaces between."""
    widths = [max(len(r[i]) for r in [header, *rows]) for i in range(len(header))]
    out = []
    for row in [header, *rows]:
        cells = [c.rjust(w) if i in numeric else c.ljust(w) for i, (c, w) in enumerate(zip(row, widths))]
        out.append(("  " + "  ".join(cells)).rstrip())
    return out


def _depths(model: ObjectModel) -> dict[str, int]:
    by_iri = {p.iri: p for p in (*model.parts, *model.joints)}
    depth: dict[str, int] = {}
    for iri in by_iri:
        d, node, seen = 0, by_iri[iri], set()
        while getattr(node, "whole", None) in by_iri and node.iri not in seen:
            seen.add(node.iri)
            node, d = by_iri[node.whole], d + 1
        depth[iri] = d
    return depth


_POSE_HEAD = ["x", "y", "z", "roll", "pitch", "yaw"]


def _model_text(model: ObjectModel, instances, has_map: bool) -> str:
    out = [f"object model {model.name}"]
    fields = [("model", f"{local_name(model.iri)} ({_names(model.types)})"), ("for", _names(model.classes)),
              ("algorithm", local_name(model.algorithm) if model.algorithm else "-"),
              ("created", model.created or "-"), ("file", str(model.span) if model.span else "-")]
    out += [f"  {key:<10} {value}" for key, value in fields]
    out.append("links" if model.links else "links: none")
    width = max((len(link.kind) for link in model.links), default=0)
    for link in model.links:
        owner = "" if link.owner == model.iri else f"  ({local_name(link.owner)})"
        out.append(f"  {link.kind:<{width}}  {link.url}{owner}")
    depth = _depths(model)
    rows = [["  " * depth[p.iri] + p.name, _names(p.types), _size(p), *_pose_cells(p.frame and p.frame.pose),
             _relative(p)] for p in model.parts]
    out.append("parts (size: depth x width x height, m; pose as written: x y z in m, roll pitch yaw in degrees)")
    out += _table(["part", "class", "size", *_POSE_HEAD, "relative to"], rows, {3, 4, 5, 6, 7, 8})
    if model.joints:
        out.append("joints (turn radius in m; limits in degrees for a hinge, m for a prismatic joint)")
        rows = [[j.name, j.kind, f"{local_name(j.parent) if j.parent else '-'} -> "
                 f"{local_name(j.child) if j.child else '-'}", _num(j.turn_radius), _limits(j),
                 *_pose_cells(j.frame and j.frame.pose), _relative(j)] for j in model.joints]
        out += _table(["joint", "kind", "connects", "radius", "limits", *_POSE_HEAD, "relative to"], rows,
                      {3, 5, 6, 7, 8, 9, 10})
    else:
        out.append("joints: none")
    for instance in instances:
        size = " x ".join(_num(v) for v in instance.size)
        out.append(f"placed as {instance.name} ({_names(instance.types)}), size {size}, at "
                   + " ".join(_pose_cells(instance.pose))
                   + (": every pose in the map" if model.frames else ": no part has a pose"))
        poses = global_poses(model, instance)
        things = [t for t in (*model.parts, *model.joints) if t.iri in poses]
        if things:
            out += _table(["part", *_POSE_HEAD], [[t.name, *_pose_cells(poses[t.iri])] for t in things],
                          {1, 2, 3, 4, 5, 6})
    if has_map and not instances:
        out.append(f"placed: the map has no instance of {_names(model.classes)} with a pose")
    return "\n".join(out) + "\n"


def _relative(thing) -> str:
    if thing.frame is None:
        return "-"
    return local_name(thing.frame.relative_to) if thing.frame.relative_to else "map"


def _limits(joint) -> str:
    scale = math.degrees if joint.kind == "hinged" else (lambda v: v)
    low, high = (None if v is None else scale(v) for v in joint.limits)
    digits = 1 if joint.kind == "hinged" else 4
    return f"{_num(low, digits)}..{_num(high, digits)}"


def _frame_data(frame) -> dict | None:
    if frame is None:
        return None
    return {"matrix": [list(row) for row in frame.pose], "relative_to": frame.relative_to, "frame": frame.iri}


def _model_data(model: ObjectModel, instances) -> dict:
    return {
        "iri": model.iri, "identifier": model.identifier, "types": list(model.types), "classes": list(model.classes),
        "algorithm": model.algorithm, "created": model.created, "recognition_model": model.recognition_model,
        "span": to_data(model.span),
        "links": [{"kind": link.kind, "url": link.url, "owner": link.owner} for link in model.links],
        "parts": [{"iri": p.iri, "types": list(p.types), "class": p.is_class, "whole": p.whole,
                   "size": list(p.size) if p.size else None, "pose": _frame_data(p.frame),
                   "hinged_to": p.hinged_to} for p in model.parts],
        "joints": [{"iri": j.iri, "kind": j.kind, "types": list(j.types), "parent": j.parent, "child": j.child,
                    "turn_radius": j.turn_radius, "limits": list(j.limits), "pose": _frame_data(j.frame)}
                   for j in model.joints],
        "placements": [{"instance": o.iri, "types": list(o.types), "size": list(o.size),
                        "pose": [list(r) for r in o.pose],
                        "poses": {iri: [list(r) for r in pose] for iri, pose in sorted(global_poses(model, o).items())}}
                       for o in instances],
    }
