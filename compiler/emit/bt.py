"""Plan -> behaviour tree (py_trees).

`tree_of` makes py_trees behaviours of a Plan (compiler/plan.py):
Sequence(memory=True) for `seq`, Parallel(SuccessOnAll) for `par` and
`sync`, the leaves of emit/leaves.py (PrimitiveAction, WaitFor,
AbstractAction) for steps and waits, and Retry / SimTimeout where the step
asks for them. Each sub-recipe is a subtree rooted at a composite named after
its step; each WaitFor watches the nodes of the steps it names, in the same
recipe.
"""
from __future__ import annotations

import py_trees
from py_trees.common import ParallelPolicy

from ..diagnostics import Reporter
from ..ir import Recipe
from ..plan import Block, RecipePlan, StepPlan, plan_recipe
from ..primitives import Registry
from . import leaves


def _composite(block: Block, name: str, children) -> py_trees.behaviour.Behaviour:
    if block.parallel:
        return py_trees.composites.Parallel(name, policy=ParallelPolicy.SuccessOnAll(), children=children)
    return py_trees.composites.Sequence(name, memory=True, children=children)


class _Builder:
    def __init__(self):
        self.nodes: dict[str, py_trees.behaviour.Behaviour] = {}
        self.waits: list[leaves.WaitFor] = []

    def recipe(self, plan: RecipePlan, name: str) -> py_trees.behaviour.Behaviour:
        """The subtree of a recipe, rooted at a composite called `name`."""
        saved = self.nodes, self.waits
        self.nodes, self.waits = {}, []
        root = plan.root
        node = _composite(root, name, [self.node(c) for c in root.tree_children()])
        for wait in self.waits:
            wait.watch([self.nodes[s] for s in wait.steps])
        self.nodes, self.waits = saved
        return node

    def node(self, block: Block) -> py_trees.behaviour.Behaviour:
        if block.kind == "step":
            node = self.step(block.step)  # type: ignore[arg-type]
            self.nodes.setdefault(block.step.name, node)  # type: ignore[union-attr]  # a WaitFor waits for the first
            return node
        if block.kind == "wait":
            wait = leaves.WaitFor(block.waits)
            self.waits.append(wait)
            return wait
        return _composite(block, "Parallel" if block.parallel else "Sequence",
                          [self.node(c) for c in block.tree_children()])

    def step(self, sp: StepPlan) -> py_trees.behaviour.Behaviour:
        prim = sp.grounding.primitive
        if sp.recipe is not None:
            node = self.recipe(sp.recipe, sp.name)
        elif prim is None:
            return leaves.AbstractAction(sp.name, sp.step.iri, sp.step.ancestors, sp.path, sp.step.span)
        else:
            node = leaves.PrimitiveAction(sp.name, prim, sp.designators, sp.resources, sp.path, sp.step.iri)
        if sp.timeout is not None:
            node = leaves.SimTimeout(sp.name, node, sp.timeout, sp.path, prim.name if prim else "recipe")
        if sp.attempts > 1:
            node = py_trees.decorators.Retry(sp.name, node, sp.attempts)
        return node


def tree_of(plan: RecipePlan) -> py_trees.trees.BehaviourTree:
    """The py_trees tree of a planned recipe; its root is named after the recipe."""
    return py_trees.trees.BehaviourTree(_Builder().recipe(plan, plan.name))


def build_tree(recipe: Recipe, reporter: Reporter, registry: Registry | None = None) -> py_trees.trees.BehaviourTree:
    """Plan `recipe` and build its tree (raises Abort on errors)."""
    return tree_of(plan_recipe(recipe, reporter, registry))
