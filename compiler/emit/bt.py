"""Plan -> behaviour tree (py_trees).

`tree_of` makes py_trees behaviours of a Plan (compiler/plan.py):
Sequence(memory=True) for `seq`, Parallel(SuccessOnAll) for `par` and
`sync`, the leaves of emit/leaves.py for steps (PrimitiveAction,
AbstractAction) and synchronisation (SetFlags for `init` and `signal`,
WaitForFlag for `wait`), and Retry / SimTimeout where the step asks for them.
Each sub-recipe is a subtree rooted at a composite named after its step; its
flags live in a blackboard namespace of its own (`/flags/<path>`).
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
    def recipe(self, plan: RecipePlan, name: str, path: str) -> py_trees.behaviour.Behaviour:
        """The subtree of a recipe, rooted at a composite called `name`; `path`
        names this instance (the flags' namespace)."""
        root = plan.root
        ns = leaves.flag_namespace(path)
        return _composite(root, name, [self.node(c, path, ns) for c in root.tree_children()])

    def node(self, block: Block, path: str, ns: str) -> py_trees.behaviour.Behaviour:
        if block.kind == "step":
            return self.step(block.step, path)  # type: ignore[arg-type]
        if block.kind == "wait":
            return leaves.WaitForFlag(block.flags[0], ns)
        if block.kind in ("init", "signal"):
            return leaves.SetFlags(block.flags, block.kind == "signal", ns)
        return _composite(block, "Parallel" if block.parallel else "Sequence",
                          [self.node(c, path, ns) for c in block.tree_children()])

    def step(self, sp: StepPlan, path: str) -> py_trees.behaviour.Behaviour:
        prim = sp.grounding.primitive
        if sp.recipe is not None:
            node = self.recipe(sp.recipe, sp.name, f"{path}/{sp.name}")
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
    return py_trees.trees.BehaviourTree(_Builder().recipe(plan, plan.name, plan.name))


def build_tree(recipe: Recipe, reporter: Reporter, registry: Registry | None = None) -> py_trees.trees.BehaviourTree:
    """Plan `recipe` and build its tree (raises Abort on errors)."""
    return tree_of(plan_recipe(recipe, reporter, registry))
