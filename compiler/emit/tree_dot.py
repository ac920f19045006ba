"""The behaviour tree of a Plan as Graphviz DOT, for `--emit dot|svg` beside
the recipe.

`tree_dot_lines(plan)` returns the body of a DOT cluster (node and edge
statements, no braces), so emit/dot.py can place it in a `subgraph
cluster_tree { ... }` next to the recipe's own graph; `tree_dot(plan)` is a
complete digraph of the tree alone. The nodes are those emit/bt.py builds
from the same Plan. Node ids are numbered in tree order with
a prefix, so the text is deterministic and cannot clash with the recipe's.
Shapes follow py_trees' dot rendering: sequences boxes (->), parallels
parallelograms (=>), decorators ellipses, primitives rounded boxes, waits
and flag scripts notes, abstract actions dashed red.
"""
from __future__ import annotations

from typing import assert_never

from ..plan import (Block, Chains, Clear, Composite, Parallel, Perform, RecipePlan, Retry, Sequence, Signal,
                    StepPlan, Timeout, Wait)
from .dot_quote import quote as _quote

_PRIMITIVE = 'shape=box, style="rounded,filled", fillcolor="#e8f4e8"'
_ABSTRACT = 'shape=box, style="rounded,dashed", color=red, fontcolor=red'
_WAIT = 'shape=note, style=filled, fillcolor="#fff4d0"'
_SCRIPT = 'shape=note, style=filled, fillcolor="#eeeeee"'
_PARALLEL = 'shape=parallelogram, style=filled, fillcolor="#ffd9b3"'
_SEQUENCE = 'shape=box, style=filled, fillcolor="#d9e5ff"'


class _Graph:
    def __init__(self, prefix: str):
        self.prefix = prefix
        self.nodes: list[str] = []
        self.edges: list[str] = []

    def node(self, label: str, style: str, children=()) -> str:
        """Add a node, then its children (callables adding theirs); its id."""
        ident = f"{self.prefix}{len(self.nodes)}"
        order = ", ordering=out" if children else ""  # children left to right, as ticked
        self.nodes.append(f"{ident} [label={_quote(label)}, {style}{order}];")
        for child in children:
            self.edges.append(f"{ident} -> {child()};")
        return ident

    def recipe(self, plan: RecipePlan, name: str) -> str:
        root = plan.root
        suffix = "" if plan.name == name else f"\n(recipe {plan.name})"
        return self.composite(root, name, suffix)

    def composite(self, block: Composite, name: str, suffix: str = "") -> str:
        kids = [lambda c=c: self.block(c) for c in block.tree_children()]
        if block.parallel:
            return self.node(f"=> {name}{suffix}", _PARALLEL, kids)
        return self.node(f"-> {name}{suffix}", _SEQUENCE, kids)

    def block(self, block: Block) -> str:
        match block:
            case Perform(step=sp):
                return self.step(sp)
            case Retry(child=child, attempts=attempts):
                return self.node(f"Retry x{attempts}", "shape=ellipse", [lambda: self.block(child)])
            case Timeout(child=child, seconds=seconds):
                return self.node(f"Timeout {seconds:g} s", "shape=ellipse", [lambda: self.block(child)])
            case Wait(flag=flag):
                return self.node(f"wait until\n{flag}", _WAIT)
            case Signal() | Clear():
                return self.node(block.script.replace("; ", "\n"), _SCRIPT)
            case Sequence() | Parallel() | Chains():
                return self.composite(block, "Parallel" if block.parallel else "Sequence")
            case _:
                assert_never(block)

    def step(self, sp: StepPlan) -> str:
        prim = sp.grounding.primitive
        if sp.recipe is not None:
            return self.recipe(sp.recipe, sp.name)
        if prim is None:
            return self.node(f"{sp.name}\n(abstract)", _ABSTRACT)
        args = "\n".join(f"{r}={','.join(d.value.rsplit('#', 1)[-1] for d in ds)}"
                         for r, ds in sorted(sp.designators.items()))
        return self.node(f"{sp.name}\n{prim.name}" + (f"\n{args}" if args else ""), _PRIMITIVE)


def tree_dot_lines(plan: RecipePlan, prefix: str = "bt") -> list[str]:
    """Node and edge statements of the tree of a planned recipe."""
    graph = _Graph(prefix)
    graph.recipe(plan, plan.name)
    return graph.nodes + graph.edges


def tree_dot(plan: RecipePlan, name: str = "tree") -> str:
    """A complete DOT digraph of the tree."""
    body = "\n".join("  " + line for line in tree_dot_lines(plan))
    return f'digraph {_quote(name)} {{\n  node [fontname="Helvetica"];\n{body}\n}}\n'


def tree_cluster(plan: RecipePlan, prefix: str = "bt", depth: int = 1, title: str = "behaviour tree") -> list[str]:
    """The tree as a whole `subgraph cluster_PREFIX { ... }`, in the form
    emit/dot.py's `digraph(name, clusters)` takes: `digraph(r.name,
    [recipe_cluster(r, "r"), tree_cluster(session.plan)])`."""
    pad = "  " * depth
    return ([f'{pad}subgraph {_quote("cluster_" + prefix)} {{', f"{pad}  label={_quote(title)};",
             f"{pad}  style=rounded; color=gray40;"]
            + [f"{pad}  {line}" for line in tree_dot_lines(plan, prefix)] + [f"{pad}}}"])
