"""`--emit robot` and `--emit requirements`: self-models and requirement trees.

`recompile ROBOT.owl --emit robot` prints the robot, its number of
components (`N components`), its component types, its compositions and its
capabilities (asserted, and available by mod_srdl's rules). With a recipe
and `--robot ROBOT.owl`, `--emit robot` prints that robot.

`recompile RECIPE --emit requirements [--robot ROBOT.owl]` prints every
step's requirements closed over their dependencies and, with a robot, the
match: each requirement's status and how it is met, or why not. Both are
text, or JSON with `--format json`; output is sorted and deterministic.
"""
from __future__ import annotations

import json
from collections import Counter

from ..ir import local_name, to_data
from ..srdl.feasibility import Requirements
from ..srdl.match import Verdict, available_capabilities, describe, labels
from ..srdl.model import SelfModel
from ..srdl.requirements import dependencies, dependency_kind

SCHEMA = 1


def robot_data(model: SelfModel) -> dict:
    knowledge = model.knowledge
    types = Counter(t for c in model.components for t in c.types)
    caps = available_capabilities(model, knowledge) if knowledge is not None else ()
    asserted = sorted({(model.iri, c) for c in model.capabilities} |
                      {pair for t in model.types for pair in (knowledge.capabilities_of_class(t) if knowledge else ())})
    return {
        "iri": model.iri,
        "name": model.name,
        "path": model.path,
        "types": list(model.types),
        "components": len(model.components),
        "component_types": [{"class": t, "count": n} for t, n in sorted(types.items(), key=lambda x: (-x[1], x[0]))],
        "compositions": [{"iri": c.iri, "types": list(c.types), "base": list(c.base), "ends": list(c.ends),
                          "members": len(c.members)} for c in model.compositions],
        "parts": list(model.parts),
        "capabilities": {
            "asserted": [{"by": who, "capability": cap} for who, cap in asserted],
            "available": [{"capability": c, "how": how} for c, how in caps],
        },
        "component_list": [{"iri": c.iri, "types": list(c.types), "parts": list(c.parts),
                            "urdf_name": c.urdf_name, "models_for": list(c.models_for)} for c in model.components],
    }


def emit_robot(model: SelfModel, *, format: str = "text") -> str:
    """`--emit robot`: the self-model as text, or JSON with `format="json"`."""
    data = robot_data(model)
    if format == "json":
        return json.dumps({"schema": SCHEMA, "robot": data}, indent=2, sort_keys=False, ensure_ascii=False) + "\n"
    out = [f"robot {model.name}" + (f" ({', '.join(local_name(t) for t in model.types)})" if model.types else ""),
           f"  iri: {model.iri}"]
    if model.path:
        out.append(f"  file: {model.path}")
    out.append(f"{data['components']} components")
    out.append("component types:")
    out.extend(f"  {t['count']:4d} {local_name(t['class'])}" for t in data["component_types"])
    if model.compositions:
        out.append("compositions:")
        for c in model.compositions:
            kinds = ", ".join(local_name(t) for t in c.types)
            out.append(f"  {local_name(c.iri)} ({kinds}): base {', '.join(local_name(b) for b in c.base) or '-'}, "
                       f"{len(c.ends)} end link{'s' if len(c.ends) != 1 else ''}, {len(c.members)} components")
    out.append("capabilities asserted:")
    for a in data["capabilities"]["asserted"] or [None]:
        out.append("  (none)" if a is None else f"  {local_name(a['capability'])}  (by {local_name(a['by'])})")
    out.append("capabilities available:")
    for a in data["capabilities"]["available"] or [None]:
        out.append("  (none)" if a is None else f"  {local_name(a['capability'])}: {a['how']}")
    return "\n".join(out) + "\n"


def emit_requirements(requirements: Requirements, *, format: str = "text") -> str:
    """`--emit requirements`: every step's requirements and, with a robot, how
    each is met or why not, as text or JSON (`format="json"`). Devices and
    body parts the robot lacks (srdl/body.py) are missing too."""
    tree, match, knowledge, body = requirements.tree, requirements.match, requirements.knowledge, \
        requirements.missing_body
    if format == "json":
        return json.dumps(_requirements_data(tree, match, body), indent=2, ensure_ascii=False) + "\n"
    out = []
    if match is None:
        out.append(f"requirements of {tree.name}")
    else:
        gaps = match.missing() + body
        verdict = "feasible" if match.feasible and not body else f"infeasible, {len(gaps)} missing"
        out.append(f"requirements of {tree.name} on robot {local_name(match.robot)}: {verdict}")
    results = {(r.entry.iri, r.need.key()): r.verdict for r in match.results} if match else {}
    for entry in tree.entries:
        where = f"  {entry.span}" if entry.span else ""
        title = " > ".join(entry.path + (entry.name,)) if not entry.is_recipe else f"{entry.name} (recipe)"
        out.append(f"{title}{where}")
        if not entry.needs:
            out.append("  (no requirements)")
        for need in entry.needs:
            v = results.get((entry.iri, need.key()))
            head = _need_text(need)
            if v is None:
                out.append(f"  {head}")
                _closure(need.kind, need.target, knowledge, out, "    ", set())
            else:
                out.append(f"  [{_mark(v)}] {head}: {v.how}")
                _verdicts(v, out, "      ")
    if match is not None:
        missing = match.missing() + body
        out.append("missing: " + (", ".join(missing) if missing else "nothing"))
        acquired = match.acquired()
        if acquired:
            out.append("to be given: " + ", ".join(f"{local_name(v.provider)} ({v.label()})" for v in acquired))
    return "\n".join(out) + "\n"


def _mark(v: Verdict) -> str:
    return {"available": "ok", "acquired": "given", "missing": "MISSING", "waived": "not needed"}[v.status]


def _need_text(need) -> str:
    origin = f" (from {local_name(need.origin)})" if need.origin else ""
    if need.kind == "recognition":
        return f"recognition model for {describe(need.target)} ({local_name(need.subject or '')})"
    if need.kind == "map":
        return f"environment map {describe(need.target)} of {local_name(need.subject or '')}"
    if need.kind == "door":
        return f"capability {describe(need.target)} to open {local_name(need.subject or '')}{origin}"
    return f"{need.kind} {describe(need.target)}{origin}"


def _verdicts(v: Verdict, out: list[str], indent: str) -> None:
    for a in v.alternatives:
        state = "chosen" if a.chosen else ("rejected: needs " + ", ".join(a.missing) if a.missing else "rejected")
        out.append(f"{indent}offer {local_name(a.iri)} ({', '.join(local_name(t) for t in a.classes)}): {state}")
    for d, label in zip(v.deps, labels(v.deps)):
        out.append(f"{indent}[{_mark(d)}] {d.kind} {label}: {d.how}")
        _verdicts(d, out, indent + "    ")


def _closure(kind, target, knowledge, out, indent, seen) -> None:
    for d in dependencies(kind, target, knowledge):
        k = dependency_kind(d, knowledge)
        key = (k, repr(d.target))
        cycle = " (circular)" if key in seen else ""
        out.append(f"{indent}{k} {describe(d.target)} (from {local_name(d.origin)}){cycle}")
        if not cycle:
            for t in d.target.named_classes():
                _closure(k, type(target).named(t), knowledge, out, indent + "  ", seen | {key})


def _requirements_data(tree, match, body: tuple[str, ...] = ()) -> dict:
    results = {(r.entry.iri, r.need.key()): r.verdict for r in match.results} if match else {}
    entries = []
    for e in tree.entries:
        needs = []
        for n in e.needs:
            item = {"kind": n.kind, "target": describe(n.target), "classes": list(n.target.named_classes()),
                    "origin": n.origin, "property": n.property, "subject": n.subject, "span": to_data(n.span)}
            if n.about:  # a door need: the door and what it is part of, with their classes
                item["about"] = [{"iri": iri, "classes": list(classes)} for iri, classes in n.about]
            v = results.get((e.iri, n.key()))
            if v is not None:
                item["match"] = _verdict_data(v)
            needs.append(item)
        entries.append({"iri": e.iri, "name": e.name, "path": list(e.path), "recipe": e.is_recipe,
                        "span": to_data(e.span), "needs": needs})
    data = {"schema": SCHEMA, "recipe": tree.recipe, "entries": entries}
    if match is not None:
        data["robot"] = match.robot
        data["feasible"] = match.feasible and not body
        data["missing"] = list(match.missing() + body)
        data["infeasible_steps"] = list(match.infeasible_steps())
        data["acquired"] = [{"provider": v.provider, "for": v.label()} for v in match.acquired()]
    return data


def _verdict_data(v: Verdict) -> dict:
    return {"kind": v.kind, "target": describe(v.target), "status": v.status, "how": v.how, "provider": v.provider,
            "alternatives": [{"iri": a.iri, "classes": list(a.classes), "chosen": a.chosen, "missing": list(a.missing)}
                             for a in v.alternatives],
            "specialisations": list(v.specialisations), "deps": [_verdict_data(d) for d in v.deps]}
