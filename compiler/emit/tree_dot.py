"""The behaviour tree as Graphviz DOT, for `--emit dot|svg` beside the recipe.

`tree_dot_lines(tree)` returns the body of a DOT cluster (node and edge
statements, no braces), so emit/dot.py can place it in a `subgraph
cluster_tree { ... }` next to the recipe's own graph; `tree_dot(tree)` is a
complete digraph of the tree alone. Node ids are numbered in tree order with
a prefix, so the text is deterministic and cannot clash with the recipe's.
Shapes follow py_trees' dot rendering: sequences boxes (->), parallels
parallelograms (=>), decorators ellipses, primitives rounded boxes, WaitFor
notes, abstract actions dashed red.
"""
from __future__ import annotations

import py_trees

from .dot import quote as _quote




def _style(node) -> tuple[str, str]:
    from recompile.runtime import leaves

    if isinstance(node, leaves.PrimitiveAction):
        args = "\n".join(f"{r}={','.join(d.value.rsplit('#', 1)[-1] for d in ds)}"
                         for r, ds in node.defaults.items())
        label = f"{node.name}\n{node.primitive}" + (f"\n{args}" if args else "")
        return label, 'shape=box, style="rounded,filled", fillcolor="#e8f4e8"'
    if isinstance(node, leaves.AbstractAction):
        return f"{node.name}\n(abstract)", 'shape=box, style="rounded,dashed", color=red, fontcolor=red'
    if isinstance(node, leaves.WaitFor):
        return f"WaitFor\n{';'.join(node.steps)}", 'shape=note, style=filled, fillcolor="#fff4d0"'
    if isinstance(node, leaves.SimTimeout):
        return f"Timeout {node.seconds:g} s", "shape=ellipse"
    if isinstance(node, py_trees.decorators.Retry):
        return f"Retry x{node.num_failures}", "shape=ellipse"
    recipe = getattr(node, "recipe_name", None)
    suffix = "" if recipe is None or recipe == node.name else f"\n(recipe {recipe})"
    if isinstance(node, py_trees.composites.Parallel):
        return f"=> {node.name}{suffix}", 'shape=parallelogram, style=filled, fillcolor="#ffd9b3"'
    return f"-> {node.name}{suffix}", 'shape=box, style=filled, fillcolor="#d9e5ff"'


def tree_dot_lines(tree, prefix: str = "bt") -> list[str]:
    """Node and edge statements of the tree (a BehaviourTree or its root)."""
    root = getattr(tree, "root", tree)
    nodes: list[str] = []
    edges: list[str] = []

    def visit(node) -> str:
        ident = f"{prefix}{len(nodes)}"
        label, style = _style(node)
        order = ", ordering=out" if node.children else ""  # children left to right, as ticked
        nodes.append(f"{ident} [label={_quote(label)}, {style}{order}];")
        for child in node.children:
            edges.append(f"{ident} -> {visit(child)};")
        return ident

    visit(root)
    return nodes + edges


def tree_dot(tree, name: str = "tree") -> str:
    """A complete DOT digraph of the tree."""
    body = "\n".join("  " + line for line in tree_dot_lines(tree))
    return f'digraph {_quote(name)} {{\n  node [fontname="Helvetica"];\n{body}\n}}\n'


def tree_cluster(tree, prefix: str = "bt", depth: int = 1, title: str = "behaviour tree") -> list[str]:
    """The tree as a whole `subgraph cluster_PREFIX { ... }`, in the form
    emit/dot.py's `digraph(name, clusters)` takes: `digraph(r.name,
    [recipe_cluster(r, "r"), tree_cluster(session.tree)])`."""
    pad = "  " * depth
    return ([f'{pad}subgraph {_quote("cluster_" + prefix)} {{', f"{pad}  label={_quote(title)};",
             f"{pad}  style=rounded; color=gray40;"]
            + [f"{pad}  {line}" for line in tree_dot_lines(tree, prefix)] + [f"{pad}}}"])
