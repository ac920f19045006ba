"""The tree picture (compiler/emit/tree_dot.py): the tree of a Plan as DOT."""
from __future__ import annotations

import shutil
import subprocess

import py_trees
import pytest
from hypothesis import given, settings

from recompile.compiler.emit import leaves
from recompile.compiler.emit.bt import tree_of
from recompile.compiler.emit.dot import digraph, quote, recipe_cluster
from recompile.compiler.emit.tree_dot import tree_cluster, tree_dot, tree_dot_lines
from support import partial_orders, plan_, recipe, serve_a_drink, step


def behaviours_dot(root, prefix: str = "bt") -> list[str]:
    """The same statements, made from the py_trees behaviours emit/bt.py
    builds (every sub-recipe here is named as its step is)."""
    nodes: list[str] = []
    edges: list[str] = []

    def style(node):
        if isinstance(node, leaves.PrimitiveAction):
            args = "\n".join(f"{r}={','.join(d.value.rsplit('#', 1)[-1] for d in ds)}"
                             for r, ds in node.defaults.items())
            label = f"{node.name}\n{node.primitive}" + (f"\n{args}" if args else "")
            return label, 'shape=box, style="rounded,filled", fillcolor="#e8f4e8"'
        if isinstance(node, leaves.AbstractAction):
            return f"{node.name}\n(abstract)", 'shape=box, style="rounded,dashed", color=red, fontcolor=red'
        if isinstance(node, leaves.WaitForFlag):
            return f"wait until\n{node.flag}", 'shape=note, style=filled, fillcolor="#fff4d0"'
        if isinstance(node, leaves.SetFlags):
            return node.name.replace("; ", "\n"), 'shape=note, style=filled, fillcolor="#eeeeee"'
        if isinstance(node, leaves.SimTimeout):
            return f"Timeout {node.seconds:g} s", "shape=ellipse"
        if isinstance(node, py_trees.decorators.Retry):
            return f"Retry x{node.num_failures}", "shape=ellipse"
        if isinstance(node, py_trees.composites.Parallel):
            return f"=> {node.name}", 'shape=parallelogram, style=filled, fillcolor="#ffd9b3"'
        return f"-> {node.name}", 'shape=box, style=filled, fillcolor="#d9e5ff"'

    def visit(node) -> str:
        ident = f"{prefix}{len(nodes)}"
        label, shape = style(node)
        nodes.append(f"{ident} [label={quote(label)}, {shape}{', ordering=out' if node.children else ''}];")
        for child in node.children:
            edges.append(f"{ident} -> {visit(child)};")
        return ident

    visit(root)
    return nodes + edges


def n_plan():
    return plan_(recipe("N", [step(x) for x in "abcd"], [("a", "c"), ("b", "c"), ("b", "d")]))[0]


def test_tree_dot_is_a_cluster_body_with_deterministic_ids():
    lines = tree_dot_lines(n_plan(), prefix="t")
    assert lines[0].startswith('t0 [label="-> N", shape=box')
    assert any("wait until\\ndone_b" in line for line in lines)
    assert "t0 -> t1;" in lines
    assert tree_dot(n_plan()) == tree_dot(n_plan())


def test_the_picture_shows_the_nodes_the_py_trees_emitter_builds_for_the_same_plan():
    plan, _ = plan_(serve_a_drink())
    assert tree_dot_lines(plan) == behaviours_dot(tree_of(plan).root)


@settings(max_examples=60)
@given(partial_orders(resources=True))
def test_on_random_orders_the_picture_and_the_py_trees_tree_agree(example):
    plan, _ = plan_(example[0])
    assert tree_dot_lines(plan) == behaviours_dot(tree_of(plan).root)


def test_a_sub_recipe_named_otherwise_than_its_step_says_so():
    inner = recipe("Grasp", [step("A")])
    lines = tree_dot_lines(plan_(recipe("R", [step("First", "serve", recipe=inner)]))[0])
    assert lines[1].startswith('bt1 [label="-> First\\n(recipe Grasp)"')


def test_the_tree_drawn_beside_the_recipe_is_valid_graphviz():
    r = serve_a_drink()
    text = digraph(r.name, [recipe_cluster(r, "r"), tree_cluster(plan_(r)[0])])
    assert 'subgraph "cluster_bt" {' in text and "bt0 -> bt1;" in text
    if shutil.which("dot") is None:
        pytest.skip("Graphviz dot is not installed")
    proc = subprocess.run(["dot", "-Tsvg"], input=text.encode(), capture_output=True, timeout=60)
    assert proc.returncode == 0, proc.stderr.decode()
    assert b"GraspBottle" in proc.stdout
