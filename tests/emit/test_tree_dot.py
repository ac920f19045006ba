"""The tree picture (compiler/emit/tree_dot.py): the tree of a Plan as DOT."""
from __future__ import annotations

import shutil
import subprocess

import pytest

from recompile.compiler.emit.dot import digraph, recipe_cluster
from recompile.compiler.emit.tree_dot import tree_cluster, tree_dot, tree_dot_lines
from support import plan_, recipe, serve_a_drink, step


def n_plan():
    return plan_(recipe("N", [step(x) for x in "abcd"], [("a", "c"), ("b", "c"), ("b", "d")]))[0]


def test_tree_dot_is_a_cluster_body_with_deterministic_ids():
    lines = tree_dot_lines(n_plan(), prefix="t")
    assert lines[0].startswith('t0 [label="=> N", shape=parallelogram')
    assert any("WaitFor\\nb" in line for line in lines)
    assert "t0 -> t1;" in lines
    assert tree_dot(n_plan()) == tree_dot(n_plan())


def test_the_tree_drawn_beside_the_recipe_is_valid_graphviz():
    r = serve_a_drink()
    text = digraph(r.name, [recipe_cluster(r, "r"), tree_cluster(plan_(r)[0])])
    assert 'subgraph "cluster_bt" {' in text and "bt0 -> bt1;" in text
    if shutil.which("dot") is None:
        pytest.skip("Graphviz dot is not installed")
    proc = subprocess.run(["dot", "-Tsvg"], input=text.encode(), capture_output=True, timeout=60)
    assert proc.returncode == 0, proc.stderr.decode()
    assert b"GraspBottle" in proc.stdout
