"""Graph -> SelfModel: the robot an SRDL description describes.

Components are found along the kinematic structure as mod_srdl's
`sub_component/2` (knowrob srdl2.pl) finds them: `subComponent` and its
sub-properties, transitively (`successorInKinematicChain`, and below it
`succeedingLink`/`succeedingJoint`, so the URDF link/joint chain is walked),
plus the base and end links of every `ComponentComposition`. Properties that
point back up the chain (`superComponent`, `predecessorInKinematicChain`,
`precedingLink`) are never followed: srdl2-comp.owl of 2013 declares
`predecessorInKinematicChain` a sub-property of `subComponent`, which would
walk chains backwards. The robot individual itself is not a component.

Bad models get diagnostics: no robot (E0601), a component cycle (E0602),
component classes no loaded ontology defines (W0603), several robots (E0604).
"""
from __future__ import annotations

from rdflib import OWL, RDF, RDFS, Graph, Literal, URIRef

from ..diagnostics import Reporter, Span
from ..ir import local_name
from .model import (BASE_LINK, COMP, COMPOSITION, END_LINK, HAS_CAPABILITY, PROVIDES_MODEL_FOR, ROBOT,
                    Component, Composition, Knowledge, SelfModel)

SUB_COMPONENT = COMP + "subComponent"
_DOWN_CORE = (SUB_COMPONENT, COMP + "successorInKinematicChain", COMP + "succeedingLink", COMP + "succeedingJoint")
_UP_CORE = (COMP + "superComponent", COMP + "predecessorInKinematicChain", COMP + "precedingLink",
            COMP + "prededingJoint")
_COMPOSITION_EDGES = (BASE_LINK, END_LINK, COMP + "linkInComposition")
_SKIP = (str(OWL), str(RDF), str(RDFS))


def _below(graph: Graph, roots: tuple[str, ...]) -> set[str]:
    """`roots` and every property declared (transitively) a sub-property of one."""
    kids: dict[str, set[str]] = {}
    for s, o in graph.subject_objects(RDFS.subPropertyOf):
        kids.setdefault(str(o), set()).add(str(s))
    out, stack = set(roots), list(roots)
    while stack:
        for k in kids.get(stack.pop(), ()):
            if k not in out:
                out.add(k)
                stack.append(k)
    return out


def part_properties(graph: Graph) -> tuple[frozenset[str], frozenset[str]]:
    """(kinematic part properties, composition link properties) of this graph's vocabulary."""
    up = _below(graph, _UP_CORE)
    down = (_below(graph, _DOWN_CORE) - up) | set(_DOWN_CORE)
    composition = _below(graph, _COMPOSITION_EDGES)
    return frozenset(down - composition), frozenset(composition)


def extract_self_model(graph: Graph, knowledge: Knowledge, path: str, reporter: Reporter,
                       spans: dict | None = None) -> SelfModel | None:
    """The one robot `graph` describes, or None after reporting why there is none."""
    spans = spans or {}
    down, comp_edges = part_properties(graph)
    edges: dict[str, set[str]] = {}
    incoming: set[str] = set()
    for p in sorted(down | comp_edges):
        for s, o in graph.subject_objects(URIRef(p)):
            if isinstance(s, URIRef) and isinstance(o, URIRef) and s != o:
                edges.setdefault(str(s), set()).add(str(o))
                incoming.add(str(o))
    types: dict[str, set[str]] = {}
    for s, o in graph.subject_objects(RDF.type):
        if isinstance(s, URIRef) and isinstance(o, URIRef) and not str(o).startswith(_SKIP):
            types.setdefault(str(s), set()).add(str(o))

    def span_of(iri: str) -> Span:
        return spans.get(URIRef(iri)) or Span(path, 1, 1)

    robot = _find_root(edges, incoming, types, knowledge, path, reporter, span_of)
    if robot is None:
        return None

    reachable = _walk(robot, edges, reporter, span_of)
    components = []
    for iri in sorted(reachable):
        node = URIRef(iri)
        name = next((str(v) for v in graph.objects(node, URIRef(COMP + "urdfName")) if isinstance(v, Literal)), None)
        models = sorted({str(m) for p in PROVIDES_MODEL_FOR for m in graph.objects(node, URIRef(p))
                         if isinstance(m, URIRef)})
        facts = sorted((str(p), str(o)) for p, o in graph.predicate_objects(node)
                       if isinstance(o, URIRef) and p != RDF.type and str(p) not in down
                       and str(p) not in comp_edges and not str(p).startswith(_SKIP))
        components.append(Component(iri, tuple(sorted(types.get(iri, ()))), tuple(sorted(edges.get(iri, ()))),
                                    name, tuple(models), tuple(facts), spans.get(node)))
    _warn_unknown(components, knowledge, path, reporter, span_of)
    caps = sorted(str(o) for o in graph.objects(URIRef(robot), URIRef(HAS_CAPABILITY)) if isinstance(o, URIRef))
    return SelfModel(iri=robot, types=tuple(sorted(types.get(robot, ()))), components=tuple(components),
                     capabilities=tuple(caps), compositions=_compositions(graph, reachable, types, edges, knowledge),
                     parts=tuple(sorted(edges.get(robot, ()))), path=path, span=span_of(robot), knowledge=knowledge)


def _find_root(edges, incoming, types, knowledge: Knowledge, path, reporter: Reporter, span_of) -> str | None:
    """The robot: an individual of class knowrob:Robot (through the class
    hierarchy) that is no one's part, else the one individual that has parts
    and is no one's part."""
    robots = sorted(i for i, ts in types.items() if i not in incoming and any(knowledge.is_a(t, ROBOT) for t in ts))
    if not robots:
        robots = sorted(i for i in edges if i not in incoming)
    if len(robots) == 1:
        return robots[0]
    if not robots:
        reporter.error("E0601", "no robot in this self-model: no individual of class knowrob:Robot, and no "
                       "component tree whose root is no one's part", Span(path, 1, 1),
                       notes=("a self-model names the robot individual and its parts, e.g. "
                              "`PR2Robot1 subComponent PR2_BaseComposition`",))
        return None
    shown = ", ".join(local_name(r) for r in robots[:6]) + (f" and {len(robots) - 6} more" if len(robots) > 6 else "")
    reporter.error("E0604", f"this self-model describes {len(robots)} robots ({shown}); give each its own file",
                   span_of(robots[0]),
                   related=tuple((span_of(r), f"robot {local_name(r)}") for r in robots[1:3]))
    return None


def _walk(robot: str, edges: dict[str, set[str]], reporter: Reporter, span_of) -> set[str]:
    """Every component reachable from the robot; reports each cycle once."""
    seen: set[str] = set()
    on_path: dict[str, int] = {}
    path: list[str] = []
    reported: set[frozenset[str]] = set()
    # Iterative DFS (deep URDF chains would exhaust Python's recursion limit).
    stack: list[tuple[str, iter]] = [(robot, iter(sorted(edges.get(robot, ()))))]
    on_path[robot] = 0
    path.append(robot)
    while stack:
        node, children = stack[-1]
        child = next(children, None)
        if child is None:
            stack.pop()
            path.pop()
            del on_path[node]
            continue
        if child in on_path:
            cycle = path[on_path[child]:] + [child]
            key = frozenset(cycle)
            if key not in reported and len(reported) < 5:
                reported.add(key)
                chain = " -> ".join(local_name(c) for c in cycle)
                reporter.error("E0602", f"component cycle: {chain}", span_of(child),
                               notes=("a component cannot be part of itself; check subComponent, "
                                      "succeedingLink and succeedingJoint along this chain",))
            continue
        if child in seen or child == robot:
            continue
        seen.add(child)
        on_path[child] = len(path)
        path.append(child)
        stack.append((child, iter(sorted(edges.get(child, ())))))
    seen.discard(robot)
    return seen


def _warn_unknown(components, knowledge: Knowledge, path, reporter: Reporter, span_of) -> None:
    unknown: dict[str, str] = {}
    for c in components:
        for t in c.types:
            if not knowledge.known(t):
                unknown.setdefault(t, c.iri)
    if unknown:
        names = sorted(unknown)
        shown = ", ".join(local_name(t) for t in names[:8]) + (f" and {len(names) - 8} more" if len(names) > 8 else "")
        reporter.warning("W0603", f"{len(names)} component class{'es' if len(names) != 1 else ''} no loaded "
                         f"ontology defines: {shown}", span_of(unknown[names[0]]),
                         notes=("they match only themselves; add the folder of srdl2-comp.owl with -I DIR",))


def _compositions(graph: Graph, reachable: set[str], types, edges, knowledge: Knowledge) -> tuple[Composition, ...]:
    """Each composition's members: the components on a chain from its base link to one of its end links."""
    out = []
    for iri in sorted(reachable):
        node = URIRef(iri)
        bases = sorted(str(b) for b in graph.objects(node, URIRef(BASE_LINK)) if isinstance(b, URIRef))
        ends = sorted(str(e) for e in graph.objects(node, URIRef(END_LINK)) if isinstance(e, URIRef))
        ts = types.get(iri, set())
        if not bases and not ends and not any(knowledge.is_a(t, COMPOSITION) for t in ts):
            continue
        out.append(Composition(iri, tuple(sorted(ts)), tuple(bases), tuple(ends),
                               tuple(sorted(chain_between(bases, ends, edges)))))
    return tuple(out)


def chain_between(bases, ends, edges: dict) -> set[str]:
    """Nodes on some path from a base to an end (both included), following part edges."""
    below: set[str] = set()
    stack = list(bases)
    while stack:
        n = stack.pop()
        if n not in below:
            below.add(n)
            stack.extend(edges.get(n, ()))
    parents: dict[str, set[str]] = {}
    for s in below:
        for o in edges.get(s, ()):
            if o in below:
                parents.setdefault(o, set()).add(s)
    members: set[str] = set()
    stack = [e for e in ends if e in below]
    while stack:
        n = stack.pop()
        if n not in members:
            members.add(n)
            stack.extend(parents.get(n, ()))
    return members
