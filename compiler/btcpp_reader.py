"""BehaviorTree.CPP v4 XML -> Plan: a tree comes back from Groot2 to run.

`read_plan` reads what emit/btcpp_xml.py writes, and what a user made of it
in Groot2 (nodes moved, ports changed, steps removed or added), into the
Plan every tree emitter reads (compiler/plan.py), so `recompile tree.xml
--run` ticks the same py_trees leaves (emit/bt.py) as the recipe it came
from. The nodes it knows are BT.CPP's builtins the emitter uses (Sequence,
Parallel with all children succeeding, RetryUntilSuccessful and Timeout
around one step, SubTree, the flag `Script`s and `Precondition` waits) and
the primitives by their node ID (`MoveBase`, compiler/primitives.py);
`AbstractAction` stands for a step no primitive performs.

Designators come from the ports: each `;`-separated item is a name, then
optionally `: relation object, ...` facts (`robotPose-grasping1: inReachOf
bottle1`). A name the caller's `names` knows (the objects and classes of the
world the tree will run in) becomes that individual or class; any other
name is a literal. Resources are recomputed from the primitive table.

Everything that does not fit is an error at its line and column (E0405):
malformed XML, another format, unknown node IDs and ports, a wait for a flag
no Script of the same BehaviorTree sets, a SubTree that includes itself.
"""
from __future__ import annotations

import re
import xml.parsers.expat
from dataclasses import dataclass, field
from typing import Mapping

from .diagnostics import Abort, Reporter, Span
from .source import read_source
from .ir import Designator, Recipe, Step
from .namespaces import KNOWROB
from .plan import Block, Clear, Parallel, RecipePlan, Sequence, Signal, StepPlan, Wait, step_block
from .primitives import COMMON_ROLES, DEFAULT, Grounding, Registry, resources_for
from .sniff import root_element

# A name the world knows: (kind "individual" or "class", IRI, its types).
Known = tuple[str, str, tuple[str, ...]]

ABSTRACT = "AbstractAction"
SUPPORTED = ("Sequence", "Parallel", "RetryUntilSuccessful", "Timeout", "SubTree", "Script", "Precondition",
             ABSTRACT)
_FLAG = re.compile(r"\s*([A-Za-z_][A-Za-z0-9_]*)\s*:?=\s*(true|false)\s*")
_IDENT = re.compile(r"[A-Za-z_][A-Za-z0-9_]*")


def is_btcpp_xml(path: str) -> bool:
    """Is the file a BehaviorTree.CPP XML (its root element `<root>`)?"""
    return root_element(path) == "root"


@dataclass
class Element:
    tag: str
    attrs: dict[str, str]
    line: int
    col: int
    children: list["Element"] = field(default_factory=list)


def parse(text: str, path: str, reporter: Reporter) -> Element:
    """XML -> Elements with their positions (ElementTree forgets them)."""
    parser = xml.parsers.expat.ParserCreate()
    stack: list[Element] = []
    top: list[Element] = []

    def start(tag, attrs):
        e = Element(tag, dict(attrs), parser.CurrentLineNumber, parser.CurrentColumnNumber + 1)
        (stack[-1].children if stack else top).append(e)
        stack.append(e)

    parser.StartElementHandler = start
    parser.EndElementHandler = lambda tag: stack.pop()
    try:
        parser.Parse(text, True)
    except xml.parsers.expat.ExpatError as exc:
        reporter.error("E0405", f"not well-formed XML: {xml.parsers.expat.ErrorString(exc.code)}",
                       Span(path, exc.lineno, exc.offset + 1))
        raise Abort() from None
    return top[0]


class _Reader:
    def __init__(self, root: Element, path: str, reporter: Reporter, registry: Registry,
                 names: Mapping[str, Known]):
        self.root, self.path, self.reporter, self.registry, self.names = root, path, reporter, registry, names
        self.trees: dict[str, Element] = {}
        self.models: dict[str, set[str]] = {}

    def error(self, e: Element, message: str) -> None:
        self.reporter.error("E0405", message, Span(self.path, e.line, e.col))

    def fail(self, e: Element, message: str):
        self.error(e, message)
        raise Abort()

    # --- the file ----------------------------------------------------------------

    def main(self) -> str:
        root = self.root
        if root.tag != "root":
            self.fail(root, f"expected <root>, found <{root.tag}>")
        if root.attrs.get("BTCPP_format") != "4":
            self.error(root, 'the root must say BTCPP_format="4"')
        for e in root.children:
            if e.tag == "BehaviorTree":
                tid = e.attrs.get("ID")
                if not tid:
                    self.error(e, "<BehaviorTree> without ID")
                elif tid in self.trees:
                    self.error(e, f"BehaviorTree {tid} is defined twice")
                else:
                    self.trees[tid] = e
                if len(e.children) != 1:
                    self.error(e, f"BehaviorTree {tid} must have exactly one child, not {len(e.children)}")
            elif e.tag == "TreeNodesModel":
                for m in e.children:
                    ports = {p.attrs.get("name", "") for p in m.children if p.tag.endswith("_port")}
                    self.models[m.attrs.get("ID", "")] = ports
            else:
                self.error(e, f"unexpected <{e.tag}> in <root>")
        main = root.attrs.get("main_tree_to_execute")
        if main is None and len(self.trees) != 1:
            self.error(root, "main_tree_to_execute is missing and there is more than one BehaviorTree")
        elif main is not None and main not in self.trees:
            self.error(root, f"main_tree_to_execute names {main}, which is not defined")
        self.reporter.check()
        return main or next(iter(self.trees))

    def recipe(self, tid: str, path: str, stack: tuple[str, ...]) -> RecipePlan:
        """The Plan of BehaviorTree `tid`, as run at `path` ("" for the main tree)."""
        tree = self.trees[tid]
        if tid in stack:
            self.fail(tree, f"BehaviorTree {tid} uses itself through SubTree")
        scope = _Scope(tid, path, (*stack, tid))
        body = self.block(tree.children[0], scope)
        for flag, e in scope.waits.items():
            if flag not in scope.raised:
                self.error(e, f"Precondition waits for {flag}, which no Script of BehaviorTree {tid} sets "
                              f"(it would wait forever)")
            elif flag not in scope.cleared:
                self.error(e, f"flag {flag} is never cleared in BehaviorTree {tid} (BT.CPP needs "
                              f'<Script code="{flag} := false"/> at its start, before the flag is read)')
        self.reporter.check()
        classes = tuple(class_iri(c) for c in tree.attrs.get("action_class", "").split())
        recipe = Recipe(_iri(tid), tid, None, classes, (), tuple(s.step for s in scope.steps), (),
                        span=Span(self.path, tree.line, tree.col))
        return RecipePlan(recipe, body, tuple(scope.steps))

    # --- nodes -------------------------------------------------------------------

    def block(self, e: Element, scope: "_Scope") -> Block:
        a = e.attrs
        if e.tag == "Sequence":
            return Sequence(self.children(e, scope))
        if e.tag == "Parallel":
            if a.get("success_count", "-1") != "-1" or a.get("failure_count", "1") != "1":
                self.error(e, 'only Parallel success_count="-1" failure_count="1" (all must succeed) is supported')
            return Parallel(self.children(e, scope))
        if e.tag == "Script":
            return self.script(e, scope)
        if e.tag == "Precondition":
            return self.wait(e, scope)
        return step_block(self.step(e, scope))

    def children(self, e: Element, scope: "_Scope") -> tuple[Block, ...]:
        if not e.children:
            self.fail(e, f"{e.tag} must have at least one child")
        return tuple(self.block(c, scope) for c in e.children)

    def script(self, e: Element, scope: "_Scope") -> Signal | Clear:
        """`done_a := true; ...` (a step's Signal) or `... := false` (the tree's Clear)."""
        self.no_children(e)
        code = e.attrs.get("code", "")
        parts = [_FLAG.fullmatch(p) for p in code.split(";") if p.strip()]
        if not parts or any(m is None for m in parts) or len({m.group(2) for m in parts}) != 1:  # type: ignore
            self.fail(e, f'Script code="{code}": only scripts that set flags, all true or all false '
                         '("done_b := true"), are supported')
        flags = tuple(m.group(1) for m in parts)  # type: ignore[union-attr]
        value = parts[0].group(2) == "true"  # type: ignore[union-attr]
        (scope.raised if value else scope.cleared).update(flags)
        return Signal(flags) if value else Clear(flags)

    def wait(self, e: Element, scope: "_Scope") -> Wait:
        """`<Precondition if="done_b" else="RUNNING"><AlwaysSuccess/></Precondition>`."""
        flag = e.attrs.get("if", "").strip()
        if _IDENT.fullmatch(flag) is None or e.attrs.get("else") != "RUNNING" \
                or [c.tag for c in e.children] != ["AlwaysSuccess"]:
            self.fail(e, 'only the wait for a flag is supported as a Precondition: '
                         '<Precondition if="done_b" else="RUNNING"><AlwaysSuccess/></Precondition>')
        scope.waits.setdefault(flag, e)
        return Wait(flag)

    def no_children(self, e: Element) -> None:
        if e.children:
            self.fail(e.children[0], f"{e.tag} cannot have children")

    def step(self, e: Element, scope: "_Scope", attempts: int = 1, timeout: float | None = None) -> StepPlan:
        """A step: a primitive, a SubTree or an AbstractAction, maybe inside
        RetryUntilSuccessful and Timeout (in that order, as the emitter nests them)."""
        a = e.attrs
        if e.tag in ("RetryUntilSuccessful", "Timeout"):
            key = "num_attempts" if e.tag == "RetryUntilSuccessful" else "msec"
            if not a.get(key, "").isdigit():
                self.fail(e, f"{e.tag} needs a whole number {key}")
            if len(e.children) != 1:
                self.fail(e, f"{e.tag} must have exactly one child")
            if e.tag == "RetryUntilSuccessful" and (attempts > 1 or timeout is not None):
                self.fail(e, "RetryUntilSuccessful must be outside Timeout, once per step")
            if e.tag == "Timeout" and timeout is not None:
                self.fail(e, "a step has at most one Timeout")
            if e.tag == "RetryUntilSuccessful":
                return self.step(e.children[0], scope, int(a[key]), timeout)
            return self.step(e.children[0], scope, attempts, int(a[key]) / 1000)
        name = a.get("name", "")
        span = Span(self.path, e.line, e.col)
        if e.tag == "SubTree":
            self.no_children(e)
            tid = a.get("ID", "")
            if tid not in self.trees:
                self.fail(e, f"SubTree {tid} is not defined by any <BehaviorTree>")
            name = name or tid
            path = _join(scope.path, name)
            sub = self.recipe(tid, path, scope.stack)
            step = Step(_iri(tid), name, None, sub.recipe.action_classes, (), recipe=sub.recipe, span=span)
            resources = tuple(sorted({r for s in sub.steps for r in s.resources}))
            return scope.add(StepPlan(step, path, Grounding(None), {}, resources, sub, attempts, timeout))
        if e.tag in ("Sequence", "Parallel", "Script", "Precondition") and (attempts > 1 or timeout is not None):
            self.fail(e, "RetryUntilSuccessful and Timeout must hold one step (a primitive or a SubTree)")
        prim = self.registry.by_node_id(e.tag)
        if prim is None and e.tag != ABSTRACT:  # reported, and read on as a step nothing performs
            known = ", ".join(sorted(p.bt_id for p in self.registry.primitives.values()))
            self.error(e, f"unknown node ID {e.tag}: neither a primitive ({known}) nor a node recompile runs "
                          f"({', '.join(SUPPORTED)})")
            step = Step(_iri(e.tag), name or e.tag, None, (), (), span=span)
            return scope.add(StepPlan(step, _join(scope.path, name or e.tag), Grounding(None), {}, ()))
        self.no_children(e)
        if not name:
            self.fail(e, f"{e.tag} needs a name (the step it performs)")
        if prim is None:
            step = Step(_iri(a.get("action_class", name)), name, None, (), (), span=span)
            return scope.add(StepPlan(step, _join(scope.path, name), Grounding(None), {}, ()))
        allowed = set(prim.roles) | set(COMMON_ROLES) | self.models.get(e.tag, set())
        for port in sorted(set(a) - allowed - {"name"}):
            self.error(e, f"unknown port {port} of {e.tag} (its ports: {', '.join(sorted(allowed))})")
        designators = {r: self.designators(r, v) for r, v in sorted(a.items()) if r in allowed}
        missing = [r for r in prim.required if r not in designators]
        if missing:  # as the recipe path warns (plan.py): an edit can drop a port the primitive needs
            self.reporter.warning("W0402", f"step {name} ({prim.name}) has no {' or '.join(missing)} designator",
                                  span, notes=(f"{prim.name} needs {', '.join(prim.required)}; "
                                               "the backend will have to choose",))
        flat = tuple(d for ds in designators.values() for d in ds)
        step = Step(_iri(name), name, None, self.primitive_classes(prim.name), (), flat, span=span)
        return scope.add(StepPlan(step, _join(scope.path, name), Grounding(prim, None, "xml"), designators,
                                  resources_for(prim, flat), attempts=attempts, timeout=timeout))

    def primitive_classes(self, primitive: str) -> tuple[str, ...]:
        """The action class a step of `primitive` is matched as: the first class the
        table grounds unconditionally as it (Grasp: ClosingAGripper), the least a
        step performed by it is; () when the table has none."""
        for cls, rules in self.registry.rules.items():
            if any(r.primitive == primitive and r.condition is None for r in rules):
                return (cls,)
        return ()

    def designators(self, role: str, value: str) -> tuple[Designator, ...]:
        out = []
        for item in value.split(";"):
            text, sep, rest = item.partition(": ")
            text = text.strip()
            facts = []
            for fact in (rest.split(",") if sep else ()):
                rel, _, obj = fact.strip().partition(" ")
                if rel and obj.strip():
                    facts.append((KNOWROB + rel, self.iri(obj.strip())))
            kind, iri, types = self.names.get(text, ("literal", text, ()))
            out.append(Designator(KNOWROB + role, kind, iri, "some" if kind == "class" else "value", types,
                                  tuple(facts)))
        return tuple(out)

    def iri(self, name: str) -> str:
        return self.names[name][1] if name in self.names else name


@dataclass
class _Scope:
    """What one BehaviorTree instance has read so far: its steps, and its flags
    set, cleared and waited for (BT.CPP gives each SubTree its own blackboard)."""

    tid: str
    path: str
    stack: tuple[str, ...]
    steps: list[StepPlan] = field(default_factory=list)
    raised: set[str] = field(default_factory=set)
    cleared: set[str] = field(default_factory=set)
    waits: dict[str, Element] = field(default_factory=dict)

    def add(self, sp: StepPlan) -> StepPlan:
        self.steps.append(sp)
        return sp


def class_iri(token: str) -> str:
    """The IRI of an `action_class` token of the XML (emit/btcpp_xml.py
    `class_token`): an IRI as written, a bare name a KnowRob class."""
    return token if ":" in token else KNOWROB + token


def _iri(name: str) -> str:
    return "urn:recompile:btcpp#" + name


def _join(prefix: str, name: str) -> str:
    return f"{prefix}/{name}" if prefix else name


def read_plan(text: str, path: str, reporter: Reporter, registry: Registry | None = None,
              names: Mapping[str, Known] | None = None) -> RecipePlan:
    """The Plan of a BT.CPP v4 XML text (its main tree). Reports problems at
    their line and column and raises Abort."""
    reporter.remember_source(path, text)
    reader = _Reader(parse(text, path, reporter), path, reporter, registry or DEFAULT, names or {})
    return reader.recipe(reader.main(), "", ())


def read_plan_file(path: str, reporter: Reporter, registry: Registry | None = None,
                   names: Mapping[str, Known] | None = None, data: bytes | None = None) -> RecipePlan:
    """`read_plan` of a file (read as every input is: frontend/rdf.py's read_source),
    or of its bytes `data` when they are in hand (standard input; `path` names it)."""

    text = read_source(path, reporter, data).decode("utf-8", errors="replace")
    return read_plan(text, path, reporter, registry, names)
