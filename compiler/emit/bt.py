"""Recipe IR -> behaviour tree (py_trees), in two steps.

1. `plan_recipe` grounds every step (primitive, sub-recipe or abstract),
   serialises unordered steps that need the same robot resource, and turns
   the order into a `Plan`: nested `seq` / `par` where the order is
   series-parallel, and, where it is not (an N: a<c, b<c, b<d), a `sync`
   block of parallel chains whose WaitFor nodes wait for the named steps
   (PlanSys2's WaitAction idea), so the tree adds no order the recipe does
   not state. The Plan is what every output (py_trees, CPL) is made from.
2. `build_tree` makes py_trees behaviours of the Plan: Sequence(memory=True),
   Parallel(SuccessOnAll), runtime.leaves.PrimitiveAction / WaitFor /
   AbstractAction, and Retry / SimTimeout where the primitive or the step
   asks for them. Each sub-recipe is a subtree rooted at a composite named
   after its step.

`render_tree` prints a tree as text (`--emit tree`), from the behaviours
alone, so a tree loaded back from XML prints the same.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import py_trees
from py_trees.common import ParallelPolicy

from .. import order as po
from ..diagnostics import Abort, Reporter
from ..ir import Designator, Recipe, Step, local_name
from ..primitives import COMMON_ROLES, DEFAULT, Grounding, Registry, conflicts, resources_for

# --- the plan -----------------------------------------------------------------


@dataclass
class StepPlan:
    """A grounded step: performed by `grounding.primitive`, expanded by
    `recipe` (a sub-recipe), or neither (abstract)."""

    step: Step
    path: str
    grounding: Grounding
    designators: dict[str, tuple[Designator, ...]]
    resources: tuple[str, ...]
    recipe: "RecipePlan | None" = None
    attempts: int = 1
    timeout: float | None = None

    @property
    def name(self) -> str:
        return self.step.name


@dataclass(frozen=True)
class Plan:
    """`kind`: "step" (`step` set), "seq", "par", "wait" (`waits` set) or
    "sync" (children are chains; `orders` the covering pairs it realises)."""

    kind: str
    children: tuple["Plan", ...] = ()
    step: StepPlan | None = None
    waits: tuple[str, ...] = ()
    orders: tuple[tuple[str, str], ...] = ()


@dataclass
class RecipePlan:
    recipe: Recipe
    body: Plan
    steps: list[StepPlan] = field(default_factory=list)
    added: tuple[tuple[str, str, str], ...] = ()  # (before, after, resource) serialised pairs

    @property
    def name(self) -> str:
        return self.recipe.name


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
        steps = [self.step(s, prefix, context, (*stack, recipe.iri)) for s in recipe.steps]
        plan = RecipePlan(recipe, Plan("seq"), steps)
        self.order(plan)
        return plan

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
            return StepPlan(step, path, Grounding(None), own, tuple(res), sub,
                            int(attempts or 1), timeout)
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
            inherited = tuple(d for d in context.get(role, ()) if d.value not in devices)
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

    def order(self, plan: RecipePlan) -> None:
        recipe = plan.recipe
        n = len(plan.steps)
        index = {s.step.iri: i for i, s in enumerate(plan.steps)}
        seen: dict[str, str] = {}
        for s in plan.steps:
            if s.name in seen:
                self.reporter.warning("W0403", f"recipe {recipe.name} has two steps named {s.name} "
                                      f"({seen[s.name]} and {s.step.iri}); the tree's names and WaitFor nodes "
                                      "cannot tell them apart", s.step.span)
            seen.setdefault(s.name, s.step.iri)
        edges = set()
        for o in recipe.orderings:
            bad = [x for x in (o.before, o.after) if x not in index]
            if bad:
                self.reporter.error("E0401", f"ordering {local_name(o.constraint)} of recipe {recipe.name} names "
                                    f"{local_name(bad[0])}, which is not a step of the recipe", o.span or recipe.span)
                continue
            edges.add((index[o.before], index[o.after]))
        linear = po.topological_order(n, edges)
        if linear is None:
            for cyc in po.cycles(n, edges):
                names = " -> ".join(plan.steps[i].name for i in (*cyc, cyc[0]))
                self.reporter.error("E0402", f"the ordering constraints of recipe {recipe.name} form a cycle: "
                                    f"{names}", recipe.span)
        if self.reporter.has_errors:
            raise Abort()
        added = _serialise(plan.steps, linear, edges)
        final = edges | {(a, b) for a, b, _ in added}
        up = po.closure(n, final)
        reduced = _reduction(n, final, up)
        shown = []
        if added:
            stated = po.closure(n, edges)
            shown = [(a, b, r) for a, b, r in added if not (stated[a] >> b) & 1 and (a, b) in reduced]
        plan.added = tuple((plan.steps[a].name, plan.steps[b].name, r) for a, b, r in shown)
        if shown:
            pairs = "; ".join(f"{x} before {y} ({r})" for x, y, r in plan.added[:8])
            more = f"; and {len(shown) - 8} more" if len(shown) > 8 else ""
            self.reporter.note("N0401", f"unordered steps of {recipe.name} that need the same resource are "
                               f"serialised: {pairs}{more}", recipe.span)
        down = po.closure(n, [(b, a) for a, b in final])  # predecessors: the closure of the reversed order
        covering: list[list[int]] = [[] for _ in range(n)]
        for a, b in sorted(reduced):
            covering[b].append(a)
        plan.body = _Decomposer(plan.steps, up, down, covering, linear, self.reporter, recipe).run()


def _reduction(n: int, edges, up: list[int]) -> set[tuple[int, int]]:
    """The covering pairs, given the closure `up` (order.reduction recomputes it)."""
    succ: list[list[int]] = [[] for _ in range(n)]
    for a, b in edges:
        succ[a].append(b)
    out = set()
    for a in range(n):
        covered = 0
        for b in succ[a]:
            covered |= up[b]
        out.update((a, b) for b in succ[a] if not (covered >> b) & 1)
    return out


def _serialise(steps: list[StepPlan], linear: list[int], edges) -> list[tuple[int, int, str]]:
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


def _bits(mask: int) -> list[int]:
    """The members of a bitset, smallest first (one pass over its binary text,
    not one big-int operation per member: masks hold up to 10,000 steps)."""
    if mask & (mask - 1) == 0:
        return [mask.bit_length() - 1] if mask else []
    text = bin(mask)[:1:-1]
    out, i = [], text.find("1")
    while i >= 0:
        out.append(i)
        i = text.find("1", i + 1)
    return out


class _Decomposer:
    """Series-parallel decomposition of an order given as closure bitsets;
    blocks that are neither (prime) become `sync` chains."""

    def __init__(self, steps, up: list[int], down: list[int], covering: list[list[int]], linear: list[int],
                 reporter: Reporter, recipe: Recipe):
        self.steps, self.up, self.down, self.reporter, self.recipe = steps, up, down, reporter, recipe
        self.covering = covering  # immediate predecessors (the transitive reduction)
        n = len(steps)
        self.pos = [0] * n
        for p, i in enumerate(linear):
            self.pos[i] = p
        self.comparable = [up[i] | self.down[i] for i in range(n)]
        self.reported = False

    def run(self) -> Plan:
        n = len(self.steps)
        if n == 0:
            return Plan("seq")
        return self.block((1 << n) - 1)

    def first(self, mask: int) -> int:
        return min(self.pos[v] for v in _bits(mask))

    def block(self, nodes: int) -> Plan:
        if nodes & (nodes - 1) == 0:
            return Plan("step", step=self.steps[nodes.bit_length() - 1])
        parts = po.components(nodes, lambda v: self.comparable[v])
        if len(parts) > 1:
            parts.sort(key=self.first)
            return Plan("par", tuple(self.block(p) for p in parts))
        parts = po.components(nodes, lambda v: nodes & ~self.comparable[v] & ~(1 << v))
        if len(parts) > 1:
            parts.sort(key=lambda p: (self.down[(p & -p).bit_length() - 1] & nodes).bit_count())
            kids = []
            for p in parts:
                k = self.block(p)
                kids.extend(k.children if k.kind == "seq" else (k,))
            return Plan("seq", tuple(kids))
        return self.sync(nodes)

    def sync(self, nodes: int) -> Plan:
        """Chains along the order; each step waits for its immediate
        predecessors other than the one before it in its chain."""
        members = sorted(_bits(nodes), key=lambda v: self.pos[v])
        if not self.reported:
            self.reported = True
            self.reporter.note("N0403", f"the order of recipe {self.recipe.name} is not series-parallel; "
                               f"steps {', '.join(self.steps[v].name for v in members)} run as parallel chains "
                               "that wait for their predecessors (WaitFor)", self.recipe.span)
        chains: list[list[int]] = []
        tail_of: dict[int, int] = {}  # step -> chain whose last step it is
        items: dict[int, list[Plan]] = {}
        orders = []
        for v in members:
            # Blocks are modules of the order, so its covering pairs inside a
            # block are the block's own.
            immediate = sorted((u for u in self.covering[v] if (nodes >> u) & 1), key=lambda u: self.pos[u])
            orders.extend((self.steps[u].name, self.steps[v].name) for u in immediate)
            via = next((u for u in immediate if u in tail_of), None)
            if via is None:
                chains.append([])
                c = len(chains) - 1
            else:
                c = tail_of.pop(via)
            waits = [self.steps[u].name for u in immediate if u != via]
            plans = [Plan("wait", waits=tuple(waits))] if waits else []
            plans.append(Plan("step", step=self.steps[v]))
            chains[c].append(v)
            items.setdefault(c, []).extend(plans)
            tail_of[v] = c
        kids = tuple(Plan("seq", tuple(items[c])) for c in range(len(chains)))
        return Plan("sync", kids, orders=tuple(orders))


def plan_recipe(recipe: Recipe, reporter: Reporter, registry: Registry | None = None) -> RecipePlan:
    """Ground and order a recipe (and its sub-recipes). Raises Abort on errors."""
    return _Planner(reporter, registry or DEFAULT).recipe(recipe, "", {}, ())


# --- py_trees -----------------------------------------------------------------


def _composite(kind: str, name: str, children) -> py_trees.behaviour.Behaviour:
    if kind == "par":
        return py_trees.composites.Parallel(name, policy=ParallelPolicy.SuccessOnAll(), children=children)
    return py_trees.composites.Sequence(name, memory=True, children=children)


class _Builder:
    def __init__(self):
        from recompile.runtime import leaves

        self.leaves = leaves
        self.nodes: dict[str, py_trees.behaviour.Behaviour] = {}
        self.waits: list = []

    def recipe(self, plan: RecipePlan, name: str) -> py_trees.behaviour.Behaviour:
        """The subtree of a recipe, rooted at a composite called `name`."""
        saved = self.nodes, self.waits
        self.nodes, self.waits = {}, []
        body = plan.body
        if body.kind == "step":
            kind, kids = "seq", [self.node(body)]
        else:
            kind, kids = ("par" if body.kind in ("par", "sync") else "seq"), self.children(body)
        root = _composite(kind, name, kids)
        root.recipe_name = plan.name  # type: ignore[attr-defined]  # the BehaviorTree ID in XML
        root.recipe_iri = plan.recipe.iri  # type: ignore[attr-defined]
        for wait in self.waits:
            wait.watch([self.nodes[s] for s in wait.steps])
        self.nodes, self.waits = saved
        return root

    def node(self, plan: Plan) -> py_trees.behaviour.Behaviour:
        if plan.kind == "step":
            node = self.step(plan.step)
            self.nodes.setdefault(plan.step.name, node)  # as the XML loader does: the first one
            return node
        if plan.kind == "wait":
            wait = self.leaves.WaitFor(plan.waits)
            self.waits.append(wait)
            return wait
        kids = self.children(plan)
        return _composite("par" if plan.kind in ("par", "sync") else "seq",
                          "Parallel" if plan.kind in ("par", "sync") else "Sequence", kids)

    def children(self, plan: Plan) -> list:
        """A parallel's children; the chains of a sync block inside a parallel
        join it directly (one Parallel less, the same order)."""
        out = []
        for c in plan.children:
            if plan.kind in ("par", "sync") and c.kind == "sync":
                out.extend(self.node(chain) for chain in c.children)
            else:
                out.append(self.node(c))
        return out

    def step(self, sp: StepPlan) -> py_trees.behaviour.Behaviour:
        leaves = self.leaves
        if sp.recipe is not None:
            node = self.recipe(sp.recipe, sp.name)
            node.path = sp.path  # type: ignore[attr-defined]  # progress lines name sub-recipes by path
        elif sp.grounding.primitive is None:
            return leaves.AbstractAction(sp.name, sp.step.iri, sp.step.ancestors, sp.path, sp.step.span)
        else:
            node = leaves.PrimitiveAction(sp.name, sp.grounding.primitive.name, sp.designators, sp.resources,
                                          sp.path, sp.step.iri)
        if sp.timeout is not None:
            node = leaves.SimTimeout(sp.name, node, sp.timeout)
        if sp.attempts > 1:
            node = py_trees.decorators.Retry(sp.name, node, sp.attempts)
        return node


def tree_of(plan: RecipePlan) -> py_trees.trees.BehaviourTree:
    tree = py_trees.trees.BehaviourTree(_Builder().recipe(plan, plan.name))
    tree.plan = plan  # type: ignore[attr-defined]  # for the CPL emitter
    return tree


def build_tree(recipe: Recipe, reporter: Reporter, registry: Registry | None = None) -> py_trees.trees.BehaviourTree:
    """The behaviour tree of `recipe` (see the module docstring)."""
    return tree_of(plan_recipe(recipe, reporter, registry))


# --- text ---------------------------------------------------------------------


def _designator_text(ds: tuple[Designator, ...]) -> str:
    return ",".join(local_name(d.value) if d.kind in ("individual", "class") else d.value for d in ds)


def describe(node) -> str:
    """One line for a behaviour: what it is and what it is given."""
    from recompile.runtime import leaves

    if isinstance(node, leaves.PrimitiveAction):
        args = " ".join(f"{r}={_designator_text(ds)}" for r, ds in node.defaults.items())
        res = f" [{' '.join(node.resources)}]" if node.resources else ""
        return f"--> {node.name}: {node.primitive}{' ' + args if args else ''}{res}"
    if isinstance(node, leaves.AbstractAction):
        return f"--> {node.name}: ABSTRACT ({local_name(node.action_class)})"
    if isinstance(node, leaves.WaitFor):
        return f"... WaitFor {';'.join(node.steps)}"
    if isinstance(node, leaves.SimTimeout):
        return f"-^- {node.name}: Timeout {node.seconds:g} s"
    if isinstance(node, py_trees.decorators.Retry):
        return f"-^- {node.name}: Retry x{node.num_failures}"
    recipe = getattr(node, "recipe_name", None)
    kind = "[=] " if isinstance(node, py_trees.composites.Parallel) else "[-] "
    label = kind + node.name
    if recipe is not None:
        label += "  (recipe)" if recipe == node.name else f"  (recipe {recipe})"
    return label


def render_tree(root) -> str:
    """The tree as indented unicode text: `[-]` sequence, `[=]` parallel,
    `-^-` decorator, `-->` primitive, `...` wait."""
    lines: list[str] = []

    def walk(node, prefix: str, last: bool, top: bool) -> None:
        lines.append(describe(node) if top else prefix + ("└── " if last else "├── ") + describe(node))
        inner = "" if top else prefix + ("    " if last else "│   ")
        kids = node.children
        for i, child in enumerate(kids):
            walk(child, inner, i == len(kids) - 1, False)

    walk(root, "", True, True)
    return "\n".join(lines) + "\n"


def emit_tree(session) -> str:
    """`--emit tree`: the compiled tree as text."""
    return render_tree(session.tree.root)
