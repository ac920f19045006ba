"""Behaviour trees as BehaviorTree.CPP v4 XML, and back.

`emit_xml` writes what Groot2 loads: `<root BTCPP_format="4"
main_tree_to_execute="Recipe">`, one `<BehaviorTree ID>` per recipe (its
local name) used through `<SubTree ID>`, `name=` the step's local name on
every node of a step, primitives as action nodes whose ports carry the
designators (local names; several joined by `;`), `<WaitFor steps="A;B"/>`
for synchronisation, and a `<TreeNodesModel>` declaring every non-builtin
node with its ports. `Timeout msec` counts simulated time here.

`load_xml` reads such a file back into a runnable py_trees tree (after
`check_xml`, which reports structural problems with their line and column).
Designators come back as literals (their local names), resources are
recomputed from the primitive table.
"""
from __future__ import annotations

import xml.parsers.expat
from dataclasses import dataclass, field
from xml.sax.saxutils import quoteattr

import py_trees
from py_trees.common import ParallelPolicy

from ..diagnostics import Abort, Reporter, Span, remember_source
from ..ir import Designator, local_name
from ..primitives import COMMON_ROLES, DEFAULT, Registry, resources_for

BUILTIN = {"Sequence", "Parallel", "RetryUntilSuccessful", "Timeout", "SubTree"}
CUSTOM_PORTS = {"WaitFor": ("steps",), "AbstractAction": ("action_class",)}


# --- writing ------------------------------------------------------------------


class _Writer:
    def __init__(self, registry: Registry):
        from recompile.runtime import leaves

        self.leaves = leaves
        self.registry = registry
        self.trees: dict[str, list[str]] = {}  # ID -> lines, in order of first use
        self.ids: dict[str, str] = {}  # recipe IRI -> BehaviorTree ID
        self.models: dict[str, set[str]] = {}

    def tree_id(self, root) -> str:
        name = getattr(root, "recipe_name", root.name)
        iri = getattr(root, "recipe_iri", name)
        taken = set(self.ids.values())
        key = iri
        if key in self.ids:
            return self.ids[key]
        candidate, k = name, 1
        while candidate in taken:
            k += 1
            candidate = f"{name}_{k}"
        self.ids[key] = candidate
        return candidate

    def define(self, root) -> str:
        tid = self.tree_id(root)
        if tid not in self.trees:
            self.trees[tid] = []  # reserve before recursing: sub-recipes come after
            lines: list[str] = []
            self.node(root, 2, lines, name=getattr(root, "recipe_name", root.name))
            self.trees[tid] = lines
        return tid

    def node(self, node, depth: int, out: list[str], name: str | None = None) -> None:
        pad = "  " * depth
        leaves = self.leaves
        name = node.name if name is None else name
        attrs: list[tuple[str, str]] = []
        if isinstance(node, leaves.PrimitiveAction):
            tag = node.primitive
            attrs = [("name", name)] + [(r, ";".join(_port(d) for d in ds)) for r, ds in node.defaults.items()]
            self.models.setdefault(tag, set()).update(node.defaults)
        elif isinstance(node, leaves.WaitFor):
            tag, attrs = "WaitFor", [("steps", ";".join(node.steps))]
            self.models.setdefault(tag, set()).add("steps")
        elif isinstance(node, leaves.AbstractAction):
            tag, attrs = "AbstractAction", [("name", name), ("action_class", local_name(node.action_class))]
            self.models.setdefault(tag, set()).add("action_class")
        elif isinstance(node, leaves.SimTimeout):
            tag, attrs = "Timeout", [("name", name), ("msec", str(round(node.seconds * 1000)))]
        elif isinstance(node, py_trees.decorators.Retry):
            tag, attrs = "RetryUntilSuccessful", [("name", name), ("num_attempts", str(node.num_failures))]
        elif getattr(node, "recipe_name", None) is not None and depth > 2:
            tid = self.define(node)
            out.append(f"{pad}<SubTree ID={quoteattr(tid)} name={quoteattr(name)}/>")
            return
        elif isinstance(node, py_trees.composites.Parallel):
            tag = "Parallel"
            attrs = [("failure_count", "1"), ("success_count", "-1")]
            if name != "Parallel":
                attrs.insert(0, ("name", name))
        elif isinstance(node, py_trees.composites.Sequence):
            tag = "Sequence"
            attrs = [("name", name)] if name != "Sequence" else []
        else:
            raise TypeError(f"cannot write {type(node).__name__} {node.name!r} as BT.CPP XML")
        text = "".join(f" {k}={quoteattr(v)}" for k, v in attrs)
        if not node.children:
            out.append(f"{pad}<{tag}{text}/>")
            return
        out.append(f"{pad}<{tag}{text}>")
        for child in node.children:
            self.node(child, depth + 1, out)
        out.append(f"{pad}</{tag}>")


def _port(d: Designator) -> str:
    return local_name(d.value) if d.kind in ("individual", "class") else d.value


def tree_xml(root, registry: Registry | None = None) -> str:
    """The BT.CPP v4 XML of the tree rooted at `root` (a recipe's composite)."""
    w = _Writer(registry or DEFAULT)
    main = w.define(root)
    out = ['<?xml version="1.0" encoding="UTF-8"?>',
           f'<root BTCPP_format="4" main_tree_to_execute={quoteattr(main)}>']
    for tid, lines in w.trees.items():
        out.append(f"  <BehaviorTree ID={quoteattr(tid)}>")
        out.extend(lines)
        out.append("  </BehaviorTree>")
    out.append("  <TreeNodesModel>")
    for tag in sorted(w.models):
        ports = set(w.models[tag])
        prim = w.registry.primitives.get(tag)
        if prim is not None:
            ports.update(prim.roles)
            ports.update(COMMON_ROLES)
            doc = f" description={quoteattr(prim.doc)}"
        else:
            doc = ""
        out.append(f"    <Action ID={quoteattr(tag)}{doc}>")
        for port in sorted(ports):
            out.append(f"      <input_port name={quoteattr(port)}/>")
        out.append("    </Action>")
    out.append("  </TreeNodesModel>")
    out.append("</root>")
    return "\n".join(out) + "\n"


def emit_xml(session) -> str:
    """`--emit xml`."""
    return tree_xml(session.tree.root)


# --- reading ------------------------------------------------------------------


@dataclass
class Element:
    tag: str
    attrs: dict[str, str]
    line: int
    col: int
    children: list["Element"] = field(default_factory=list)


def parse(text: str, path: str, reporter: Reporter) -> Element:
    """XML -> Elements with positions (ElementTree forgets them)."""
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


class _Loader:
    def __init__(self, root: Element, path: str, reporter: Reporter, registry: Registry):
        from recompile.runtime import leaves

        self.leaves, self.path, self.reporter, self.registry = leaves, path, reporter, registry
        self.root = root
        self.trees: dict[str, Element] = {}
        self.models: dict[str, set[str]] = {}

    def error(self, e: Element, message: str) -> None:
        self.reporter.error("E0405", message, Span(self.path, e.line, e.col))

    def check(self) -> None:
        root = self.root
        if root.tag != "root":
            self.error(root, f"expected <root>, found <{root.tag}>")
            return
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
        for tree in self.trees.values():
            for c in tree.children:
                self.check_node(c)

    def check_node(self, e: Element) -> None:
        a = e.attrs
        if e.tag == "SubTree":
            if a.get("ID") not in self.trees:
                self.error(e, f"SubTree {a.get('ID')} is not defined by any <BehaviorTree>")
        elif e.tag == "Parallel":
            if a.get("success_count", "-1") != "-1" or a.get("failure_count", "1") != "1":
                self.error(e, 'only Parallel success_count="-1" failure_count="1" (all must succeed) is supported')
        elif e.tag in ("RetryUntilSuccessful", "Timeout"):
            key = "num_attempts" if e.tag == "RetryUntilSuccessful" else "msec"
            if not a.get(key, "").isdigit():
                self.error(e, f"{e.tag} needs a whole number {key}")
            if len(e.children) != 1:
                self.error(e, f"{e.tag} must have exactly one child")
        elif e.tag not in BUILTIN:
            if e.tag not in self.models:
                self.error(e, f"node {e.tag} is not declared in <TreeNodesModel>")
            else:
                for k in sorted(a):
                    if k != "name" and k not in self.models[e.tag]:
                        self.error(e, f"port {k} of {e.tag} is not declared in <TreeNodesModel>")
            if e.tag not in CUSTOM_PORTS and e.tag not in self.registry.primitives:
                self.error(e, f"{e.tag} is not a primitive this runtime can perform")
            if e.tag != "WaitFor" and not a.get("name"):
                self.error(e, f"{e.tag} needs a name (the step it performs)")
        for c in e.children:
            self.check_node(c)

    def subtree(self, tid: str, name: str, prefix: str, stack: tuple[str, ...]):
        tree = self.trees[tid]
        if tid in stack:
            self.error(tree, f"BehaviorTree {tid} uses itself through SubTree")
            raise Abort()
        scope: dict[str, py_trees.behaviour.Behaviour] = {}
        waits: list = []
        root = self.node(tree.children[0], prefix, (*stack, tid), scope, waits, name=name)
        root.recipe_name = tid  # type: ignore[attr-defined]
        for w in waits:
            missing = [s for s in w.steps if s not in scope]
            if missing:
                self.error(w.element, f"WaitFor names {missing[0]}, which is no step of BehaviorTree {tid}")
                raise Abort()
            w.watch([scope[s] for s in w.steps])
        return root

    def node(self, e: Element, prefix: str, stack, scope, waits, name: str | None = None):
        leaves, a = self.leaves, e.attrs
        name = name or a.get("name") or e.tag
        kids = lambda p: [self.node(c, p, stack, scope, waits) for c in e.children]  # noqa: E731
        if e.tag == "SubTree":
            path = f"{prefix}/{name}" if prefix else name
            node = self.subtree(a["ID"], name, path, stack)
            node.path = path
        elif e.tag == "Sequence":
            node = py_trees.composites.Sequence(name, memory=True, children=kids(prefix))
        elif e.tag == "Parallel":
            node = py_trees.composites.Parallel(name, policy=ParallelPolicy.SuccessOnAll(), children=kids(prefix))
        elif e.tag == "RetryUntilSuccessful":
            node = py_trees.decorators.Retry(name, kids(prefix)[0], int(a["num_attempts"]))
        elif e.tag == "Timeout":
            node = leaves.SimTimeout(name, kids(prefix)[0], int(a["msec"]) / 1000)
        elif e.tag == "WaitFor":
            node = leaves.WaitFor(tuple(s for s in a.get("steps", "").split(";") if s))
            node.element = e
            waits.append(node)
            return node
        elif e.tag == "AbstractAction":
            node = leaves.AbstractAction(name, a.get("action_class", ""), (), _join(prefix, name))
        else:
            prim = self.registry.primitives[e.tag]
            designators = {r: tuple(Designator(r, "literal", v) for v in value.split(";"))
                           for r, value in sorted(a.items()) if r != "name"}
            flat = tuple(d for ds in designators.values() for d in ds)
            node = leaves.PrimitiveAction(name, e.tag, designators, resources_for(prim, flat), _join(prefix, name))
        scope.setdefault(name, node)  # the outermost node named after a step stands for it
        return node


def _join(prefix: str, name: str) -> str:
    return f"{prefix}/{name}" if prefix else name


def check_xml(text: str, path: str = "<xml>", reporter: Reporter | None = None) -> Reporter:
    """Validate BT.CPP v4 structure: format, trees, SubTree IDs, declared ports."""
    reporter = reporter if reporter is not None else Reporter()
    remember_source(path, text)
    try:
        _Loader(parse(text, path, reporter), path, reporter, DEFAULT).check()
    except Abort:
        pass
    return reporter


def load_xml(text: str, path: str = "<xml>", reporter: Reporter | None = None,
             registry: Registry | None = None) -> py_trees.trees.BehaviourTree:
    """A runnable py_trees tree from BT.CPP XML that `emit_xml` wrote (or any
    XML using the same nodes). Reports problems and raises Abort."""
    reporter = reporter if reporter is not None else Reporter()
    remember_source(path, text)
    loader = _Loader(parse(text, path, reporter), path, reporter, registry or DEFAULT)
    loader.check()
    reporter.check()
    main = loader.root.attrs.get("main_tree_to_execute") or next(iter(loader.trees))
    root = loader.subtree(main, main, "", ())
    tree = py_trees.trees.BehaviourTree(root)
    tree.plan = None  # type: ignore[attr-defined]
    return tree


