"""BehaviorTree.CPP v4 XML: structure, round trip, determinism, load errors."""
from __future__ import annotations

import io
import os
import subprocess
import sys
import xml.etree.ElementTree as ET

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from recompile.compiler.diagnostics import Abort, Reporter
from recompile.compiler.emit.bt import render_tree
from recompile.compiler.emit.btcpp_xml import check_xml, load_xml, tree_xml
from recompile.runtime.dryrun import DryRunBackend
from recompile.runtime.run import run_tree
from support import (BUNDLED, ROOT, bundled_output, check_golden, compile_, des, partial_orders, recipe,
                                serve_a_drink, step)

BUILTIN = {"Sequence", "Parallel", "RetryUntilSuccessful", "Timeout", "SubTree"}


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
    tree, _ = compile_(r)
    text = tree_xml(tree.root)
    validate(text, all_step_names(r))
    assert not check_xml(text).diagnostics


def test_each_recipe_is_a_behaviour_tree_used_through_subtree():
    root = ET.fromstring(tree_xml(compile_(serve_a_drink())[0].root))
    assert [t.get("ID") for t in root.findall("BehaviorTree")] == ["ServeADrink", "GraspBottle"]
    [sub] = root.iter("SubTree")
    assert (sub.get("ID"), sub.get("name")) == ("GraspBottle", "GraspBottle")


def test_primitives_carry_designators_as_ports_and_waits_name_steps():
    root = ET.fromstring(tree_xml(compile_(n_shape())[0].root))
    [reach] = root.iter("reach")
    assert reach.attrib == {"name": "a", "toLocation": "a"}
    assert [w.get("steps") for w in root.iter("WaitFor")] == ["b"]
    model = {m.get("ID"): sorted(p.get("name") for p in m) for m in root.find("TreeNodesModel")}
    assert model["WaitFor"] == ["steps"]
    assert "toLocation" in model["reach"] and "objectActedOn" in model["reach"]


def trace_of(tree, **kw):
    backend = DryRunBackend(**kw)
    status = run_tree(tree, backend, Reporter(), out=io.StringIO())
    return status, [(s.path, s.primitive, s.start, s.end, s.outcome) for s in backend.trace]


@pytest.mark.parametrize("index", range(2))
def test_xml_loads_back_into_the_same_runnable_tree(index):
    r = samples()[index]
    tree, _ = compile_(r)
    text = tree_xml(tree.root)
    loaded = load_xml(text)
    assert render_tree(loaded.root) == render_tree(tree.root)
    assert tree_xml(loaded.root) == text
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

    tree = load_xml(tree_xml(compile_(serve_a_drink())[0].root))
    run_tree(tree, Spy(default=1), Reporter(), out=io.StringIO())
    assert ("HandoverObject", {"toLocation": ["handPose-handover1"]}, ("arm",)) in got
    assert ("OpenGripperForHandover", {"deviceUsed": ["robotRightGripper"]}, ("gripper:right",)) in got


def test_two_compilations_give_identical_xml():
    assert tree_xml(compile_(n_shape())[0].root) == tree_xml(compile_(n_shape())[0].root)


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
    text = tree_xml(compile_(n_shape())[0].root).replace('BTCPP_format="4"', 'BTCPP_format="3"')
    assert 'BTCPP_format="4"' in load_errors(text)


# --- properties on random partial orders ------------------------------------------


@settings(max_examples=40)
@given(partial_orders(resources=True))
def test_random_orders_give_identical_valid_xml_that_round_trips(example):
    r, durations = example
    text = tree_xml(compile_(r)[0].root)
    assert text == tree_xml(compile_(r)[0].root)
    validate(text, all_step_names(r))
    loaded = load_xml(text)
    assert tree_xml(loaded.root) == text
    assert trace_of(loaded, durations=durations) == trace_of(compile_(r)[0], durations=durations)


def test_a_sub_recipe_used_twice_is_defined_once():
    grasp = recipe("Grasp", [step("Open", "open_gripper"), step("Close", "close_gripper", [des("objectActedOn", "b")])],
                   [("Open", "Close")])
    r = recipe("Twice", [step("First", "serve", recipe=grasp), step("Second", "serve", recipe=grasp)],
               [("First", "Second")])
    text = tree_xml(compile_(r)[0].root)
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
    lines = tree_xml(compile_(n_shape())[0].root).splitlines()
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
