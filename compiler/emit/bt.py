"""Plan -> behaviour tree (py_trees).

`tree_of` makes py_trees behaviours of a Plan (compiler/plan.py):
Sequence(memory=True) for Sequence, Parallel(SuccessOnAll) for Parallel and
Chains, the leaves of emit/leaves.py for steps (PrimitiveAction,
AbstractAction) and synchronisation (SetFlags for Clear and Signal,
WaitForFlag for Wait), and Retry / SimTimeout for the Plan's Retry / Timeout.
Each sub-recipe is a subtree rooted at a composite named after its step; its
flags live in a blackboard namespace of its own (`/flags/<path>`).
"""
from __future__ import annotations

from typing import assert_never

import py_trees
from py_trees.common import ParallelPolicy

from ..diagnostics import Reporter
from ..ir import Recipe
from ..plan import (Block, Chains, Clear, Composite, Parallel, Perform, RecipePlan, Retry, Sequence, Signal,
                    StepPlan, Timeout, Wait, plan_recipe)
from ..primitives import Registry
from . import leaves


def _composite(block: Composite, name: str, children) -> py_trees.behaviour.Behaviour:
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
        """The behaviour of a block of the recipe instance at `path`, whose flags live in `ns`."""
        match block:
            case Perform(step=sp):
                return self.step(sp, path)
            case Timeout(child=child, seconds=seconds):
                prim = block.step.grounding.primitive
                return leaves.SimTimeout(block.step.name, self.node(child, path, ns), seconds, block.step.path,
                                         prim.name if prim else "recipe")
            case Retry(child=child, attempts=attempts):
                return py_trees.decorators.Retry(block.step.name, self.node(child, path, ns), attempts)
            case Wait(flag=flag):
                return leaves.WaitForFlag(flag, ns)
            case Signal() | Clear():
                return leaves.SetFlags(block.flags, block.value, ns)
            case Sequence() | Parallel() | Chains():
                return _composite(block, "Parallel" if block.parallel else "Sequence",
                                  [self.node(c, path, ns) for c in block.tree_children()])
            case _:
                assert_never(block)

    def step(self, sp: StepPlan, path: str) -> py_trees.behaviour.Behaviour:
        if sp.recipe is not None:
            return self.recipe(sp.recipe, sp.name, f"{path}/{sp.name}")
        prim = sp.grounding.primitive
        if prim is None:
            return leaves.AbstractAction(sp.name, sp.step.iri, sp.step.ancestors, sp.path, sp.step.span)
        return leaves.PrimitiveAction(sp.name, prim, sp.designators, sp.resources, sp.path, sp.step.iri)


def tree_of(plan: RecipePlan) -> py_trees.trees.BehaviourTree:
    """The py_trees tree of a planned recipe; its root is named after the recipe."""
    return py_trees.trees.BehaviourTree(_Builder().recipe(plan, plan.name, plan.name))


def build_tree(recipe: Recipe, reporter: Reporter, registry: Registry | None = None) -> py_trees.trees.BehaviourTree:
    """Plan `recipe` and build its tree (raises Abort on errors)."""
    return tree_of(plan_recipe(recipe, reporter, registry))
