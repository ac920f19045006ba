"""Reading BehaviorTree.CPP XML back (compiler/btcpp_reader.py) and
`recompile tree.xml`: the round trip of the bundled recipe, trees edited as a
Groot2 user would, and located errors for what the runtime cannot run.
(The PyBullet round trip is in tests/runtime/test_sim_e2e.py.)"""
from __future__ import annotations

import io
import re

import pytest

from recompile.compiler.diagnostics import Abort, Reporter
from recompile.compiler.emit.bt import tree_of
from recompile.compiler.btcpp_reader import is_btcpp_xml, read_plan
from recompile.runtime.dryrun import DryRunBackend
from recompile.runtime.run import run_tree
from support import BUNDLED


@pytest.fixture
def xml_file(cli, tmp_path):
    """The bundled recipe's XML in a file, and its text."""
    path = tmp_path / "tree.xml"
    res = cli(str(BUNDLED), "--emit", "xml", "-o", str(path))
    assert res.status == 0, res.err
    return path, path.read_text(encoding="utf-8")


def progress(out: str) -> list[str]:
    """The run's lines without the summary's wall-clock figures."""
    return [line for line in out.splitlines() if not line.startswith("success: ")] + \
        [line.split(" s simulated")[0] for line in out.splitlines() if line.startswith("success: ")]


def test_an_emitted_xml_runs_as_its_recipe_does(cli, xml_file):
    path, text = xml_file
    from_recipe = cli(str(BUNDLED), "--run", "--dry-run")
    from_xml = cli(str(path), "--run", "--dry-run")
    assert from_xml.status == from_recipe.status == 0, from_xml.err
    assert progress(from_xml.out) == progress(from_recipe.out)
    assert cli(str(path), "--emit", "tree").out == cli(str(BUNDLED), "--emit", "tree").out
    assert cli(str(path), "--emit", "xml").out == text  # and it writes back what it read


def test_a_removed_step_is_not_run(cli, xml_file, tmp_path):
    path, text = xml_file
    edited = tmp_path / "edited.xml"
    line = next(x for x in text.splitlines() if 'name="HandoverObject"' in x)
    edited.write_text(text.replace(line + "\n", ""), encoding="utf-8")
    res = cli(str(edited), "--run", "--dry-run")
    assert res.status == 0, res.err
    started = [x.split()[3] for x in res.out.splitlines() if x.endswith(" started")]
    assert "HandoverObject" not in started
    assert started[-2:] == ["MoveBaseToHandoverPose", "OpenGripperForHandover"]


def test_moved_nodes_run_in_their_new_order(cli, xml_file, tmp_path):
    path, text = xml_file
    lines = text.splitlines(keepends=True)
    i = next(k for k, x in enumerate(lines) if 'name="HandoverObject"' in x)
    lines[i], lines[i + 1] = lines[i + 1], lines[i]  # the gripper opens before the hand is over the bed
    edited = tmp_path / "moved.xml"
    edited.write_text("".join(lines), encoding="utf-8")
    res = cli(str(edited), "--run", "--dry-run")
    started = [x.split()[3] for x in res.out.splitlines() if x.endswith(" started")]
    assert started[-2:] == ["OpenGripperForHandover", "HandoverObject"]


def test_a_changed_port_reaches_the_primitive(xml_file):
    _, text = xml_file
    edited = text.replace('toLocation="handPose-handover1: aboveOf bed1"', 'toLocation="handPose-x: aboveOf table1"')
    got = {}

    class Spy(DryRunBackend):
        def start(self, request):
            got[request.step] = request.designators
            return super().start(request)

    names = {"table1": ("individual", "http://example.org/map#table1", ())}
    run_tree(tree_of(read_plan(edited, "t.xml", Reporter(), names=names)), Spy(default=1), Reporter(), out=io.StringIO())
    [where] = got["HandoverObject"]["toLocation"]
    assert (where.value, where.facts) == ("handPose-x", (("http://knowrob.org/kb/knowrob.owl#aboveOf",
                                                          "http://example.org/map#table1"),))
    [bottle] = got["CloseGripperForGrasping"]["objectActedOn"]
    assert (bottle.kind, bottle.value) == ("literal", "bottle1")  # a name the world does not know


def test_a_sub_recipe_with_an_n_shape_reads_back_with_its_own_flags():
    from support import des, plan_, recipe, step

    from recompile.compiler.emit.btcpp_xml import tree_xml
    from recompile.compiler.emit.tree_text import render_tree

    n = recipe("N", [step(x) for x in "abcd"], [("a", "c"), ("b", "c"), ("b", "d")])
    top = recipe("Top", [step("First", "serve", recipe=n), step("Go", "move", [des("toLocation", "x")])],
                 [("First", "Go")])
    plan, _ = plan_(top)
    back = read_plan(tree_xml(plan), "t.xml", Reporter())
    assert render_tree(back) == render_tree(plan)


def errors_of(cli, tmp_path, text: str) -> str:
    path = tmp_path / "tree.xml"
    path.write_text(text, encoding="utf-8")
    res = cli(str(path), "--run", "--dry-run")
    assert res.status == 1 and "Traceback" not in res.err
    return res.err.replace(str(path), "tree.xml")


def test_unknown_node_ids_and_ports_are_located_errors(cli, xml_file, tmp_path):
    _, text = xml_file
    text = text.replace('<OpenGripper name="OpenGripperForHandover"', '<Juggle name="OpenGripperForHandover"')
    text = text.replace('<Reach name="HandoverObject"', '<Reach name="HandoverObject" speed="fast"')
    err = errors_of(cli, tmp_path, text)
    lines = text.splitlines()
    juggle = next(k for k, x in enumerate(lines) if "<Juggle" in x) + 1
    reach = next(k for k, x in enumerate(lines) if 'speed="fast"' in x) + 1
    assert f"tree.xml:{juggle}:7: error: unknown node ID Juggle: neither a primitive" in err
    assert f"tree.xml:{reach}:7: error: unknown port speed of Reach" in err


def test_a_wait_nothing_signals_and_other_scripts_are_located_errors(cli, tmp_path):
    head = '<root BTCPP_format="4">\n  <BehaviorTree ID="T">\n    <Sequence>\n'
    tail = '    </Sequence>\n  </BehaviorTree>\n</root>\n'
    err = errors_of(cli, tmp_path, head + '      <Script code="done_a := false"/>\n'
                    '      <Precondition if="done_a" else="RUNNING"><AlwaysSuccess/></Precondition>\n' + tail)
    assert "tree.xml:5:7: error: Precondition waits for done_a, which no Script of BehaviorTree T sets" in err
    err = errors_of(cli, tmp_path, head + '      <Script code="x := 3"/>\n' + tail)
    assert "tree.xml:4:7: error: Script code=\"x := 3\": only scripts that set flags" in err
    err = errors_of(cli, tmp_path, head + '      <Fallback><AlwaysSuccess/></Fallback>\n' + tail)
    assert "tree.xml:4:7: error: unknown node ID Fallback" in err


def test_a_tree_is_not_an_ontology(cli, xml_file):
    path, _ = xml_file
    res = cli(str(path), "--emit", "json")
    assert res.status == 1 and f"{path}:1:1: error: this is a BehaviorTree.CPP XML, not an ontology" in res.err


def test_damaged_xml_is_a_located_error_never_a_crash(xml_file):
    _, text = xml_file
    rep = Reporter()
    with pytest.raises(Abort):
        read_plan(text.replace("</Sequence>", "</Sequenc>", 1), "d.xml", rep)
    assert rep.render().startswith("d.xml:") and "not well-formed" in rep.render()


def test_a_bt_xml_is_told_by_its_root(tmp_path, xml_file):
    path, _ = xml_file
    assert is_btcpp_xml(str(path))
    assert not is_btcpp_xml(str(BUNDLED))
    rdf = tmp_path / "x.owl"
    rdf.write_text('<?xml version="1.0"?>\n<rdf:RDF xmlns:rdf="http://www.w3.org/1999/02/22-rdf-syntax-ns#"/>\n')
    assert not is_btcpp_xml(str(rdf))


ROBOTS = sorted((BUNDLED.parent.parent / "runtime" / "robots").glob("*.owl")) + \
    sorted((BUNDLED.parent.parent / "runtime" / "robots").glob("*.urdf"))


def codes(err: str) -> set[str]:
    """The error codes of a command's diagnostics."""
    return set(re.findall(r"error: .*\[(E\d{4})\]", err))


@pytest.mark.parametrize("robot", ROBOTS, ids=lambda p: p.name)
def test_a_tree_is_matched_against_the_robot_as_its_recipe_is(cli, xml_file, robot):
    """Emitting the XML is no way around the capability check: the recipe and its
    tree get the same verdict and the same errors from every bundled robot."""
    path, _ = xml_file
    from_recipe = cli(str(BUNDLED), "--robot", str(robot), "--run", "--dry-run")
    from_xml = cli(str(path), "--robot", str(robot), "--run", "--dry-run")
    assert from_xml.status == from_recipe.status, from_xml.err
    assert codes(from_xml.err) == codes(from_recipe.err)
    assert "[W0404]" in from_xml.err  # what the XML does not carry for matching is named


def test_the_tree_names_its_recipes_action_classes(xml_file):
    """Each BehaviorTree says the action classes of its recipe, which matching needs."""
    _, text = xml_file
    assert '<BehaviorTree ID="GraspBottle" action_class="GraspingSomething">' in text


def test_an_edited_tree_gets_the_recipe_paths_warnings(cli, xml_file, tmp_path):
    """A Grasp whose objectActedOn port was removed runs, with the recipe path's W0402."""
    path, text = xml_file
    edited = tmp_path / "edited.xml"
    grasp = '<Grasp name="CloseGripperForGrasping" deviceUsed="robotRightGripper" objectActedOn="bottle1"/>'
    assert grasp in text
    edited.write_text(text.replace(grasp, '<Grasp name="CloseGripperForGrasping" deviceUsed="robotRightGripper"/>'),
                      encoding="utf-8")
    res = cli(str(edited), "--run", "--dry-run")
    assert res.status == 0, res.err
    assert res.err.count("[W0402]") == 1 and "step CloseGripperForGrasping (grasp) has no objectActedOn" in res.err
