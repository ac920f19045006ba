"""Reading OWL class axioms out of the merged graph, for recipe extraction.

Recipes are written in three shapes (`rdfs:subClassOf` a restriction, an
`owl:intersectionOf` of restrictions, or `owl:equivalentClass` to one); all
three say "every instance of C is also an instance of each conjunct", which is
all extraction needs. `OwlView` flattens a class into those conjuncts, parses
restrictions, walks superclasses, and knows which properties play which role
in a recipe (steps, ordering, robot requirements, primitive hints).

Roles are found by IRI, by `rdfs:subPropertyOf`, and as a fallback by local
name: `joystick_drive.owl` writes `orderingConstraints` in its own namespace,
`srdl2-dl.owl` its own `subAction`; both are meant as KnowRob's and are
reported (W0207) when matched that way.
"""
from __future__ import annotations

import re
from collections import deque
from dataclasses import dataclass

from rdflib import OWL, RDF, RDFS, BNode, Graph, Literal, URIRef
from rdflib.term import Node

from ..frontend import subjects_of
from ..ir import local_name
from ..namespaces import KNOWROB, ROBOEARTH, SRDL2, SRDL2_CAP, SRDL2_COMP

K = KNOWROB

STEP_ROOTS = (K + "subAction", K + "subEvents")
ORDERING_ROOT = K + "orderingConstraints"
BEFORE_ROOT = K + "occursBeforeInOrdering"
AFTER_ROOT = K + "occursAfterInOrdering"
ORDERING_CLASS = K + "PartialOrdering-Strict"
DEPENDENCY_ROOTS = (SRDL2 + "dependsOn", SRDL2_CAP + "dependsOnCapability", SRDL2_COMP + "dependsOnComponent")
HINT_ROOTS = (ROBOEARTH + "providedByMotionPrimitive", K + "lispClass")

# Local names that identify a role when a file uses its own namespace for it.
_ROLE_NAMES = {
    "step": {"subAction", "subEvents"},
    "ordering": {"orderingConstraints"},
    "before": {"occursBeforeInOrdering"},
    "after": {"occursAfterInOrdering"},
    "dependency": {"dependsOn", "dependsOnCapability", "dependsOnComponent"},
}

# Prefixes used when printing class expressions (fixed, so output never
# depends on which prefixes a file happened to bind).
PREFIXES = (
    ("knowrob", KNOWROB),
    ("roboearth", ROBOEARTH),
    ("srdl2", SRDL2),
    ("srdl2comp", SRDL2_COMP),
    ("srdl2cap", SRDL2_CAP),
    ("owl", str(OWL)),
    ("rdfs", str(RDFS)),
    ("rdf", str(RDF)),
    ("xsd", "http://www.w3.org/2001/XMLSchema#"),
)

# What may follow a prefix in a short name: characters for which
# str.isalnum() holds, and - _ . (exactly \w plus - and .; checked for every
# code point).
_LOCAL = re.compile(r"[\w.\-]+")

# Every namespace above ends in # or /, and a local name holds neither, so an
# IRI with a short name has its namespace up to its last # or /: one lookup
# instead of trying each prefix (the first listed wins, as in a scan).
assert all(ns[-1] in "#/" for _, ns in PREFIXES)
_PREFIX_OF = {ns: prefix for prefix, ns in reversed(PREFIXES)}


class _Terms:
    """A namespace whose terms are looked up once: rdflib resolves `OWL.x`
    through a Python `__getattr__` on every use, and extraction asks for
    `OWL.onProperty` & co. a few times per restriction."""

    def __init__(self, namespace):
        self._namespace = namespace

    def __getattr__(self, name):
        term = getattr(self._namespace, name)
        setattr(self, name, term)
        return term

    def __str__(self) -> str:
        return str(self._namespace)


OWL, RDFS, RDF = _Terms(OWL), _Terms(RDFS), _Terms(RDF)

_KINDS = (
    (OWL.someValuesFrom, "some"),
    (OWL.allValuesFrom, "only"),
    (OWL.hasValue, "value"),
)
_CARDINALITIES = (
    (OWL.minQualifiedCardinality, "min"), (OWL.minCardinality, "min"),
    (OWL.qualifiedCardinality, "exactly"), (OWL.cardinality, "exactly"),
    (OWL.maxQualifiedCardinality, "max"), (OWL.maxCardinality, "max"),
)


@dataclass(frozen=True)
class Restriction:
    """`property kind filler` (`count` for cardinalities), at `node`."""

    node: Node
    property: URIRef
    kind: str
    filler: Node
    count: int | None = None

    @property
    def requires(self) -> bool:
        """Does it assert that a value exists (some, value, min/exactly n>0)?"""
        return self.kind in ("some", "value") or (self.kind in ("min", "exactly") and (self.count or 0) > 0)


_NO_FACTS: dict = {}


def namespace_ontology(iri: str) -> str:
    """The ontology IRI a term's namespace suggests (`...knowrob.owl#X` -> `...knowrob.owl`)."""
    return iri.rsplit("#", 1)[0] if "#" in iri else iri.rsplit("/", 1)[0]


class TripleIndex:
    """The graph's triples as nested dicts: subject -> predicate -> objects,
    and predicate -> object -> subjects, copied once from the graph in the
    order it lists them.

    rdflib answers each pattern through a few layers of Python calls;
    extraction asks many questions of the same graph, and plain dicts answer
    them directly.
    """

    def __init__(self, graph: Graph):
        self.out, self.pos = {}, {}
        for s, p, o in graph:
            self.out.setdefault(s, {}).setdefault(p, {})[o] = 1
            self.pos.setdefault(p, {}).setdefault(o, {})[s] = 1

    def objects(self, s=None, p=None):
        if s is None:
            return list(self.pos.get(p, {}))
        return list(self.out.get(s, {}).get(p, ()))

    def subjects(self, p, o=None):
        by_object = self.pos.get(p, {})
        if o is not None:
            return list(by_object.get(o, ()))
        return [s for subjects in by_object.values() for s in subjects]

    def subject_objects(self, p):
        return [(s, o) for o, subjects in self.pos.get(p, {}).items() for s in subjects]

    def predicate_objects(self, s):
        return [(p, o) for p, os in self.out.get(s, {}).items() for o in os]

    def value(self, s, p):
        os = self.out.get(s, {}).get(p)
        return next(iter(os)) if os else None

    def __contains__(self, triple) -> bool:
        s, p, o = triple
        if s is None:
            return bool(self.pos.get(p))
        if p is None:
            return bool(self.out.get(s))
        os = self.out.get(s, {}).get(p)
        return bool(os) if o is None else bool(os) and o in os

    def items(self, head):
        """An RDF list, as a Python list (stops at a broken or cyclic list)."""
        out, seen = [], set()
        while head is not None and head != RDF.nil and head not in seen:
            seen.add(head)
            first = self.value(head, RDF.first)
            if first is None:
                break
            out.append(first)
            head = self.value(head, RDF.rest)
        return out


def defined_here(ontology) -> set[Node]:
    """The subjects of the input file's own subClassOf / equivalentClass
    triples."""
    ask = getattr(ontology, "defined_here", None)
    if ask is not None:
        return ask()
    return subjects_of(ontology.own, (RDFS.subClassOf, OWL.equivalentClass))


def view_of(ontology, view: "OwlView | None" = None) -> "OwlView":
    """`view` when it reads this ontology's graph, else a new OwlView of it
    (the session makes one and hands it to extraction and checks alike)."""
    return view if view is not None and view.graph is ontology.graph else OwlView(ontology.graph)


class OwlView:
    """Recipe-relevant reading of one merged graph (memoised: it is read-only)."""

    def __init__(self, graph: Graph):
        self.graph = graph
        self.g = TripleIndex(graph)
        self._conjuncts: dict[Node, tuple[list[URIRef], list[Restriction]]] = {}
        self._ancestors: dict[tuple[URIRef, ...], tuple[tuple[URIRef, int], ...]] = {}
        self.by_local_name: list[tuple[str, str, URIRef]] = []  # (role, expected, found)
        self._end_role: dict[Node, str | None] = {}
        self._role_of: dict[Node, str] = {}
        self._superclasses: dict[str, frozenset[str]] = {}
        self._defines: dict[str, bool] = {}
        self._subproperties: dict[str, frozenset[str]] = {}
        self._names: dict[Node, str] = {}
        self._defined: dict[Node, bool] = {}
        # Restrictions are read with the graph's own predicate objects: a dict
        # hit on the very object skips rdflib's Python-level __eq__ (the
        # Manchester front end makes one object per IRI; other graphs only
        # take the slower path).
        own_terms = {p: p for p in self.g.pos}
        self._on_property = own_terms.get(OWL.onProperty, OWL.onProperty)
        self._kinds = tuple((own_terms.get(p, p), kind) for p, kind in _KINDS)
        self._axioms = tuple(own_terms.get(p, p) for p in (RDFS.subClassOf, OWL.equivalentClass))
        self._label = own_terms.get(RDFS.label, RDFS.label)
        self._labelled: set[Node] | None = None
        self.ontologies = {str(o).rstrip("#/") for o in self.g.subjects(RDF.type, OWL.Ontology)
                           if isinstance(o, URIRef)}
        self.step_props = self._role("step", STEP_ROOTS)
        self.ordering_props = self._role("ordering", (ORDERING_ROOT,))
        self.before_props = self._role("before", (BEFORE_ROOT,))
        self.after_props = self._role("after", (AFTER_ROOT,))
        self.dependency_props = self._role("dependency", DEPENDENCY_ROOTS)
        self.hint_props = self._role("hint", HINT_ROOTS)
        # orderingConstraints' own sub-properties (before/after) are not
        # `orderingConstraints value O` restrictions.
        self.ordering_props -= self.before_props | self.after_props

    # --- properties ---------------------------------------------------------

    def _used_properties(self) -> set[URIRef]:
        # Properties restrictions are on, and those in the property hierarchy;
        # the predicates of ordering individuals are classified as they are read.
        if not hasattr(self, "_used"):
            props = {p for p in self.g.objects(None, OWL.onProperty) if isinstance(p, URIRef)}
            for a, b in self.g.subject_objects(RDFS.subPropertyOf):
                props.update(x for x in (a, b) if isinstance(x, URIRef))
            self._used = props
        return self._used

    def _role(self, role: str, roots) -> set[URIRef]:
        found = {URIRef(r) for r in roots}
        queue = deque(sorted(found))
        while queue:  # every sub-property, transitively
            p = queue.popleft()
            for q in sorted(self.g.subjects(RDFS.subPropertyOf, p)):
                if isinstance(q, URIRef) and q not in found:
                    found.add(q)
                    queue.append(q)
        for p in sorted(self._used_properties()):
            name = local_name(str(p))
            if p not in found and name in _ROLE_NAMES.get(role, ()):
                expected = next((r for r in roots if local_name(r) == name), roots[0])
                found.add(p)
                self.by_local_name.append((role, expected, p))
        return found

    def ordering_ends(self, o: Node) -> tuple[tuple[Node, ...], tuple[Node, ...]]:
        """The before and after steps an ordering individual names, sorted.
        A predicate named like occursBeforeInOrdering in another namespace
        counts too (joystick_drive.owl), and is remembered for W0207."""
        before: tuple[Node, ...] = ()
        after: tuple[Node, ...] = ()
        for p, os in self.g.out.get(o, _NO_FACTS).items():
            role = self._end_role.get(p, "")
            if role == "":
                role = self._classify_end(p)
            if role == "before":
                before += tuple(os)
            elif role == "after":
                after += tuple(os)
        # Mostly one each; more are deduplicated and sorted by IRI.
        return (before if len(before) < 2 else tuple(sorted(set(before), key=str)),
                after if len(after) < 2 else tuple(sorted(set(after), key=str)))

    def _classify_end(self, p: Node) -> str | None:
        role = None
        if isinstance(p, URIRef):
            for name, props, root in (("before", self.before_props, BEFORE_ROOT),
                                      ("after", self.after_props, AFTER_ROOT)):
                if p not in props and local_name(str(p)) in _ROLE_NAMES[name]:
                    props.add(p)
                    self.by_local_name.append((name, root, p))
                    self._role_of.clear()  # p's role changed
                if p in props:
                    role = name
        self._end_role[p] = role
        return role

    def roles(self, restrictions: list[Restriction]) -> list[str]:
        """`role_of` each restriction's property, in one call."""
        known = self._role_of
        return [known.get(r.property) or self.role_of(r.property) for r in restrictions]

    def role_of(self, prop: URIRef) -> str:
        """What a restriction's property does in a recipe (memoised per
        property: asked for every restriction; cleared when a role grows)."""
        role = self._role_of.get(prop)
        if role is None:
            role = self._role_of[prop] = next(
                (role for role, props in (("step", self.step_props), ("ordering", self.ordering_props),
                                          ("before", self.before_props), ("after", self.after_props),
                                          ("dependency", self.dependency_props), ("hint", self.hint_props))
                 if prop in props), "parameter")
        return role

    # --- class axioms -------------------------------------------------------

    def restriction(self, node: Node) -> Restriction | None:
        # Straight from the index: this runs once per restriction of every class.
        facts = self.g.out.get(node) if isinstance(node, BNode) else None
        if not facts:
            return None
        props = facts.get(self._on_property)
        prop = next(iter(props)) if props else None
        if not isinstance(prop, URIRef):
            return None
        for pred, kind in self._kinds:
            fillers = facts.get(pred)
            if fillers:
                return Restriction(node=node, property=prop, kind=kind, filler=next(iter(fillers)))
        for pred, kind in _CARDINALITIES:
            ns = facts.get(pred)
            if ns:
                n = next(iter(ns))
                filler = self.g.value(node, OWL.onClass) or self.g.value(node, OWL.onDataRange) or OWL.Thing
                try:
                    count = int(n)
                except (TypeError, ValueError):
                    count = None
                return Restriction(node=node, property=prop, kind=kind, filler=filler, count=count)
        return None

    def members(self, node: Node, pred) -> list[Node]:
        head = self.g.value(node, pred)
        return [] if head is None else self.g.items(head)

    def flatten(self, expr: Node, named: list[URIRef], restrictions: list[Restriction]) -> None:
        """Split an expression into named classes and restrictions it implies."""
        if not isinstance(expr, BNode):  # asked first: most expressions are restrictions
            if isinstance(expr, URIRef):
                named.append(expr)
            return
        r = self.restriction(expr)
        if r is not None:
            restrictions.append(r)
            return
        for m in self.members(expr, OWL.intersectionOf):
            self.flatten(m, named, restrictions)

    def conjuncts(self, cls: URIRef) -> tuple[list[URIRef], list[Restriction]]:
        """What a named class's own axioms say it is: named superclasses and
        restrictions, from rdfs:subClassOf and owl:equivalentClass.

        The superclasses are sorted; the restrictions are deduplicated, in
        the order the graph lists them. Callers whose output shows that order
        sort what they use by `restriction_key` (a recipe's steps and
        orderings are put in their own order anyway)."""
        known = self._conjuncts.get(cls)
        if known is None:
            named: list[URIRef] = []
            rs: list[Restriction] = []
            sources = 0  # axiom predicates and intersections read: with two, a node may come twice
            facts = self.g.out.get(cls)
            if facts:
                restriction = self.restriction
                for pred in self._axioms:
                    objects = facts.get(pred)
                    if objects:
                        sources += 1
                        for o in objects:
                            r = restriction(o)  # most are
                            if r is not None:
                                rs.append(r)
                            elif isinstance(o, URIRef):
                                named.append(o)
                            else:
                                sources += 1
                                self.flatten(o, named, rs)
            supers = set(named)
            supers.discard(cls)
            # Named classes sort by IRI (key=str: the same order as rdflib's
            # Python-level __lt__ between URIRefs, at C speed). A restriction
            # is read from its node alone, so one per node is one per value.
            known = self._conjuncts[cls] = (sorted(supers, key=str),
                                            rs if sources < 2 else list({r.node: r for r in rs}.values()))
        return known

    def restriction_key(self, r: Restriction):
        """The order of restrictions wherever it shows (hints, ties between
        parameters, diagnostics): by property, kind, Manchester text."""
        return (str(r.property), r.kind, self.render(r.filler), r.count or 0)

    def ancestors(self, start: list[URIRef] | tuple[URIRef, ...]) -> tuple[tuple[URIRef, int], ...]:
        """Named ancestors of the given classes (themselves included, at
        depth 1), breadth first, each level sorted by IRI, with their depth."""
        key = tuple(sorted(set(start), key=str))
        if key not in self._ancestors:
            seen = set(key)
            seen.add(OWL.Thing)  # never an ancestor (unless a start class)
            level = list(key)
            out: list[tuple[URIRef, int]] = []
            depth = 1
            while level:
                out.extend((c, depth) for c in level)
                nxt: set[URIRef] = set()
                for c in level:
                    nxt.update(self.conjuncts(c)[0])
                nxt -= seen
                seen |= nxt
                level = sorted(nxt, key=str)
                depth += 1
            self._ancestors[key] = tuple(out)
        return self._ancestors[key]

    def is_defined(self, cls: URIRef) -> bool:
        """Known to the loaded ontologies: it has axioms, or its ontology was
        loaded (roots of knowrob.owl have no superclass but are known)."""
        known = self._defined.get(cls)
        if known is None:
            known = self._defined[cls] = self._is_defined(cls)
        return known

    def _is_defined(self, cls: URIRef) -> bool:
        if cls == OWL.Thing or (cls, RDFS.subClassOf, None) in self.g or (cls, OWL.equivalentClass, None) in self.g:
            return True
        return namespace_ontology(str(cls)) in self.ontologies

    def is_individual(self, node: Node) -> bool:
        """A named thing rather than a class (`toLocation some robotPose-grasping1`
        in the corpus puns an individual as a class)."""
        if not isinstance(node, URIRef):
            return False
        types = set(self.g.objects(node, RDF.type))
        if types & {OWL.Class, RDFS.Class, OWL.Restriction, RDFS.Datatype}:
            return False
        if (node, RDFS.subClassOf, None) in self.g or (node, OWL.equivalentClass, None) in self.g:
            return False
        return bool(types)

    def describe(self, node: Node) -> tuple[tuple[str, ...], tuple[tuple[str, str], ...]]:
        """An individual's named types and its facts (property, value),
        sorted. Asked once per designator, mostly of individuals the graph
        says nothing about: those are answered by one lookup."""
        if node not in self.g.out:
            return (), ()
        return self.types_of(node), self.facts_of(node)

    def types_of(self, node: Node) -> tuple[str, ...]:
        return tuple(sorted(str(t) for t in self.g.objects(node, RDF.type)
                            if isinstance(t, URIRef) and t != OWL.NamedIndividual))

    def facts_of(self, node: Node) -> tuple[tuple[str, str], ...]:
        out = set()
        for p, o in self.g.predicate_objects(node):
            if p == RDF.type or isinstance(o, BNode):
                continue
            out.add((str(p), str(o)))
        return tuple(sorted(out))

    def subjects_with(self, predicates) -> set[Node]:
        """Every subject of a triple with one of these predicates: asking
        this set is cheaper than reading every node's own triples when most
        nodes have none (labels, hint annotations)."""
        return {s for p in predicates for subjects in self.g.pos.get(p, {}).values() for s in subjects}

    def label(self, node: Node) -> str | None:
        if self._labelled is None:
            self._labelled = self.subjects_with((self._label,))
        if node not in self._labelled:
            return None
        labels = self.g.out[node][self._label]
        return min((str(o) for o in labels if isinstance(o, Literal)), default=None)

    # --- questions by IRI string (checks.py works on the IR, without rdflib) ---
    # Memoised by IRI: checks ask them per step, of the same few classes.

    def superclasses_of(self, iri: str) -> frozenset[str]:
        """Every named ancestor of a class, as IRIs."""
        found = self._superclasses.get(iri)
        if found is None:
            found = self._superclasses[iri] = frozenset(
                str(c) for c, _ in self.ancestors(self.conjuncts(URIRef(iri))[0]))
        return found

    def defines(self, iri: str) -> bool:
        found = self._defines.get(iri)
        if found is None:
            found = self._defines[iri] = self.is_defined(URIRef(iri))
        return found

    def subproperties_of(self, iri: str) -> frozenset[str]:
        """The property and all its sub-properties, transitively, as IRIs."""
        known = self._subproperties.get(iri)
        if known is not None:
            return known
        found = {iri}
        todo = [URIRef(iri)]
        while todo:
            for q in self.g.subjects(RDFS.subPropertyOf, todo.pop()):
                if str(q) not in found:
                    found.add(str(q))
                    todo.append(q)
        found = self._subproperties[iri] = frozenset(found)
        return found

    def prefixed(self, iri: str) -> str:
        return self.name(URIRef(iri))

    # --- printing -------------------------------------------------------------

    def name(self, node: Node) -> str:
        text = self._names.get(node)
        if text is None:
            text = self._names[node] = self._name(node)
        return text

    def _name(self, node: Node) -> str:
        if isinstance(node, Literal):
            text = '"' + str(node).replace("\\", "\\\\").replace('"', '\\"') + '"'
            if node.language:
                return f"{text}@{node.language}"
            if node.datatype is not None:
                return f"{text}^^{self.name(node.datatype)}"
            return text
        iri = str(node)
        cut = max(iri.rfind("#"), iri.rfind("/")) + 1
        prefix = _PREFIX_OF.get(iri[:cut])
        if prefix is not None and _LOCAL.fullmatch(iri, cut):
            return f"{prefix}:{iri[cut:]}"
        return f"<{iri}>"

    def render(self, node: Node, depth: int = 0) -> str:
        """Manchester text of a class expression (blank nodes by content, so
        it is the same text whatever ids rdflib gave them)."""
        if not isinstance(node, BNode) or depth > 50:
            return self.name(node) if not isinstance(node, BNode) else "owl:Thing"
        r = self.restriction(node)
        if r is not None:
            inner = self._paren(r.filler, depth)
            if r.count is not None:
                return f"{self.name(r.property)} {r.kind} {r.count} {inner}"
            return f"{self.name(r.property)} {r.kind} {inner}"
        for pred, word in ((OWL.intersectionOf, " and "), (OWL.unionOf, " or ")):
            ms = self.members(node, pred)
            if ms:
                return word.join(self._paren(m, depth) for m in ms)
        comp = self.g.value(node, OWL.complementOf)
        if comp is not None:
            return "not " + self._paren(comp, depth)
        ones = self.members(node, OWL.oneOf)
        if ones:
            return "{" + ", ".join(self.name(m) for m in ones) + "}"
        return "owl:Thing"

    def _paren(self, node: Node, depth: int) -> str:
        text = self.render(node, depth + 1)
        return f"({text})" if isinstance(node, BNode) and " " in text else text
