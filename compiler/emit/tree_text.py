"""`--emit tree`: the behaviour tree of a Plan as indented text.

One line a node: `[-]` sequence, `[=]` parallel (a recipe's root composite
says `(recipe)`, or `(recipe NAME)` when its step is named otherwise), `-^-`
decorator (Retry, Timeout), `-->` primitive or abstract action, `:::` a
script setting synchronisation flags (`::: done_b := true`), `...` a wait
until a flag is set (`... wait until done_b`).
The nodes are those emit/bt.py builds from the same Plan.
"""
from __future__ import annotations

from typing import assert_never

from ..ir import Designator, local_name
from ..plan import (Block, Chains, Clear, Composite, Parallel, Perform, RecipePlan, Retry, Sequence, Signal,
                    StepPlan, Timeout, Wait)


def _designator_text(ds: tuple[Designator, ...]) -> str:
    return ",".join(local_name(d.value) if d.kind in ("individual", "class") else d.value for d in ds)


class _Lines:
    def __init__(self):
        self.lines: list[str] = []

    def add(self, label: str, prefix: str, last: bool, top: bool) -> str:
        """Write one node's line; returns the prefix of its children."""
        self.lines.append(label if top else prefix + ("└── " if last else "├── ") + label)
        return "" if top else prefix + ("    " if last else "│   ")

    def recipe(self, plan: RecipePlan, name: str, prefix: str, last: bool, top: bool) -> None:
        root = plan.root
        label = ("[=] " if root.parallel else "[-] ") + name
        label += "  (recipe)" if plan.name == name else f"  (recipe {plan.name})"
        self.children(root, self.add(label, prefix, last, top))

    def children(self, block: Composite, prefix: str) -> None:
        kids = block.tree_children()
        for i, child in enumerate(kids):
            self.block(child, prefix, i == len(kids) - 1)

    def block(self, block: Block, prefix: str, last: bool) -> None:
        match block:
            case Perform(step=sp):
                self.step(sp, prefix, last)
            case Retry(child=child, attempts=attempts):
                self.block(child, self.add(f"-^- {block.step.name}: Retry x{attempts}", prefix, last, False), True)
            case Timeout(child=child, seconds=seconds):
                self.block(child, self.add(f"-^- {block.step.name}: Timeout {seconds:g} s", prefix, last, False),
                           True)
            case Wait(flag=flag):
                self.add(f"... wait until {flag}", prefix, last, False)
            case Signal() | Clear():
                self.add(f"::: {block.script}", prefix, last, False)
            case Sequence() | Parallel() | Chains():
                label = "[=] Parallel" if block.parallel else "[-] Sequence"
                self.children(block, self.add(label, prefix, last, False))
            case _:
                assert_never(block)

    def step(self, sp: StepPlan, prefix: str, last: bool) -> None:
        prim = sp.grounding.primitive
        if sp.recipe is not None:
            self.recipe(sp.recipe, sp.name, prefix, last, False)
        elif prim is None:
            self.add(f"--> {sp.name}: ABSTRACT ({local_name(sp.step.iri)})", prefix, last, False)
        else:
            args = " ".join(f"{r}={_designator_text(ds)}" for r, ds in sorted(sp.designators.items()))
            res = f" [{' '.join(sp.resources)}]" if sp.resources else ""
            self.add(f"--> {sp.name}: {prim.name}{' ' + args if args else ''}{res}", prefix, last, False)


def render_tree(plan: RecipePlan) -> str:
    """The tree of a planned recipe as indented unicode text."""
    out = _Lines()
    out.recipe(plan, plan.name, "", True, True)
    return "\n".join(out.lines) + "\n"


def emit_tree(plan: RecipePlan) -> str:
    """`--emit tree`."""
    return render_tree(plan)
