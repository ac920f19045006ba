"""`--emit dot|svg`: the recipe as a Graphviz drawing.

Steps are boxes (name, action class, parameters), orderings are arrows of the
transitive reduction (the KnowRob files state every implied pair; drawing
them all hides the order), and a step that is itself a recipe is a cluster
holding its own steps, to any depth. Arrows into or out of a sub-recipe end
at its cluster's border (`compound=true` with `lhead`/`ltail`).

The drawing is built from cluster bodies so other stages can add theirs:
`recipe_cluster(recipe, prefix)` returns the lines of one cluster and
`digraph(name, clusters)` wraps any number of them, e.g. the behaviour tree
beside the recipe: `digraph(name, [recipe_cluster(r, "r"), tree_lines])`.
Node ids are paths of step positions (`r_3_0`), so output is deterministic.
"""
from __future__ import annotations

import shutil
import subprocess

from .. import order
from ..diagnostics import Abort, Reporter
from ..ir import Recipe, Step, local_name
from ..plan import RecipePlan
from .dot_quote import quote
from .tree_dot import tree_cluster


def _label(step: Step) -> str:
    lines = [step.name]
    if step.action_classes:
        lines.append("(" + ", ".join(local_name(c) for c in step.action_classes) + ")")
    for d in step.parameters:
        if d.origin == step.iri or d.origin is None:
            lines.append(f"{local_name(d.role)}: {local_name(d.value) if d.kind != 'expression' else d.value}")
    return "\n".join(lines)


def _reduced(recipe: Recipe) -> list[tuple[int, int]]:
    index = {s.iri: i for i, s in enumerate(recipe.steps)}
    edges = [(index[o.before], index[o.after]) for o in recipe.orderings
             if o.before in index and o.after in index and o.before != o.after]
    if order.topological_order(len(recipe.steps), edges) is None:
        return sorted(set(edges))  # checks reject cycles; draw what is stated
    return order.reduction(len(recipe.steps), edges)


def _ends(recipe: Recipe, prefix: str, edges) -> tuple[str, str]:
    """A node inside the cluster where arrows enter, and one where they leave."""
    n = len(recipe.steps)
    if n == 0:
        return prefix + "_empty", prefix + "_empty"
    has_pred = {b for _, b in edges}
    has_succ = {a for a, _ in edges}
    first = min(i for i in range(n) if i not in has_pred)
    last = max(i for i in range(n) if i not in has_succ)

    def leaf(i: int, end: int) -> str:
        s = recipe.steps[i]
        node = f"{prefix}_{i}"
        if s.recipe is None:
            return node
        sub_edges = _reduced(s.recipe)
        return _ends(s.recipe, node, sub_edges)[end]

    return leaf(first, 0), leaf(last, 1)


def recipe_cluster(recipe: Recipe, prefix: str = "r", depth: int = 1, title: str | None = None) -> list[str]:
    """The lines of one `subgraph cluster_PREFIX { ... }` drawing a recipe."""
    pad = "  " * depth
    classes = ", ".join(local_name(c) for c in recipe.action_classes)
    head = title or recipe.name + (f" ({classes})" if classes else "")
    out = [f"{pad}subgraph {quote('cluster_' + prefix)} {{",
           f"{pad}  label={quote(head)};",
           f"{pad}  style=rounded; color=gray40;"]
    edges = _reduced(recipe)
    if not recipe.steps:
        out.append(f"{pad}  {quote(prefix + '_empty')} [label=\"(no steps)\", shape=plaintext];")
    for i, s in enumerate(recipe.steps):
        node = f"{prefix}_{i}"
        if s.recipe is not None:
            # the step's own box is its cluster: name, classes, parameters
            title = _label(s) if s.name == s.recipe.name else f"{s.name}: {s.recipe.name}\n" + _label(s)
            out.extend(recipe_cluster(s.recipe, node, depth + 1, title=title))
        else:
            out.append(f"{pad}  {quote(node)} [label={quote(_label(s))}];")
    for a, b in edges:
        src, dst = f"{prefix}_{a}", f"{prefix}_{b}"
        attrs = []
        sa, sb = recipe.steps[a], recipe.steps[b]
        if sa.recipe is not None:
            attrs.append(f"ltail={quote('cluster_' + src)}")
            src = _ends(sa.recipe, src, _reduced(sa.recipe))[1]
        if sb.recipe is not None:
            attrs.append(f"lhead={quote('cluster_' + dst)}")
            dst = _ends(sb.recipe, dst, _reduced(sb.recipe))[0]
        tail = f" [{', '.join(attrs)}]" if attrs else ""
        out.append(f"{pad}  {quote(src)} -> {quote(dst)}{tail};")
    out.append(f"{pad}}}")
    return out


def digraph(name: str, clusters: list[list[str]]) -> str:
    lines = [f"digraph {quote(name)} {{",
             "  graph [compound=true, rankdir=TB, fontname=\"Helvetica\", labeljust=l];",
             "  node [shape=box, style=rounded, fontname=\"Helvetica\", fontsize=11];",
             "  edge [arrowsize=0.7];"]
    for c in clusters:
        lines.extend(c)
    lines.append("}")
    return "\n".join(lines) + "\n"


def recipe_and_tree_dot(recipe: Recipe, plan: RecipePlan) -> str:
    """The recipe and, beside it, the behaviour tree it compiles to (from its Plan)."""
    return digraph(recipe.name, [recipe_cluster(recipe, "r"), tree_cluster(plan)])


def emit_dot(recipe: Recipe, plan: RecipePlan) -> str:
    """`--emit dot`."""
    return recipe_and_tree_dot(recipe, plan)


def emit_svg(recipe: Recipe, plan: RecipePlan, *, reporter: Reporter) -> str:
    """`--emit svg`: the DOT drawn by Graphviz; no `dot` on PATH is E0230, its
    failure E0231 (reported, and `Abort`)."""
    text = recipe_and_tree_dot(recipe, plan)
    dot = shutil.which("dot")
    if dot is None:
        reporter.error("E0230", "--emit svg needs Graphviz's `dot` program, which is not on PATH",
                       notes=("install Graphviz (e.g. `apt-get install graphviz`), "
                              "or use --emit dot and render it elsewhere",))
        raise Abort()
    proc = subprocess.run([dot, "-Tsvg"], input=text.encode("utf-8"), capture_output=True, check=False)
    if proc.returncode != 0:
        reporter.error("E0231", "Graphviz `dot` failed: " + proc.stderr.decode("utf-8", "replace").strip())
        raise Abort()
    return proc.stdout.decode("utf-8")
