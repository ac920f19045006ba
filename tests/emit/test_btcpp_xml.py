"""BehaviorTree.CPP v4 XML (compiler/emit/btcpp_xml.py): structure, round
trip, determinism.

The round trip uses a loader kept here, since only the tests read XML back:
`load_xml` makes a runnable py_trees tree of an XML file (after `check_xml`,
which reports structural problems with their line and column); designators
come back as literals (their local names), resources are recomputed from
the primitive table.
"""
from __future__ import annotations

import io
import os
import subprocess
import sys
import xml.etree.ElementTree as ET
import xml.parsers.expat
from dataclasses import dataclass, field

import py_trees
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from py_trees.common import ParallelPolicy

from recompile.compiler.diagnostics import Abort, Reporter, Span, remember_source
from recompile.compiler.emit import leaves
from recompile.compiler.emit.bt import tree_of
from recompile.compiler.emit.btcpp_xml import tree_xml
from recompile.compiler.ir import Designator
from recompile.compiler.primitives import DEFAULT, Registry, resources_for
from recompile.runtime.dryrun import DryRunBackend
from recompile.runtime.run import run_tree
from support import (BUNDLED, ROOT, bundled_output, check_golden, compile_, des, partial_orders, plan_, recipe,
                     serve_a_drink, step)

BUILTIN = {"Sequence", "Parallel", "RetryUntilSuccessful", "Timeout", "SubTree"}
CUSTOM_PORTS = {"WaitFor": ("steps",), "AbstractAction": ("action_class",)}


# --- the loader -------------------------------------------------------------------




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
        elif e.tag == "Sequence":
            node = py_trees.composites.Sequence(name, memory=True, children=kids(prefix))
        elif e.tag == "Parallel":
            node = py_trees.composites.Parallel(name, policy=ParallelPolicy.SuccessOnAll(), children=kids(prefix))
        elif e.tag == "RetryUntilSuccessful":
            node = py_trees.decorators.Retry(name, kids(prefix)[0], int(a["num_attempts"]))
        elif e.tag == "Timeout":
            child = kids(prefix)[0]
            node = leaves.SimTimeout(name, child, int(a["msec"]) / 1000, _join(prefix, name),
                                     child.primitive if isinstance(child, leaves.PrimitiveAction) else "recipe")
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
            node = leaves.PrimitiveAction(name, prim, designators, resources_for(prim, flat), _join(prefix, name))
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
    return py_trees.trees.BehaviourTree(root)


# --- writing ----------------------------------------------------------------------


def n_shape():
    return recipe("N", [step("a", "reach", [des("toLocation", "a")]), step("b", "move", [des("toLocation", "b")]),
                        step("c", "wait"), step("d", "open_gripper")], [("a", "c"), ("b", "c"), ("b", "d")])


def samples():
    with_retry = recipe("Look", [step("Find", "wait", hints=[("http://x#attempts", "3")]), step("Juggle", "unknown")])
    return [serve_a_drink(), n_shape(), with_retry]


def validate(text: str, step_names: set[str]) -> None:
    """BT.CPP v4 structure, checked independently of our own loader."""
    root = ET.fromstring(text)
    assert root.tag == "root" and root.get("BTCPP_format") == "4"
    trees = {t.get("ID"): t for t in root.findall("BehaviorTree")}
    assert len(trees) == len(root.findall("BehaviorTree")), "BehaviorTree IDs must be unique"
    assert root.get("main_tree_to_execute") in trees
    models = {m.get("ID"): {p.get("name") for p in m} for m in root.find("TreeNodesModel")}
    named = set()
    for tree in trees.values():
        assert len(tree) == 1
        for node in tree.iter():
            if node is tree:
                continue
            if node.tag == "SubTree":
                assert node.get("ID") in trees, f"SubTree {node.get('ID')} undefined"
            elif node.tag not in BUILTIN:
                assert node.tag in models, f"{node.tag} not declared"
                assert set(node.attrib) - {"name"} <= models[node.tag], f"undeclared port on {node.tag}"
            if node.get("name"):
                named.add(node.get("name"))
            if node.tag == "Parallel":
                assert (node.get("success_count"), node.get("failure_count")) == ("-1", "1")
    assert step_names <= named, f"steps without a node: {step_names - named}"
    assert not BUILTIN & set(models), "builtins must not be redeclared"


def all_step_names(r):
    return {s.name for rr in r.walk() for s in rr.steps}


@pytest.mark.parametrize("index", range(3))
def test_emitted_xml_is_valid_btcpp_v4(index):
    r = samples()[index]
    text = tree_xml(plan_(r)[0])
    validate(text, all_step_names(r))
    assert not check_xml(text).diagnostics


def test_each_recipe_is_a_behaviour_tree_used_through_subtree():
    root = ET.fromstring(tree_xml(plan_(serve_a_drink())[0]))
    assert [t.get("ID") for t in root.findall("BehaviorTree")] == ["ServeADrink", "GraspBottle"]
    [sub] = root.iter("SubTree")
    assert (sub.get("ID"), sub.get("name")) == ("GraspBottle", "GraspBottle")


def test_primitives_carry_designators_as_ports_and_waits_name_steps():
    root = ET.fromstring(tree_xml(plan_(n_shape())[0]))
    [reach] = root.iter("reach")
    assert reach.attrib == {"name": "a", "toLocation": "a"}
    assert [w.get("steps") for w in root.iter("WaitFor")] == ["b"]
    model = {m.get("ID"): sorted(p.get("name") for p in m) for m in root.find("TreeNodesModel")}
    assert model["WaitFor"] == ["steps"]
    assert "toLocation" in model["reach"] and "objectActedOn" in model["reach"]


def shape(node):
    """What a behaviour is and what it is given, with its children: two trees
    of the same shape tick alike. Designators by local name (XML keeps those)."""
    what = [type(node).__name__, node.name]
    if isinstance(node, leaves.PrimitiveAction):
        what += [node.primitive, node.path, node.resources,
                 sorted((r, [d.value.rsplit("#", 1)[-1] for d in ds]) for r, ds in node.defaults.items())]
    elif isinstance(node, leaves.WaitFor):
        what += [node.steps, [t.name for t in node.targets]]
    elif isinstance(node, leaves.SimTimeout):
        what += [node.seconds, node.path, node.primitive]
    elif isinstance(node, leaves.AbstractAction):
        what += [node.path, node.action_class.rsplit("#", 1)[-1]]
    elif isinstance(node, py_trees.decorators.Retry):
        what += [node.num_failures]
    return what + [[shape(c) for c in node.children]]


def trace_of(tree, **kw):
    backend = DryRunBackend(**kw)
    status = run_tree(tree, backend, Reporter(), out=io.StringIO())
    return status, [(s.path, s.primitive, s.start, s.end, s.outcome) for s in backend.trace]


@pytest.mark.parametrize("index", range(2))
def test_xml_loads_back_into_the_same_runnable_tree(index):
    r = samples()[index]
    plan, _ = plan_(r)
    text = tree_xml(plan)
    loaded = load_xml(text)
    assert shape(loaded.root) == shape(tree_of(plan).root)
    durations = {"a": 5, "ReachForObjectPose": 3}
    assert trace_of(loaded, durations=durations) == trace_of(compile_(r)[0], durations=durations)
    assert trace_of(load_xml(text), durations=durations)[0] == 0


def test_loaded_designators_reach_the_backend():
    got = []

    class Spy(DryRunBackend):
        def start(self, request):
            got.append((request.step, {r: [d.value for d in ds] for r, ds in request.designators.items()},
                        request.resources))
            return super().start(request)

    tree = load_xml(tree_xml(plan_(serve_a_drink())[0]))
    run_tree(tree, Spy(default=1), Reporter(), out=io.StringIO())
    assert ("HandoverObject", {"toLocation": ["handPose-handover1"]}, ("arm",)) in got
    assert ("OpenGripperForHandover", {"deviceUsed": ["robotRightGripper"]}, ("gripper:right",)) in got


def test_two_compilations_give_identical_xml():
    assert tree_xml(plan_(n_shape())[0]) == tree_xml(plan_(n_shape())[0])


def test_golden_xml_of_serve_a_drink(cli):
    text = bundled_output(cli, "xml")
    validate(text, set())
    check_golden("serve_a_drink.xml", text)


def test_outputs_are_byte_identical_across_hash_seeds():
    outs = {}
    for seed in ("0", "4242"):
        env = dict(os.environ, PYTHONHASHSEED=seed, PYTHONPATH=str(ROOT))
        for fmt in ("xml", "tree", "cpl"):
            res = subprocess.run([sys.executable, "-m", "recompile.cli", str(BUNDLED), "--emit", fmt],
                                 cwd=ROOT, env=env, capture_output=True, timeout=120)
            assert res.returncode == 0, res.stderr.decode()
            outs.setdefault(fmt, set()).add(res.stdout)
    assert all(len(v) == 1 for v in outs.values())


# --- loading bad XML: diagnostics with locations ----------------------------------

GOOD_HEAD = '<?xml version="1.0"?>\n<root BTCPP_format="4" main_tree_to_execute="T">\n'
MODEL = ('  <TreeNodesModel>\n    <Action ID="reach"><input_port name="toLocation"/></Action>\n'
         '    <Action ID="WaitFor"><input_port name="steps"/></Action>\n  </TreeNodesModel>\n')


def load_errors(text: str) -> str:
    rep = Reporter()
    with pytest.raises(Abort):
        load_xml(text, "t.xml", rep)
    return rep.render()


def test_malformed_xml_is_reported_at_its_position():
    out = load_errors(GOOD_HEAD + '  <BehaviorTree ID="T">\n    <Sequence>\n  </BehaviorTree>\n</root>\n')
    assert out.startswith("t.xml:5:") and "not well-formed" in out and "[E0405]" in out


def test_an_undefined_subtree_is_reported():
    out = load_errors(GOOD_HEAD + '  <BehaviorTree ID="T">\n    <SubTree ID="Nowhere" name="x"/>\n'
                      '  </BehaviorTree>\n' + MODEL + '</root>\n')
    assert "t.xml:4:5: error: SubTree Nowhere is not defined" in out


def test_undeclared_nodes_and_ports_are_reported():
    out = load_errors(GOOD_HEAD + '  <BehaviorTree ID="T">\n    <Sequence>\n'
                      '      <reach name="r" toLocation="x" speed="3"/>\n      <fly name="f"/>\n'
                      '    </Sequence>\n  </BehaviorTree>\n' + MODEL + '</root>\n')
    assert "t.xml:5:7: error: port speed of reach is not declared" in out
    assert "t.xml:6:7: error: node fly is not declared" in out


def test_a_wait_for_an_unknown_step_is_reported():
    out = load_errors(GOOD_HEAD + '  <BehaviorTree ID="T">\n    <Sequence>\n      <WaitFor steps="ghost"/>\n'
                      '      <reach name="r" toLocation="x"/>\n    </Sequence>\n  </BehaviorTree>\n'
                      + MODEL + '</root>\n')
    assert "t.xml:5:7: error: WaitFor names ghost" in out


def test_the_format_version_must_be_4():
    text = tree_xml(plan_(n_shape())[0]).replace('BTCPP_format="4"', 'BTCPP_format="3"')
    assert 'BTCPP_format="4"' in load_errors(text)


# --- properties on random partial orders ------------------------------------------


@settings(max_examples=40)
@given(partial_orders(resources=True))
def test_random_orders_give_identical_valid_xml_that_round_trips(example):
    r, durations = example
    text = tree_xml(plan_(r)[0])
    assert text == tree_xml(plan_(r)[0])
    validate(text, all_step_names(r))
    loaded = load_xml(text)
    assert shape(loaded.root) == shape(compile_(r)[0].root)
    assert trace_of(loaded, durations=durations) == trace_of(compile_(r)[0], durations=durations)


def test_a_sub_recipe_used_twice_is_defined_once():
    grasp = recipe("Grasp", [step("Open", "open_gripper"), step("Close", "close_gripper", [des("objectActedOn", "b")])],
                   [("Open", "Close")])
    r = recipe("Twice", [step("First", "serve", recipe=grasp), step("Second", "serve", recipe=grasp)],
               [("First", "Second")])
    text = tree_xml(plan_(r)[0])
    root = ET.fromstring(text)
    assert [t.get("ID") for t in root.findall("BehaviorTree")] == ["Twice", "Grasp"]
    assert [(s.get("ID"), s.get("name")) for s in root.iter("SubTree")] == [("Grasp", "First"), ("Grasp", "Second")]
    status, trace = trace_of(load_xml(text), default=1)
    assert status == 0 and [p for p, *_ in trace] == ["First/Open", "First/Close", "Second/Open", "Second/Close"]


def test_output_file_holds_the_same_xml(cli, tmp_path):
    text = bundled_output(cli, "xml")
    out = tmp_path / "serve.xml"
    res = cli(str(BUNDLED), "--emit", "xml", "-o", str(out))
    assert res.status == 0 and res.out == "" and out.read_text(encoding="utf-8") == text


@settings(max_examples=60)
@given(st.data())
def test_damaged_xml_is_reported_never_a_crash(data):
    lines = tree_xml(plan_(n_shape())[0]).splitlines()
    for _ in range(data.draw(st.integers(1, 3))):
        i = data.draw(st.integers(0, len(lines) - 1))
        j = data.draw(st.integers(0, len(lines[i])))
        k = data.draw(st.integers(j, min(len(lines[i]), j + 12)))
        lines[i] = lines[i][:j] + lines[i][k:]  # cut a piece out of a line
    rep = Reporter()
    try:
        load_xml("\n".join(lines), "d.xml", rep)
    except Abort:
        assert rep.has_errors and all(d.span is not None and d.span.path == "d.xml" for d in rep.errors())
