"""`--emit dot|svg`: steps as boxes, reduction arrows, sub-recipes as clusters."""
from __future__ import annotations

import re
import shutil
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
RECIPE = str(ROOT / "recipes/serve_a_drink.owl")


def arrows(dot: str) -> list[tuple[str, str]]:
    return re.findall(r'^\s*"([^"]+)" -> "([^"]+)"', dot, re.M)


def labels(dot: str) -> dict[str, str]:
    return {node: label.split("\\n")[0] for node, label in re.findall(r'^\s*"([^"]+)" \[label="([^"]*)"', dot, re.M)}


def test_bundled_recipe_drawing(cli):
    res = cli(RECIPE, "--emit", "dot")
    assert res.status == 0, res.err
    dot = res.out
    assert dot.startswith('digraph "ServeADrink" {') and dot.rstrip().endswith("}")
    assert "compound=true" in dot
    # the sub-recipe is a cluster nested inside the recipe's
    outer = dot.index('subgraph "cluster_r" {')
    inner = dot.index('subgraph "cluster_r_0" {')
    assert outer < inner
    assert 'label="GraspBottle\\n(GraspingSomething)\\ndeviceUsed: robotRightGripper\\nobjectActedOn: bottle1";' in dot
    names = labels(dot)
    assert sorted(names.values()) == sorted([
        "CloseGripperForGrasping", "LiftObjectToApproachPose", "OpenGripperForGrasping", "ReachForObjectPose",
        "ReachToApproachPose", "ReachToParkingPose", "HandoverObject", "MoveBaseToCabinet", "MoveBaseToGraspPose",
        "MoveBaseToHandoverPose", "OpenCabinetDoor", "OpenGripperForHandover"])
    drawn = {(names[a], names[b]) for a, b in arrows(dot)}
    assert ("MoveBaseToGraspPose", "ReachToApproachPose") in drawn  # into the cluster, at its first step
    assert ("ReachToParkingPose", "MoveBaseToHandoverPose") in drawn  # out of it, from its last
    assert len(drawn) == 6 + 5
    assert re.search(r'"r_\d+" -> "r_0_\d+" \[lhead="cluster_r_0"\]', dot)
    assert re.search(r'"r_0_\d+" -> "r_\d+" \[ltail="cluster_r_0"\]', dot)
    assert 'toLocation: robotPose-grasping1' in dot  # parameters in the boxes
    assert cli(RECIPE, "--emit", "dot").out == dot  # deterministic


def test_only_the_transitive_reduction_is_drawn(corpus, cli):
    res = cli(str(corpus / "knowrob/knowrob_actions/owl/serve_drink.owl"), "--emit", "dot")
    assert res.status == 0, res.err
    names = labels(res.out)
    drawn = sorted((names[a], names[b]) for a, b in arrows(res.out))
    # 10 + 15 stated pairs; 4 + 5 covering ones
    assert len(drawn) == 9
    assert ("HandoverObject", "OpenGripperForHandover") in drawn
    assert ("MoveBaseToGraspPose", "OpenGripperForHandover") not in drawn


def test_unordered_recipe_has_no_arrows(corpus, cli):
    res = cli(str(corpus / "roboearth/re_ontology/owl/set_a_table.owl"), "--emit", "dot")
    assert res.status == 0
    assert arrows(res.out) == [] and len(labels(res.out)) == 7


def test_cluster_lines_compose():
    from recompile.compiler.emit.dot import digraph, recipe_cluster
    from recompile.compiler.ir import Recipe, Step

    r = Recipe("http://e/R", "R", None, (), (), (Step("http://e/A", "A", None, (), ()),), ())
    text = digraph("both", [recipe_cluster(r, "r"), ['  subgraph "cluster_t" { "t_0" [label="tree"]; }']])
    assert text.count("subgraph") == 2 and '"r_0" [label="A"];' in text


@pytest.mark.skipif(shutil.which("dot") is None, reason="Graphviz `dot` is not installed")
def test_svg(cli):
    res = cli(RECIPE, "--emit", "svg")
    assert res.status == 0, res.err
    assert "<svg" in res.out and "GraspBottle" in res.out


def test_svg_without_graphviz(cli, monkeypatch):
    import recompile.compiler.emit.dot as dot

    monkeypatch.setattr(dot.shutil, "which", lambda name: None)
    res = cli(RECIPE, "--emit", "svg")
    assert res.status == 1 and res.out == ""
    assert "error: --emit svg needs Graphviz's `dot` program, which is not on PATH [E0230]" in res.err
