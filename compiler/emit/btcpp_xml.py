"""Plan -> BehaviorTree.CPP v4 XML (`--emit xml`).

`tree_xml` writes what Groot2 loads: `<root BTCPP_format="4"
main_tree_to_execute="Recipe">`, one `<BehaviorTree ID>` per recipe (its
local name) used through `<SubTree ID>`, `name=` the step's local name on
every node of a step, primitives as action nodes whose ports carry the
designators (local names; several joined by `;`), `<WaitFor steps="A;B"/>`
for synchronisation, and a `<TreeNodesModel>` declaring every non-builtin
node with its ports: a primitive's ports and description are its
declaration in compiler/primitives.py. `Timeout msec` counts simulated time
here. The nodes are those emit/bt.py builds from the same Plan.
"""
from __future__ import annotations

from xml.sax.saxutils import quoteattr

from ..ir import Designator, local_name
from ..plan import Block, RecipePlan, StepPlan
from ..primitives import COMMON_ROLES, Primitive


class _Writer:
    def __init__(self):
        self.trees: dict[str, list[str]] = {}  # ID -> lines, in order of first use
        self.ids: dict[str, str] = {}  # recipe IRI -> BehaviorTree ID
        self.models: dict[str, set[str]] = {}  # node ID -> its ports
        self.declared: dict[str, Primitive] = {}

    def tree_id(self, plan: RecipePlan) -> str:
        if plan.recipe.iri in self.ids:
            return self.ids[plan.recipe.iri]
        taken = set(self.ids.values())
        candidate, k = plan.name, 1
        while candidate in taken:
            k += 1
            candidate = f"{plan.name}_{k}"
        self.ids[plan.recipe.iri] = candidate
        return candidate

    def define(self, plan: RecipePlan) -> str:
        tid = self.tree_id(plan)
        if tid not in self.trees:
            self.trees[tid] = []  # reserve before recursing: sub-recipes come after
            lines: list[str] = []
            self.composite(plan.root, 2, lines, plan.name)
            self.trees[tid] = lines
        return tid

    def element(self, tag: str, attrs: list[tuple[str, str]], depth: int, out: list[str], children=()) -> None:
        """`<tag ...>` with `children` (callables writing at depth + 1), or `<tag .../>`."""
        pad = "  " * depth
        text = "".join(f" {k}={quoteattr(v)}" for k, v in attrs)
        if not children:
            out.append(f"{pad}<{tag}{text}/>")
            return
        out.append(f"{pad}<{tag}{text}>")
        for child in children:
            child(depth + 1, out)
        out.append(f"{pad}</{tag}>")

    def composite(self, block: Block, depth: int, out: list[str], name: str) -> None:
        kids = [lambda d, o, c=c: self.block(c, d, o) for c in block.tree_children()]
        if block.parallel:
            attrs = [("failure_count", "1"), ("success_count", "-1")]
            self.element("Parallel", ([("name", name)] if name != "Parallel" else []) + attrs, depth, out, kids)
        else:
            self.element("Sequence", [("name", name)] if name != "Sequence" else [], depth, out, kids)

    def block(self, block: Block, depth: int, out: list[str]) -> None:
        if block.kind == "step":
            self.step(block.step, depth, out)  # type: ignore[arg-type]
        elif block.kind == "wait":
            self.models.setdefault("WaitFor", set()).add("steps")
            self.element("WaitFor", [("steps", ";".join(block.waits))], depth, out)
        else:
            self.composite(block, depth, out, "Parallel" if block.parallel else "Sequence")

    def step(self, sp: StepPlan, depth: int, out: list[str]) -> None:
        prim = sp.grounding.primitive
        if sp.recipe is None and prim is None:  # an abstract action gets no decorators
            self.models.setdefault("AbstractAction", set()).add("action_class")
            self.element("AbstractAction", [("name", sp.name), ("action_class", local_name(sp.step.iri))], depth, out)
            return

        def inner(d: int, o: list[str]) -> None:
            if sp.recipe is not None:
                tid = self.define(sp.recipe)
                o.append(f"{'  ' * d}<SubTree ID={quoteattr(tid)} name={quoteattr(sp.name)}/>")
                return
            designators = sorted(sp.designators.items())
            self.declared[prim.name] = prim
            self.models.setdefault(prim.name, set()).update(r for r, _ in designators)
            self.element(prim.name, [("name", sp.name)] + [(r, ";".join(_port(x) for x in ds))
                                                           for r, ds in designators], d, o)

        timed = inner
        if sp.timeout is not None:
            msec = str(round(float(sp.timeout) * 1000))

            def timed(d: int, o: list[str]) -> None:
                self.element("Timeout", [("name", sp.name), ("msec", msec)], d, o, [inner])
        if sp.attempts > 1:
            self.element("RetryUntilSuccessful", [("name", sp.name), ("num_attempts", str(sp.attempts))],
                         depth, out, [timed])
        else:
            timed(depth, out)


def _port(d: Designator) -> str:
    return local_name(d.value) if d.kind in ("individual", "class") else d.value


def tree_xml(plan: RecipePlan) -> str:
    """The BT.CPP v4 XML of a planned recipe."""
    w = _Writer()
    main = w.define(plan)
    out = ['<?xml version="1.0" encoding="UTF-8"?>',
           f'<root BTCPP_format="4" main_tree_to_execute={quoteattr(main)}>']
    for tid, lines in w.trees.items():
        out.append(f"  <BehaviorTree ID={quoteattr(tid)}>")
        out.extend(lines)
        out.append("  </BehaviorTree>")
    out.append("  <TreeNodesModel>")
    for tag in sorted(w.models):
        ports = set(w.models[tag])
        prim = w.declared.get(tag)
        if prim is not None:
            ports.update(prim.roles)
            ports.update(COMMON_ROLES)
            doc = f" description={quoteattr(prim.doc)}"
        else:
            doc = ""
        out.append(f"    <Action ID={quoteattr(tag)}{doc}>")
        for port in sorted(ports):
            out.append(f"      <input_port name={quoteattr(port)}/>")
        out.append("    </Action>")
    out.append("  </TreeNodesModel>")
    out.append("</root>")
    return "\n".join(out) + "\n"


def emit_xml(session) -> str:
    """`--emit xml`."""
    return tree_xml(session.plan)
