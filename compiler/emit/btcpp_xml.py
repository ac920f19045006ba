"""Plan -> BehaviorTree.CPP v4 XML (`--emit xml`).

`tree_xml` writes what BT.CPP 4 runs and Groot2 opens: `<root BTCPP_format="4"
main_tree_to_execute="Recipe">`, one `<BehaviorTree ID>` per recipe (its
local name) used through `<SubTree ID>`, `name=` the step's local name on
every node of a step, and primitives as action nodes by their CamelCase node
ID (`<MoveBase>`), whose ports carry the designators (see `designator_port`).

Only BT.CPP's builtin nodes order the steps (Sequence, Parallel, Script,
Precondition, AlwaysSuccess, RetryUntilSuccessful, Timeout), so a user
implements the primitives and nothing else. An order that is not
series-parallel is synchronised through blackboard flags: the recipe's tree
starts with `<Script code="done_b := false"/>`, a step others wait for is
followed by `<Script code="done_b := true"/>`, and a waiting step is preceded
by `<Precondition if="done_b" else="RUNNING"><AlwaysSuccess/></Precondition>`,
which stays RUNNING until the flag is set. A SubTree has a blackboard of its
own in BT.CPP, so its flags are its own.

The `<TreeNodesModel>` declares every primitive used, as BT.CPP's own
writer (`writeTreeNodesModelXML`) does: its ports with `type=` and a
description as text, its description in `<MetadataFields>`. `Timeout msec`
counts wall-clock time in BT.CPP and simulated time in recompile's runtime
(see compiler/primitives.py for why the values suit both). The nodes are those
emit/bt.py builds from the same Plan; btcpp_reader.py reads them back.
"""
from __future__ import annotations

from typing import assert_never
from xml.sax.saxutils import escape, quoteattr

from ..ir import Designator, local_name
from ..namespaces import KNOWROB
from ..plan import (Block, Chains, Clear, Composite, Parallel, Perform, RecipePlan, Retry, Sequence, Signal,
                    StepPlan, Timeout, Wait)
from ..primitives import COMMON_ROLES, ROLES, UNKNOWN_ROLE, Primitive

ABSTRACT = "AbstractAction"  # the node of a step no primitive performs
ABSTRACT_DOC = "a step no primitive performs: the tree cannot run until it is replaced"


class _Writer:
    def __init__(self):
        self.trees: dict[str, list[str]] = {}  # ID -> lines, in order of first use
        self.ids: dict[str, str] = {}  # recipe IRI -> BehaviorTree ID
        self.models: dict[str, set[str]] = {}  # node ID -> its ports
        self.declared: dict[str, Primitive] = {}  # node ID -> primitive
        self.classes: dict[str, tuple[str, ...]] = {}  # ID -> the recipe's action classes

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
            self.classes[tid] = plan.recipe.action_classes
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

    def composite(self, block: Composite, depth: int, out: list[str], name: str) -> None:
        kids = [lambda d, o, c=c: self.block(c, d, o) for c in block.tree_children()]
        if block.parallel:
            attrs = [("failure_count", "1"), ("success_count", "-1")]
            self.element("Parallel", ([("name", name)] if name != "Parallel" else []) + attrs, depth, out, kids)
        else:
            self.element("Sequence", [("name", name)] if name != "Sequence" else [], depth, out, kids)

    def block(self, block: Block, depth: int, out: list[str]) -> None:
        match block:
            case Perform(step=sp):
                self.step(sp, depth, out)
            case Timeout(child=child, seconds=seconds):
                self.element("Timeout", [("name", block.step.name), ("msec", str(round(float(seconds) * 1000)))],
                             depth, out, [lambda d, o: self.block(child, d, o)])
            case Retry(child=child, attempts=attempts):
                self.element("RetryUntilSuccessful", [("name", block.step.name), ("num_attempts", str(attempts))],
                             depth, out, [lambda d, o: self.block(child, d, o)])
            case Wait(flag=flag):
                self.element("Precondition", [("if", flag), ("else", "RUNNING")], depth, out,
                             [lambda d, o: self.element("AlwaysSuccess", [], d, o)])
            case Signal() | Clear():
                self.element("Script", [("code", block.script)], depth, out)
            case Sequence() | Parallel() | Chains():
                self.composite(block, depth, out, "Parallel" if block.parallel else "Sequence")
            case _:
                assert_never(block)

    def step(self, sp: StepPlan, depth: int, out: list[str]) -> None:
        prim = sp.grounding.primitive
        if sp.recipe is not None:
            tid = self.define(sp.recipe)
            out.append(f"{'  ' * depth}<SubTree ID={quoteattr(tid)} name={quoteattr(sp.name)}/>")
        elif prim is None:
            self.models.setdefault(ABSTRACT, set()).add("action_class")
            self.element(ABSTRACT, [("name", sp.name), ("action_class", local_name(sp.step.iri))], depth, out)
        else:
            designators = sorted(sp.designators.items())
            self.declared[prim.bt_id] = prim
            self.models.setdefault(prim.bt_id, set()).update(r for r, _ in designators)
            self.element(prim.bt_id, [("name", sp.name)] + [(r, designator_port(ds)) for r, ds in designators],
                         depth, out)


def designator_port(ds: tuple[Designator, ...]) -> str:
    """A port value: each designator's local name, then its facts as `: relation
    object, ...` (`robotPose-grasping1: inReachOf bottle1`), so the XML says
    where a location is without the ontology; several designators joined by `;`."""
    out = []
    for d in ds:
        text = local_name(d.value) if d.kind in ("individual", "class") else d.value
        facts = [f"{local_name(p)} {local_name(o)}" for p, o in d.facts if _plain(local_name(o))]
        out.append(f"{text}: {', '.join(facts)}" if facts else text)
    return ";".join(out)


def _plain(name: str) -> bool:
    # a fact whose object would not read back (a literal with separators in it) is left out
    return bool(name) and not any(c in name for c in " ,;:")


def _model(tag: str, ports: set[str], prim: Primitive | None) -> list[str]:
    """A node's `<Action>` model, as BT.CPP's writeTreeNodesModelXML writes it."""
    out = [f"    <Action ID={quoteattr(tag)}>"]
    for port in sorted(ports):
        role = ROLES.get(port, UNKNOWN_ROLE) if prim is not None else UNKNOWN_ROLE
        doc = role.doc if prim is not None else "the class of the step"
        head = f"      <input_port name={quoteattr(port)} type={quoteattr(role.type)}"
        out.append(f"{head}>{escape(doc)}</input_port>" if doc else f"{head}/>")
    description = prim.doc if prim is not None else ABSTRACT_DOC
    out += ["      <MetadataFields>", f"        <Metadata description={quoteattr(description)}/>",
            "      </MetadataFields>", "    </Action>"]
    return out


def class_token(iri: str) -> str:
    """How an action class is written in the XML: a KnowRob class by its local
    name (`GraspingSomething`), any other by its IRI (btcpp_reader.py `class_iri`)."""
    return iri[len(KNOWROB):] if iri.startswith(KNOWROB) and "#" not in iri[len(KNOWROB):] else iri


def tree_xml(plan: RecipePlan) -> str:
    """The BT.CPP v4 XML of a planned recipe."""
    w = _Writer()
    main = w.define(plan)
    out = ['<?xml version="1.0" encoding="UTF-8"?>',
           f'<root BTCPP_format="4" main_tree_to_execute={quoteattr(main)}>']
    for tid, lines in w.trees.items():
        # The recipe's action classes, which matching against a robot needs and the
        # steps inside do not give (a sub-recipe's GraspingSomething needs recognition).
        classes = " ".join(class_token(c) for c in w.classes.get(tid, ()))
        extra = f" action_class={quoteattr(classes)}" if classes else ""
        out.append(f"  <BehaviorTree ID={quoteattr(tid)}{extra}>")
        out.extend(lines)
        out.append("  </BehaviorTree>")
    out.append("  <TreeNodesModel>")
    for tag in sorted(w.models):
        prim = w.declared.get(tag)
        ports = set(w.models[tag])
        if prim is not None:
            ports.update(prim.roles)
            ports.update(COMMON_ROLES)
        out.extend(_model(tag, ports, prim))
    out.append("  </TreeNodesModel>")
    out.append("</root>")
    return "\n".join(out) + "\n"


def emit_xml(plan: RecipePlan) -> str:
    """`--emit xml`."""
    return tree_xml(plan)
