"""BehaviorTree.CPP v4 XML (compiler/emit/btcpp_xml.py): structure, round
trip, determinism.

The round trip goes through the reader (compiler/btcpp_reader.py,
tested in tests/frontend/test_btcpp_xml.py): `load_xml` is its Plan as a
py_trees tree; designators come back as literals (their local names),
resources are recomputed from the primitive table.
"""
from __future__ import annotations

import io
import os
import subprocess
import sys
import xml.etree.ElementTree as ET

import py_trees
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from recompile.compiler.diagnostics import Abort, Reporter
from recompile.compiler.emit import leaves
from recompile.compiler.emit.bt import tree_of
from recompile.compiler.emit.btcpp_xml import tree_xml
from recompile.compiler.btcpp_reader import read_plan
from recompile.compiler.primitives import Registry
from recompile.runtime.dryrun import DryRunBackend
from recompile.runtime.run import run_tree
from support import (BUNDLED, ROOT, bundled_output, check_golden, compile_, des, partial_orders, plan_, recipe,
                     serve_a_drink, step)

BUILTIN = {"Sequence", "Parallel", "RetryUntilSuccessful", "Timeout", "SubTree", "Script", "Precondition",
           "AlwaysSuccess"}


# --- reading it back (compiler/btcpp_reader.py) ---------------------------


def check_xml(text: str, path: str = "<xml>", reporter: Reporter | None = None) -> Reporter:
    """What the reader says of an XML text."""
    reporter = reporter if reporter is not None else Reporter()
    try:
        read_plan(text, path, reporter)
    except Abort:
        pass
    return reporter


def load_xml(text: str, path: str = "<xml>", reporter: Reporter | None = None,
             registry: Registry | None = None) -> py_trees.trees.BehaviourTree:
    """A runnable py_trees tree of an XML text, through the reader's Plan."""
    return tree_of(read_plan(text, path, reporter if reporter is not None else Reporter(), registry))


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
    models = {m.get("ID"): {p.get("name") for p in m if p.tag == "input_port"} for m in root.find("TreeNodesModel")}
    for m in root.find("TreeNodesModel"):  # as BT.CPP's own writer: types, and descriptions in MetadataFields
        assert m.tag == "Action" and "description" not in m.attrib
        assert all(p.get("type") for p in m if p.tag == "input_port")
        [meta] = m.findall("MetadataFields/Metadata")
        assert meta.get("description")
    assert "_description" not in text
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
    [reach] = root.iter("Reach")
    assert reach.attrib == {"name": "a", "toLocation": "a"}
    # b is waited for: a flag cleared first, set after b, waited for before c
    assert [s.get("code") for s in root.iter("Script")] == ["done_b := false", "done_b := true"]
    assert [(p.get("if"), p.get("else"), [c.tag for c in p]) for p in root.iter("Precondition")] == \
        [("done_b", "RUNNING", ["AlwaysSuccess"])]
    model = {m.get("ID"): sorted(p.get("name") for p in m if p.tag == "input_port") for m in root.find("TreeNodesModel")}
    assert sorted(model) == ["MoveBase", "OpenGripper", "Reach", "Wait"]  # the primitives and nothing else
    assert "toLocation" in model["Reach"] and "objectActedOn" in model["Reach"]


def test_ports_carry_a_location_with_its_facts():
    root = ET.fromstring(tree_xml(plan_(serve_a_drink())[0]))
    ports = {n.get("name"): n.get("toLocation") for n in root.iter("MoveBase")}
    assert ports["MoveBaseToGraspPose"] == "robotPose-grasping1: inReachOf bottle1"


def shape(node):
    """What a behaviour is and what it is given, with its children: two trees
    of the same shape tick alike. Designators by local name (XML keeps those)."""
    what = [type(node).__name__, node.name]
    if isinstance(node, leaves.PrimitiveAction):
        what += [node.primitive, node.path, node.resources,
                 sorted((r, [d.value.rsplit("#", 1)[-1] for d in ds]) for r, ds in node.defaults.items())]
    elif isinstance(node, leaves.WaitForFlag):
        what += [node.key]
    elif isinstance(node, leaves.SetFlags):
        what += [node.keys, node.value]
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


@pytest.mark.slow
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
MODEL = '  <TreeNodesModel>\n    <Action ID="Reach"><input_port name="toLocation"/></Action>\n  </TreeNodesModel>\n'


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
                      '      <Reach name="r" toLocation="x" speed="3"/>\n      <fly name="f"/>\n'
                      '    </Sequence>\n  </BehaviorTree>\n' + MODEL + '</root>\n')
    assert "t.xml:5:7: error: unknown port speed of Reach" in out
    assert "t.xml:6:7: error: unknown node ID fly" in out


def test_a_wait_for_an_unknown_step_is_reported():
    out = load_errors(GOOD_HEAD + '  <BehaviorTree ID="T">\n    <Sequence>\n'
                      '      <Precondition if="done_ghost" else="RUNNING"><AlwaysSuccess/></Precondition>\n'
                      '      <Reach name="r" toLocation="x"/>\n    </Sequence>\n  </BehaviorTree>\n'
                      + MODEL + '</root>\n')
    assert "t.xml:5:7: error: Precondition waits for done_ghost, which no Script of BehaviorTree T sets" in out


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
