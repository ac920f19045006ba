"""`--emit cpl`: the recipe in the CRAM Plan Language, as the RoboEarth paper
listed it, so users can compare with the original system.

The top recipe becomes `def-top-level-plan`, each sub-recipe a
`def-goal (achieve (...))` that its step `achieve`s. Designators are bound by
`with-designators` (sequential, like `let*`): object designators first, then
location designators (built from the individual's facts, e.g.
`(in-reach-of ,bottle-1)`), then one action designator per primitive step,
which the plan `perform`s. A step whose primitive takes the robot somewhere
(its declaration's CPL form, compiler/primitives.py: `move_base`) and the
steps after it in the same sequence become `(at-location (loc) ...)`, CRAM's
way of saying "be there, then do this". Sequences are `seq`, parallel blocks
`par`, blocks that are not series-parallel `partial-order` over tagged
steps; the tree's Retry and Timeout are left out. Everything is
written from the Plan (compiler/plan.py), as the trees are, so CPL and
tree agree.
"""
from __future__ import annotations

import re
from typing import assert_never

from ..ir import Designator, local_name
from ..plan import (Block, Chains, Clear, Parallel, Perform, RecipePlan, Retry, Sequence, Signal, StepPlan, Timeout,
                    Wait, step_of)

LOCATION_ROLES = ("toLocation", "fromLocation")
LOCATION_TYPES = re.compile(r"Point2D|Point3D|Location|Pose|Place", re.IGNORECASE)


def kebab(name: str) -> str:
    """`robotPose-grasping1` -> `robot-pose-grasping-1` (Lisp symbol style)."""
    s = re.sub(r"(?<=[a-z0-9])(?=[A-Z])|(?<=[A-Za-z])(?=[0-9])|(?<=[A-Z])(?=[A-Z][a-z])", "-", name)
    s = re.sub(r"[^A-Za-z0-9-]+", "-", s).strip("-").lower()
    return re.sub(r"-+", "-", s) or "thing"


def _lisp_string(text: str) -> str:
    return '"' + text.replace("\\", "\\\\").replace('"', '\\"') + '"'


def _is_location(d: Designator) -> bool:
    return any(LOCATION_TYPES.search(local_name(t)) for t in d.types)


class _Designators:
    """The designators of one recipe, named once each, in binding order."""

    def __init__(self, taken: set[str]):
        self.names: dict[tuple[str, str], str] = {}  # (kind, value) -> variable
        self.forms: dict[str, list[tuple[str, str]]] = {"object": [], "location": [], "action": []}
        self.taken = taken

    def fresh(self, base: str) -> str:
        name, k = base, 1
        while name in self.taken:
            k += 1
            name = f"{base}-{k}"
        self.taken.add(name)
        return name

    def value(self, d: Designator) -> str:
        """The Lisp form a designator is passed as: `,variable` or a literal."""
        if d.kind == "literal":
            return d.value if re.fullmatch(r"-?[0-9.]+", d.value) else _lisp_string(d.value)
        is_location = local_name(d.role) in LOCATION_ROLES or _is_location(d)
        return "," + (self.location(d) if is_location else self.object(d))

    def individual(self, iri: str) -> str:
        key = ("object", iri)
        if key not in self.names:
            var = self.names[key] = self.fresh(kebab(local_name(iri)))
            self.forms["object"].append((var, f"(object '((name {kebab(local_name(iri))})))"))
        return self.names[key]

    def object(self, d: Designator) -> str:
        key = ("object", d.value)
        if key in self.names:
            return self.names[key]
        if d.kind == "expression":
            props = f"(description {_lisp_string(d.value)})"
        else:
            types = [t for t in d.types if t != d.value] if d.kind == "individual" else [d.value]
            props = "".join(f" (type {kebab(local_name(t))})" for t in types)
            if d.kind == "individual":
                props = f"(name {kebab(local_name(d.value))})" + props
            props = props.strip()
        var = self.names[key] = self.fresh(kebab(local_name(d.value)) if d.kind != "expression" else "object")
        self.forms["object"].append((var, f"(object '({props}))"))
        return var

    def location(self, d: Designator) -> str:
        key = ("location", d.value)
        if key in self.names:
            return self.names[key]
        props = []
        for prop, target in d.facts:
            ref = f",{self.individual(target)}" if "#" in target or "/" in target else _lisp_string(target)
            props.append(f"({kebab(local_name(prop))} {ref})")
        if not props:
            props.append(f"(name {kebab(local_name(d.value))})")
        var = self.names[key] = self.fresh(kebab(local_name(d.value)))
        quote = "`" if any("," in p for p in props) else "'"
        self.forms["location"].append((var, f"(location {quote}({' '.join(props)}))"))
        return var

    def action(self, sp: StepPlan) -> str:
        key = ("action", sp.path)
        if key not in self.names:
            prim = sp.grounding.primitive.name if sp.grounding.primitive else "abstract"
            props = [f"(to {kebab(prim)})"]
            for role, ds in sp.designators.items():
                for d in ds:
                    props.append(f"({kebab(role)} {self.value(d)})")
            var = self.names[key] = self.fresh(kebab(sp.name))
            quote = "`" if any("," in p for p in props) else "'"
            self.forms["action"].append((var, f"(action {quote}({' '.join(props)}))"))
        return self.names[key]

    def bindings(self, indent: str) -> list[str]:
        rows = [(v, f) for k in ("object", "location", "action") for v, f in self.forms[k]]
        out = []
        for i, (var, form) in enumerate(rows):
            open_, close = ("((" if i == 0 else " ("), (")" if i < len(rows) - 1 else "))")
            out.append(f"{indent}{open_}{var} {form}{close}")
        return out


class _Writer:
    def __init__(self):
        self.goals: list[RecipePlan] = []
        self.seen: set[str] = set()

    def recipe(self, plan: RecipePlan, head: str) -> list[str]:
        desig = _Designators(set())
        for sp in plan.steps:  # objects first, with their types, before locations refer to them
            for role, ds in sp.designators.items():
                for d in ds:
                    if d.kind != "literal" and role not in LOCATION_ROLES and not _is_location(d):
                        desig.object(d)
        body = self.forms(plan.body, desig, "    ")
        lines = [head]
        binds = desig.bindings("      ")
        if binds:
            lines.append("  (with-designators")
            lines.extend(binds)
            lines.extend(body)
            lines[-1] += ")"
        else:
            lines.extend(line[2:] for line in body)
        lines[-1] += ")"
        return lines

    def forms(self, block: Block, desig: _Designators, indent: str) -> list[str]:
        match block:
            case Wait() | Signal() | Clear():  # a tree's synchronisation: with-tags states the order
                return []
            case Perform(step=sp):
                return [*_comment(sp, indent), indent + self.step(sp, desig)]
            case Retry(child=child) | Timeout(child=child):  # the CPL is written without the tree's decorators
                return self.forms(child, desig, indent)
            case Sequence(children=children):
                return self.sequence(list(children), desig, indent)
            case Parallel(children=children):
                return self.block("par", children, desig, indent)
            case Chains():
                return self.chains(block, desig, indent)
            case _:
                assert_never(block)

    def chains(self, block: Chains, desig: _Designators, indent: str) -> list[str]:
        """Every step tagged, then the covering pairs stated."""
        steps = [sp for chain in block.children for c in chain.children if (sp := step_of(c)) is not None]
        lines = [f"{indent}(with-tags", f"{indent}  (partial-order"]
        for i, sp in enumerate(steps):
            lines.extend(_comment(sp, indent + "       "))
            open_ = "      (" if i == 0 else "       "
            close = ")" if i == len(steps) - 1 else ""
            lines.append(f"{indent}{open_}(:tag {kebab(sp.name)} {self.step(sp, desig)}){close}")
        for a, b in block.orders:
            lines.append(f"{indent}    (:order {kebab(a)} {kebab(b)})")
        lines[-1] += "))"
        return lines

    def block(self, head: str, children, desig, indent: str) -> list[str]:
        lines = [f"{indent}({head}"]
        for c in children:
            if isinstance(c, Sequence) and len(c.children) > 1:  # a branch of a par runs its steps in order
                lines.append(f"{indent}  (seq")
                lines.extend(self.sequence(list(c.children), desig, indent + "    "))
                lines[-1] += ")"
            else:
                lines.extend(self.forms(c, desig, indent + "  "))
        lines[-1] += ")"
        return lines

    def sequence(self, children: list[Block], desig, indent: str) -> list[str]:
        """Steps in order; from each step that takes the robot somewhere (its
        primitive's CPL form says `at_location`) on, the rest is `at-location`."""
        lines: list[str] = []
        for i, c in enumerate(children):
            role = _location_role(c)
            sp = step_of(c)
            if sp is not None and role and role in sp.designators and i + 1 < len(children):
                loc = desig.value(sp.designators[role][0]).lstrip(",")
                rest = children[i + 1:]
                j = next((k for k, r in enumerate(rest) if _location_role(r)), len(rest))
                lines.append(f"{indent}(at-location ({loc})")
                lines.extend(self.sequence(rest[:j], desig, indent + "  "))
                lines[-1] += ")"
                if j < len(rest):
                    lines.extend(self.sequence(rest[j:], desig, indent))
                break
            lines.extend(self.forms(c, desig, indent))
        return lines

    def step(self, sp: StepPlan, desig: _Designators) -> str:
        if sp.recipe is not None:
            if sp.recipe.recipe.iri not in self.seen:
                self.seen.add(sp.recipe.recipe.iri)
                self.goals.append(sp.recipe)
            # The goal binds the sub-recipe's designators itself (see def-goal).
            return f"(achieve '({kebab(sp.recipe.name)}))"
        return f"(perform {desig.action(sp)})"


def _comment(sp: StepPlan, indent: str) -> list[str]:
    """A line that flags an abstract step (comments never end a line we append to)."""
    if sp.recipe is None and sp.grounding.primitive is None:
        return [f"{indent}; abstract: no primitive performs {sp.name}"]
    return []


def _location_role(block: Block) -> str:
    """The role of the location a block's step takes the robot to (its
    primitive's `cpl.at_location`: move_base's toLocation), or ""."""
    sp = step_of(block)
    prim = sp.grounding.primitive if sp is not None else None
    return prim.cpl.at_location if prim is not None else ""


def plan_cpl(plan: RecipePlan) -> str:
    """The CPL text of a compiled recipe plan."""
    w = _Writer()
    out = [f";;; {plan.name}: the CRAM Plan Language form of the recipe, written by recompile.",
           ";;; Sub-recipes are goals the plan achieves; primitives are actions it performs.", ""]
    out.extend(w.recipe(plan, f"(def-top-level-plan {kebab(plan.name)} ()"))
    done = 0
    while done < len(w.goals):  # sub-recipes found while writing are written after
        goal = w.goals[done]
        done += 1
        out.append("")
        out.extend(w.recipe(goal, f"(def-goal (achieve ({kebab(goal.name)}))"))
    return "\n".join(out) + "\n"


def emit_cpl(plan: RecipePlan) -> str:
    """`--emit cpl`."""
    return plan_cpl(plan)
