"""Checked recipe IR -> Plan: what each step does, and in which order.

`plan_recipe` grounds every step (a primitive from compiler/primitives.py, a
sub-recipe, or neither: abstract), gives each primitive step its designators
(its own, and what its enclosing recipes act on) and its robot resources,
serialises unordered steps that need the same resource (in the recipe's
canonical linear extension, so no cycle can appear), and decomposes the
order (order.Poset.decompose) into blocks, one frozen dataclass per kind:
nested `Sequence` / `Parallel` blocks where it is series-parallel, and where
it is not (an N: a<c, b<c, b<d) a `Chains` block of parallel chains
synchronised through blackboard flags: a step that another chain waits for
is followed by a `Signal` block setting its flag (`done_b`), the waiting
step is preceded by a `Wait` block that runs until the flag is set, and the
recipe's body starts with a `Clear` block clearing its flags; so nothing
adds an order the recipe does not state, and a tree needs nothing but its
primitives and the tree library's own nodes (BT.CPP: Script and
Precondition). A step is a `Perform` block, inside a `Timeout` and a `Retry`
when it asks for them (`step_block`, the one place that decides).

The Plan is the one thing every tree emitter reads: py_trees (emit/bt.py),
BT.CPP XML (emit/btcpp_xml.py), CPL (emit/cpl.py), the tree picture
(emit/tree_dot.py) and the tree text (emit/tree_text.py). Each matches a
block on its class (`Block`, the union of `BLOCKS`; tests/test_plan.py
checks that every emitter handles every kind), and they share how a Plan
maps onto a tree: `RecipePlan.root` and the composites' `tree_children`.

Diagnostics: W0401 abstract step, W0402 missing required designator, N0402
table overrides an ontology hint, E0403 a recipe contains itself, W0403 two
steps share a name, N0401 serialised steps, N0403 an order that is not
series-parallel; E0408 (`refuse_unsimulated`, before `--run` in the
simulation) a primitive the simulation does not perform. An order that
checks.py would reject (a recipe planned without the checks, e.g. through
the API) is refused with the checks' own codes (E0211-E0214).
"""
from __future__ import annotations

import re
import typing
from dataclasses import dataclass
from typing import ClassVar, Mapping

from . import order as po
from .checks import check_ordering
from .diagnostics import Abort, Reporter
from .ir import Designator, Recipe, Step, local_name
from .primitives import COMMON_ROLES, DEFAULT, Grounding, Registry, conflicts, resources_for, without_devices


@dataclass(frozen=True)
class StepPlan:
    """A grounded step: performed by `grounding.primitive`, expanded by
    `recipe` (a sub-recipe), or neither (abstract).

    `path` names it from the top recipe (`GraspBottle/CloseGripper`);
    `designators` are what the primitive is given, by role local name;
    `resources` what it occupies (a sub-recipe: all its steps'); `attempts`
    above 1 asks for a retry, `timeout` (simulated seconds) for a timeout.
    """

    step: Step
    path: str
    grounding: Grounding
    designators: Mapping[str, tuple[Designator, ...]]
    resources: tuple[str, ...]
    recipe: "RecipePlan | None" = None
    attempts: int = 1
    timeout: float | None = None

    @property
    def name(self) -> str:
        return self.step.name


@dataclass(frozen=True)
class Perform:
    """A step: its primitive's action, its sub-recipe's subtree, or (neither)
    its abstract action."""

    step: StepPlan


@dataclass(frozen=True)
class Timeout:
    """`child` fails when it runs longer than `seconds` (the runtime's clock)."""

    child: Perform
    seconds: float

    @property
    def step(self) -> StepPlan:
        """The step it decorates."""
        return self.child.step


@dataclass(frozen=True)
class Retry:
    """`child` is run again after a failure, `attempts` times in all. It holds
    the Timeout when there is one: each attempt has the full time."""

    child: Perform | Timeout
    attempts: int

    @property
    def step(self) -> StepPlan:
        """The step it decorates."""
        return self.child.step


@dataclass(frozen=True)
class Sequence:
    """Children one after another."""

    children: tuple["Block", ...]
    parallel: ClassVar[bool] = False

    def tree_children(self) -> tuple["Block", ...]:
        """The children of this block's composite in a tree."""
        return self.children


@dataclass(frozen=True)
class Parallel:
    """Children unordered."""

    children: tuple["Block", ...]
    parallel: ClassVar[bool] = True

    def tree_children(self) -> tuple["Block", ...]:
        """The children of this block's composite in a tree (see `_joined`)."""
        return _joined(self.children)


@dataclass(frozen=True)
class Chains:
    """An order that is not series-parallel: `children` are Sequences run in
    parallel, synchronised by flags (Wait, Signal); `orders` are the covering
    pairs they realise, by step name."""

    children: tuple[Sequence, ...]
    orders: tuple[tuple[str, str], ...] = ()
    parallel: ClassVar[bool] = True

    def tree_children(self) -> tuple["Block", ...]:
        """The children of this block's composite in a tree (see `_joined`)."""
        return _joined(self.children)


@dataclass(frozen=True)
class Wait:
    """Runs until `flag` is set: the step named `waits_for` has succeeded (""
    when the Plan was read from a BT.CPP XML, which does not say)."""

    flag: str
    waits_for: str = ""


class _SetsFlags:
    flags: tuple[str, ...]
    value: ClassVar[bool]

    @property
    def script(self) -> str:
        """What it does, as a BT.CPP script: `done_a := true; done_b := true`."""
        return flag_script(self.flags, self.value)


@dataclass(frozen=True)
class Signal(_SetsFlags):
    """Sets `flags` to true: follows the step they stand for."""

    flags: tuple[str, ...]
    value: ClassVar[bool] = True


@dataclass(frozen=True)
class Clear(_SetsFlags):
    """Sets `flags` to false: the first child of a recipe's body, so a
    retried sub-recipe starts clear."""

    flags: tuple[str, ...]
    value: ClassVar[bool] = False


# A node of a recipe's order; every tree emitter matches on these classes, and
# tests/test_plan.py checks each emitter handles every one of them.
Block = Perform | Timeout | Retry | Sequence | Parallel | Chains | Wait | Signal | Clear
BLOCKS: tuple[type, ...] = typing.get_args(Block)
Composite = Sequence | Parallel | Chains  # the blocks that become a tree's composites


def _joined(children: tuple[Block, ...]) -> tuple[Block, ...]:
    """The chains of a Chains block inside a parallel one join it directly
    (one parallel composite less, the same order)."""
    out: list[Block] = []
    for c in children:
        out.extend(c.children if isinstance(c, Chains) else (c,))
    return tuple(out)


def step_block(sp: StepPlan) -> Perform | Timeout | Retry:
    """The block of a step, decorated as it asks: inside a Timeout when it has
    a timeout, inside a Retry when it has more than one attempt (Retry outside
    Timeout). An abstract step gets neither: running it is refused anyway."""
    block: Perform | Timeout | Retry = Perform(sp)
    if sp.recipe is None and sp.grounding.primitive is None:
        return block
    if sp.timeout is not None:
        block = Timeout(block, sp.timeout)
    if sp.attempts > 1:
        block = Retry(block, sp.attempts)
    return block


def step_of(block: Block) -> StepPlan | None:
    """The step a Perform, or a Retry or Timeout around one, performs; None for
    composites and flag blocks."""
    match block:
        case Perform(step=sp):
            return sp
        case Retry() | Timeout():
            return block.step
        case _:
            return None


def flag_script(flags: tuple[str, ...], value: bool) -> str:
    """The BT.CPP script that sets `flags` to `value`: `done_a := true; done_b := true`."""
    word = "true" if value else "false"
    return "; ".join(f"{f} := {word}" for f in flags)


@dataclass(frozen=True)
class RecipePlan:
    """A planned recipe: its grounded `steps` (in the recipe's step order),
    its order as a `body` block, and `added`, the serialised pairs a user is
    told about: (before, after, shared resources), by step name."""

    recipe: Recipe
    body: Block
    steps: tuple[StepPlan, ...] = ()
    added: tuple[tuple[str, str, str], ...] = ()

    @property
    def name(self) -> str:
        return self.recipe.name

    @property
    def root(self) -> Composite:
        """The body as the root composite of the recipe's (sub)tree: a lone
        step is a sequence of one."""
        body = self.body
        return body if isinstance(body, (Sequence, Parallel, Chains)) else Sequence((body,))


def _role(d: Designator) -> str:
    return local_name(d.role)


def _group(params) -> dict[str, tuple[Designator, ...]]:
    out: dict[str, list[Designator]] = {}
    for d in params:
        out.setdefault(_role(d), []).append(d)
    return {r: tuple(sorted(ds, key=lambda d: (d.value, d.kind))) for r, ds in sorted(out.items())}


# Literal parameters (or hints) that ask the compiler for decorators rather
# than telling the primitive anything: `:timeout value 30.0`, `:attempts value 3`.
DIRECTIVES = {"attempts": ("attempts", "maxAttempts"), "timeout": ("timeout",)}
DIRECTIVE_ROLES = {n for names in DIRECTIVES.values() for n in names}


def _hint_number(step: Step, names: tuple[str, ...]) -> float | None:
    values = [v for p, v in step.hints if local_name(p) in names]
    values += [d.value for d in step.parameters if d.kind == "literal" and local_name(d.role) in names]
    for value in values:
        try:
            return float(value)
        except ValueError:
            continue
    return None


class _Planner:
    def __init__(self, reporter: Reporter, registry: Registry):
        self.reporter = reporter
        self.registry = registry

    def recipe(self, recipe: Recipe, prefix: str, inherited: dict, stack: tuple[str, ...]) -> RecipePlan:
        if recipe.iri in stack:
            chain = " -> ".join(local_name(i) for i in (*stack, recipe.iri))
            self.reporter.error("E0403", f"recipe {recipe.name} contains itself ({chain}); it cannot be expanded",
                                recipe.span)
            raise Abort()
        context = dict(inherited)
        context.update(_group(recipe.parameters))
        steps = tuple(self.step(s, prefix, context, (*stack, recipe.iri)) for s in recipe.steps)
        body, added = self.order(recipe, steps)
        return RecipePlan(recipe, body, steps, added)

    def step(self, step: Step, prefix: str, context: dict, stack) -> StepPlan:
        path = f"{prefix}/{step.name}" if prefix else step.name
        own = _group(d for d in step.parameters if local_name(d.role) not in DIRECTIVE_ROLES)
        attempts = _hint_number(step, DIRECTIVES["attempts"])
        timeout = _hint_number(step, DIRECTIVES["timeout"])
        if step.recipe is not None:
            inner = dict(context)
            inner.update(own)
            sub = self.recipe(step.recipe, path, inner, stack)
            res = sorted({r for s in sub.steps for r in s.resources})
            return StepPlan(step, path, Grounding(None), own, tuple(res), sub, int(attempts or 1), timeout)
        g = self.registry.ground(step)
        if g.primitive is None:
            chain = " <- ".join(local_name(c) for c in (step.iri, *step.ancestors))
            self.reporter.warning(
                "W0401", f"step {step.name} has no primitive and no sub-recipe; it compiles to an abstract action",
                step.span, notes=(f"its classes: {chain}",
                                  "add a rule to compiler.primitives (Registry.add_rule) or a "
                                  "roboearth:providedByMotionPrimitive annotation; running this tree is an error"))
            return StepPlan(step, path, g, own, ())
        prim = g.primitive
        if g.conflict is not None:
            self.reporter.note(
                "N0402", f"step {step.name}: the ontology says providedByMotionPrimitive \"{g.conflict}\", "
                f"but {local_name(g.via or '')} is performed by {prim.name}; using {prim.name}", step.span)
        designators = dict(own)
        devices = {d.value for r in COMMON_ROLES for d in own.get(r, ())}
        for role in prim.required:
            # A leaf takes what its enclosing step or recipe says it acts on
            # (the grasp of GraspBottle closes on the bottle of GraspBottle),
            # but never the device it acts with (serve_drink.owl swaps them).
            inherited = without_devices(context.get(role, ()), devices, key=lambda d: d.value)
            if role not in designators and inherited:
                designators[role] = inherited
        designators = dict(sorted(designators.items()))
        missing = [r for r in prim.required if r not in designators]
        if missing:
            self.reporter.warning(
                "W0402", f"step {step.name} ({prim.name}) has no {' or '.join(missing)} designator", step.span,
                notes=(f"{prim.name} needs {', '.join(prim.required)}; the backend will have to choose",))
        return StepPlan(step, path, g, designators, resources_for(prim, step.parameters),
                        attempts=int(attempts or prim.attempts),
                        timeout=timeout if timeout is not None else prim.timeout)

    def order(self, recipe: Recipe, steps: tuple[StepPlan, ...]) -> tuple[Block, tuple[tuple[str, str, str], ...]]:
        n = len(steps)
        index = {s.step.iri: i for i, s in enumerate(steps)}
        seen: dict[str, str] = {}
        for s in steps:
            if s.name in seen:
                self.reporter.warning("W0403", f"recipe {recipe.name} has two steps named {s.name} "
                                      f"({seen[s.name]} and {s.step.iri}); the tree's node names "
                                      "cannot tell them apart", s.step.span)
            seen.setdefault(s.name, s.step.iri)
        edges = {(index.get(o.before), index.get(o.after)) for o in recipe.orderings}
        linear = None
        if not any(a is None or b is None or a == b for a, b in edges):
            linear = po.topological_order(n, edges)
        if linear is None:
            # Only a recipe that skipped checks.py gets here: refuse it as the checks would.
            check_ordering(recipe, self.reporter)
            raise Abort()
        added = _serialise(steps, linear, edges)
        final = po.Poset.of(n, edges | {(a, b) for a, b, _ in added})
        shown = []
        if added:
            stated = po.closure(n, edges)
            reduced = set(final.covering)
            shown = [(a, b, r) for a, b, r in added if not (stated[a] >> b) & 1 and (a, b) in reduced]
        told = tuple((steps[a].name, steps[b].name, r) for a, b, r in shown)
        if shown:
            pairs = "; ".join(f"{x} before {y} ({r})" for x, y, r in told[:8])
            more = f"; and {len(shown) - 8} more" if len(shown) > 8 else ""
            self.reporter.note("N0401", f"unordered steps of {recipe.name} that need the same resource are "
                               f"serialised: {pairs}{more}", recipe.span)
        tree = final.decompose()
        prime = _first_chains(tree)
        if prime is not None:
            members = set(prime.steps())
            names = ", ".join(steps[v].name for v in linear if v in members)
            self.reporter.note("N0403", f"the order of recipe {recipe.name} is not series-parallel; steps {names} "
                               "run as parallel chains that wait for their predecessors (blackboard flags)", recipe.span)
        flags = _flags(tree, steps)
        body = _block(tree, steps, flags)
        if flags:
            clear = Clear(tuple(flags.values()))
            body = Sequence((clear, *(body.children if isinstance(body, Sequence) else (body,))))
        return body, told


def _serialise(steps: tuple[StepPlan, ...], linear: list[int], edges) -> list[tuple[int, int, str]]:
    """Edges that put the users of each resource one after another, in the
    recipe's canonical linear extension (so no cycle can appear). "arm"
    (unsided) clashes with "arm:left" and "arm:right", which do not clash."""
    by_kind: dict[str, dict[str, list[int]]] = {}
    for pos, i in enumerate(linear):
        for r in steps[i].resources:
            kind, _, side = r.partition(":")
            by_kind.setdefault(kind, {}).setdefault(side, []).append(pos)
    out: dict[tuple[int, int], str] = {}
    for kind, sides in sorted(by_kind.items()):
        unsided = sides.get("", [])
        groups = [sorted(set(unsided) | set(v)) for s, v in sorted(sides.items()) if s] or [unsided]
        for group in groups:
            for p, q in zip(group, group[1:]):
                a, b = linear[p], linear[q]
                if (a, b) not in edges and (a, b) not in out:
                    out[(a, b)] = ", ".join(conflicts(steps[a].resources, steps[b].resources))
    return [(a, b, r) for (a, b), r in sorted(out.items())]


def _first_chains(tree: po.Decomposition) -> po.Decomposition | None:
    """The first block that is not series-parallel, in tree order."""
    if tree.kind == "chains":
        return tree
    return next((found for c in tree.children if (found := _first_chains(c)) is not None), None)


def _flags(tree: po.Decomposition, steps: tuple[StepPlan, ...]) -> dict[int, str]:
    """A flag for every step another chain waits for, in tree order: `done_`
    and its name as a script identifier (BT.CPP's: letters, digits, `_`),
    numbered when two would be the same."""
    out: dict[int, str] = {}
    taken: set[str] = set()

    def visit(t: po.Decomposition) -> None:
        for c in t.children:
            for u in c.waits:
                if u not in out:
                    base = "done_" + re.sub(r"[^A-Za-z0-9_]", "_", steps[u].name)
                    flag, k = base, 1
                    while flag in taken:
                        k += 1
                        flag = f"{base}_{k}"
                    out[u] = flag
                    taken.add(flag)
            visit(c)

    visit(tree)
    return out


def _block(tree: po.Decomposition, steps: tuple[StepPlan, ...], flags: dict[int, str]) -> Block:
    if tree.kind == "step":
        return step_block(steps[tree.step])  # type: ignore[index]
    if tree.kind == "chains":
        chains = []
        for chain in tree.children:
            items: list[Block] = []
            for s in chain.children:
                items.extend(Wait(flags[u], steps[u].name) for u in s.waits)
                items.append(step_block(steps[s.step]))  # type: ignore[index]
                if s.step in flags:
                    items.append(Signal((flags[s.step],)))  # type: ignore[index]
            chains.append(Sequence(tuple(items)))
        return Chains(tuple(chains), tuple((steps[a].name, steps[b].name) for a, b in tree.orders))
    children = tuple(_block(c, steps, flags) for c in tree.children)
    return Sequence(children) if tree.kind == "series" else Parallel(children)


def performed_steps(plan: RecipePlan) -> list[StepPlan]:
    """The steps a primitive performs or none does (abstract), sub-recipes
    expanded, in step order."""
    out: list[StepPlan] = []
    for sp in plan.steps:
        out.extend(performed_steps(sp.recipe) if sp.recipe is not None else (sp,))
    return out


def refuse_unsimulated(plan: RecipePlan, reporter: Reporter) -> bool:
    """Before a run in the simulation: E0408 for each primitive the plan uses
    that its declaration says the simulation does not perform, at its first
    step, naming every step that uses it. True when there is one."""
    unsimulated: dict[str, list[StepPlan]] = {}
    for sp in performed_steps(plan):
        prim = sp.grounding.primitive
        if prim is not None and not prim.simulated:
            unsimulated.setdefault(prim.name, []).append(sp)
    for name, steps in unsimulated.items():
        prim = steps[0].grounding.primitive
        paths = ", ".join(sp.path for sp in steps)
        reporter.error("E0408", f"cannot run {plan.name} in the simulation: it does not perform {name} "
                       f"(step{'s' if len(steps) > 1 else ''} {paths})", steps[0].step.span,
                       notes=(f"{name}: {prim.unavailable_in_simulation}",  # type: ignore[union-attr]
                              "--dry-run ticks the tree without physics"))
    return bool(unsimulated)


def plan_recipe(recipe: Recipe, reporter: Reporter, registry: Registry | None = None) -> RecipePlan:
    """Ground and order a recipe and its sub-recipes. Raises Abort on errors."""
    return _Planner(reporter, registry or DEFAULT).recipe(recipe, "", {}, ())
