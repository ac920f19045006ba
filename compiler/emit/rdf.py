"""`--emit turtle|rdfxml`: the loaded file itself (not its imports), deterministically.

rdflib prints blank nodes under their random parse-time ids, and its RDF/XML
writers order subjects and namespaces by hash (and "pretty-xml" silently drops
triples on list cells), so:

* the graph is first canonicalised: blank nodes renamed by content and,
  where contents are alike, by where they hang (linear time, see
  `canonical_triples`), with only the prefixes it uses;
* Turtle comes from rdflib's serializer, which sorts subjects and predicates
  (with numbers written bare only when that keeps their exact lexical form);
* RDF/XML comes from the small writer below: subjects sorted, a blank node
  used once is nested where it is used (restrictions read like Protégé's),
  well-formed lists become `rdf:parseType="Collection"`, everything else is
  written flat with `rdf:nodeID`, so no triple is ever dropped.
"""
from __future__ import annotations

import hashlib
import io
import re
from collections import deque
from typing import TYPE_CHECKING
from xml.sax.saxutils import escape, quoteattr

from rdflib import RDF, BNode, Graph, Literal, URIRef
from rdflib.plugins.serializers.turtle import TurtleSerializer

from ..diagnostics import Abort, Reporter
from ..frontend.rdf import file_span

if TYPE_CHECKING:
    from ..frontend import Ontology

CORE = {"rdf": str(RDF), "rdfs": "http://www.w3.org/2000/01/rdf-schema#",
        "owl": "http://www.w3.org/2002/07/owl#", "xsd": "http://www.w3.org/2001/XMLSchema#"}


ROUNDS = 64  # of colour refinement: tells apart every blank node of ordinary OWL files in a few


def canonical_triples(graph: Graph) -> list:
    """The triples of `graph`, blank nodes relabelled `cb<hash>` by content, sorted.

    Labels come from iterated hashing of each blank node's neighbourhood
    (edges in and out, as in Weisfeiler-Lehman colour refinement, at most
    ROUNDS rounds of linear work). Blank nodes still alike after it (`B and
    B and ...`: restrictions written the same way) are told apart by where
    they hang: walking from the named nodes, in order of labels, each gets
    the label of its first parent, the predicate and its rank among alike
    siblings. Alike siblings have alike contents, so which of them gets which
    rank changes no output: the labels stay independent of parse order and
    hash seeds, and the whole costs time linear in the graph (rdflib.compare's
    complete labelling can take minutes on a few thousand alike nodes)."""
    triples = list(graph)
    # in order of appearance (a set's order would follow the hash seed), for the ties below
    bnodes = list(dict.fromkeys(t for triple in triples for t in (triple[0], triple[2]) if isinstance(t, BNode)))
    if not bnodes:
        return sorted(triples)
    out_edges: dict = {b: [] for b in bnodes}
    in_edges: dict = {b: [] for b in bnodes}
    for s, p, o in triples:
        if s in out_edges:
            out_edges[s].append((p, o))
        if o in in_edges:
            in_edges[o].append((p, s))
    # Each round's neighbourhoods: the named ends written once, the blank ends filled in per round.
    n3: dict = {}

    def text(t):
        if t not in n3:
            n3[t] = t.n3()
        return n3[t]
    around = {b: ([("+" + text(p), o if isinstance(o, BNode) else "+" + text(p) + text(o)) for p, o in out_edges[b]] +
                  [("-" + text(p), s if isinstance(s, BNode) else "-" + text(p) + text(s)) for p, s in in_edges[b]])
              for b in bnodes}
    colour = {b: "" for b in bnodes}
    distinct = 1
    for _ in range(ROUNDS):
        new = {}
        for b in bnodes:
            parts = sorted([p + "_:" + colour[end] if isinstance(end, BNode) else end for p, end in around[b]])
            new[b] = hashlib.sha256((colour[b] + "|" + "\n".join(parts)).encode("utf-8")).hexdigest()[:32]
        colour = new
        now = len(set(colour.values()))
        if now == len(bnodes) or now == distinct:
            break
        distinct = now
    label = _break_ties(colour, triples, out_edges, in_edges)
    return sorted((label.get(s, s), p, label.get(o, o)) for s, p, o in triples)


def _break_ties(colour: dict, triples: list, out_edges: dict, in_edges: dict) -> dict:
    """Blank node -> final label: `cb<colour>` for a unique colour, else derived
    from the first parent reached (see canonical_triples)."""
    count: dict[str, int] = {}
    for c in colour.values():
        count[c] = count.get(c, 0) + 1
    label: dict = {b: BNode("cb" + c) for b, c in colour.items() if count[c] == 1}
    if len(label) == len(colour):
        return label

    def named(parent: str, p: str, b) -> None:
        rank = taken.get((parent, p, colour[b]), 0)
        taken[(parent, p, colour[b])] = rank + 1
        digest = hashlib.sha256(f"{parent}|{p}|{colour[b]}|{rank}".encode("utf-8")).hexdigest()[:32]
        label[b] = BNode("cb" + digest)

    def walk(start) -> None:
        queue = deque(start)
        while queue:
            parent = queue.popleft()
            text = str(label[parent]) if isinstance(parent, BNode) else parent.n3()
            children = sorted(((p.n3(), colour[o], o) for p, o in out_edges.get(parent, ()) if isinstance(o, BNode)),
                              key=lambda c: c[:2])
            for p, _, o in children:
                if o not in label:
                    named(text, p, o)
                    queue.append(o)
                elif o not in seen:
                    queue.append(o)
                seen.add(o)

    taken: dict = {}
    seen: set = set()
    roots = sorted({s for s, _, o in triples if not isinstance(s, BNode) and isinstance(o, BNode)}, key=str)
    for s in roots:
        out_edges.setdefault(s, [])
    for s, p, o in triples:
        if not isinstance(s, BNode) and isinstance(o, BNode):
            out_edges[s].append((p, o))
    uniquely = sorted((b for b in label), key=lambda b: str(label[b]))
    seen.update(uniquely)
    walk(roots + uniquely)
    # What no named or unique node leads to (`[] a owl:AllDisjointClasses`, cycles): by colour,
    # those without a blank parent first.
    rest = sorted((b for b in colour if b not in label),
                  key=lambda b: (any(isinstance(s, BNode) for _, s in in_edges[b]), colour[b]))
    for b in rest:
        if b not in label:
            named("", "", b)
            seen.add(b)
            walk([b])
    return label


def canonical(graph: Graph) -> Graph:
    """A writable copy of `graph` whose blank node labels depend only on content."""
    out = Graph(bind_namespaces="none")
    for triple in canonical_triples(graph):
        out.add(triple)
    used = _used_namespaces(graph)
    for prefix, ns in sorted(graph.namespaces()):
        if str(ns) in used or CORE.get(prefix) == str(ns):
            out.bind(prefix, ns, override=True, replace=True)
    return out


def _used_namespaces(graph: Graph) -> set[str]:
    """Namespaces bound by the file that some term of it starts with."""
    bound = {str(ns) for _, ns in graph.namespaces()}
    terms = {str(getattr(t, "datatype", None) or t) for triple in graph for t in triple}
    return {ns for ns in bound if any(text.startswith(ns) for text in terms)}


class _ExactTurtle(TurtleSerializer):
    """rdflib's Turtle, but a literal is written bare (`42`, `true`, `1.5e3`) only
    when that is its exact lexical form: rdflib would print `"4.896589e-12"^^xsd:double`
    as `4.896589e-12` only after reformatting it, which changes the literal."""

    def label(self, node, position):
        text = super().label(node, position)
        if isinstance(node, Literal) and not text.startswith('"') and text != str(node):
            return self._quoted(node)
        return text

    def _quoted(self, node: Literal) -> str:
        """`node` written `"lexical form"^^datatype`, the datatype by its prefixed
        name when it has one: rdflib's public `n3()` writes the datatype as a full
        IRI (a bare-written literal always has one), which is swapped for the name."""
        full = node.n3()
        pname = self.get_pname(node.datatype, True)
        return full[:-len(node.datatype) - 2] + pname if pname else full


def write_turtle(graph: Graph) -> str:
    out = io.BytesIO()
    _ExactTurtle(graph).serialize(out, encoding="utf-8")
    return out.getvalue().decode("utf-8")


MAX_NESTING = 256  # blank nodes inside blank nodes; OWL files nest a few levels, lists a few dozen


def nesting(graph: Graph) -> int:
    """How deep blank nodes nest as objects of blank nodes (a cycle counts once).
    A list's `rdf:rest` chain is not nesting: the writers walk a list in a
    loop, so a 1,000-operand `and` is one level, not a thousand."""
    inner: dict = {}
    for s, p, o in graph:
        if isinstance(s, BNode) and isinstance(o, BNode) and p != RDF.rest:
            inner.setdefault(s, []).append(o)
    depth: dict = {}
    for root in inner:
        if root in depth:
            continue
        stack = [(root, iter(inner.get(root, ())))]
        depth[root] = 0  # on the path: a cycle back to it adds nothing
        while stack:
            node, children = stack[-1]
            child = next(children, None)
            if child is None:
                stack.pop()
                depth[node] = 1 + max((depth.get(c, 0) for c in inner.get(node, ())), default=0)
            elif child not in depth:
                depth[child] = 0
                stack.append((child, iter(inner.get(child, ()))))
    return max(depth.values(), default=0)


def check_nesting(ontology: Ontology, reporter: Reporter) -> None:
    """E0009 (and Abort) when the file's blank nodes nest deeper than the
    writers (and the canonical labelling) can follow in reasonable time."""
    deep = nesting(ontology.own)
    if deep > MAX_NESTING:
        reporter.error("E0009", f"blank nodes nest {deep} deep; the RDF writers follow at most {MAX_NESTING}",
                       file_span(ontology.path))
        raise Abort()


def _writable(ontology: Ontology, reporter: Reporter) -> Graph:
    """The file's own graph, canonical, once `check_nesting` passed."""
    check_nesting(ontology, reporter)
    return canonical(ontology.own)


def emit_turtle(ontology: Ontology, *, reporter: Reporter) -> str:
    """`--emit turtle`: the file's own triples (E0009 when they nest too deep)."""
    return write_turtle(_writable(ontology, reporter))


def emit_rdfxml(ontology: Ontology, *, reporter: Reporter) -> str:
    """`--emit rdfxml`: the file's own triples (E0009 when they nest too deep,
    E0010 when a predicate cannot be an XML element name)."""
    graph = _writable(ontology, reporter)
    try:
        return write_rdfxml(graph)
    except ValueError as exc:  # a predicate IRI that cannot be an XML element name
        reporter.error("E0010", f"cannot write RDF/XML: {exc}", file_span(ontology.path),
                       notes=("--emit turtle can write every graph",))
        raise Abort() from None


# --- RDF/XML -----------------------------------------------------------------

_NCNAME = re.compile(r"[A-Za-z_][\w.-]*")


def _split(iri: str) -> tuple[str, str]:
    """Namespace and local name, the local name the longest NCName after a # / or :."""
    for i in range(1, len(iri)):
        if iri[i - 1] in "#/:" and _NCNAME.fullmatch(iri[i:]):
            return iri[:i], iri[i:]
    raise ValueError(f"cannot write <{iri}> as an XML element name")


def _text(value: str) -> str:
    # XML readers turn a raw CR into LF; keep it as a character reference.
    return escape(value).replace("\r", "&#13;")


class _XMLWriter:
    def __init__(self, graph: Graph):
        self.g = graph
        self.prefixes: dict[str, str] = {}  # namespace -> prefix
        for prefix, ns in sorted(graph.namespaces()):
            if prefix and str(ns) not in self.prefixes:
                self.prefixes[str(ns)] = prefix
        for prefix, ns in CORE.items():
            self.prefixes.setdefault(ns, prefix)
        self.used: set[str] = {str(RDF)}
        refs: dict[BNode, int] = {}
        for o in graph.objects():
            if isinstance(o, BNode):
                refs[o] = refs.get(o, 0) + 1
        self.once = {b for b, n in refs.items() if n == 1}
        self.written: set = set()

    def qname(self, iri: str) -> str:
        """`prefix:local` for an element name, inventing `nsN` prefixes as needed."""
        ns, local = _split(iri)
        if ns not in self.prefixes:
            n = 0
            while f"ns{n}" in self.prefixes.values():
                n += 1
            self.prefixes[ns] = f"ns{n}"
        self.used.add(ns)
        return f"{self.prefixes[ns]}:{local}"

    def nested(self, node) -> bool:
        return isinstance(node, BNode) and node in self.once and node not in self.written

    def collection(self, node) -> list | None:
        """The members of a well-formed list that can be written as a Collection."""
        members, cell, cells = [], node, set()
        while cell != RDF.nil:
            if not isinstance(cell, BNode) or cell in cells or (cell != node and cell not in self.once):
                return None
            preds = list(self.g.predicate_objects(cell))
            firsts = [o for p, o in preds if p == RDF.first]
            rests = [o for p, o in preds if p == RDF.rest]
            if len(preds) != 2 or len(firsts) != 1 or len(rests) != 1 or isinstance(firsts[0], Literal):
                return None
            cells.add(cell)
            members.append(firsts[0])
            cell = rests[0]
        return members

    def node(self, subject, depth: int, lines: list[str], attr: str | None) -> None:
        self.written.add(subject)
        pad = "  " * depth
        types = sorted(o for o in self.g.objects(subject, RDF.type) if isinstance(o, URIRef))
        tag = "rdf:Description"
        typed = None
        for t in types:
            try:
                tag, typed = self.qname(str(t)), t
            except ValueError:
                continue
            break
        props = sorted((p, o) for p, o in self.g.predicate_objects(subject) if not (p == RDF.type and o == typed))
        head = f"{pad}<{tag}" + (f" {attr}" if attr else "")
        if not props:
            lines.append(head + "/>")
            return
        lines.append(head + ">")
        for p, o in props:
            self.property(p, o, depth + 1, lines)
        lines.append(f"{pad}</{tag}>")

    def property(self, p, o, depth: int, lines: list[str]) -> None:
        pad = "  " * depth
        name = self.qname(str(p))
        if isinstance(o, Literal):
            attrs = ""
            if o.language:
                attrs = f" xml:lang={quoteattr(o.language)}"
            elif o.datatype is not None:
                attrs = f" rdf:datatype={quoteattr(str(o.datatype))}"
            lines.append(f"{pad}<{name}{attrs}>{_text(str(o))}</{name}>")
        elif isinstance(o, URIRef):
            lines.append(f"{pad}<{name} rdf:resource={quoteattr(str(o))}/>")
        elif self.nested(o):
            members = self.collection(o)
            if members is not None:
                lines.append(f'{pad}<{name} rdf:parseType="Collection">')
                self.written.add(o)
                for m in members:
                    if isinstance(m, URIRef):
                        lines.append(f"{pad}  <rdf:Description rdf:about={quoteattr(str(m))}/>")
                    elif self.nested(m):
                        self.node(m, depth + 1, lines, None)
                    else:
                        lines.append(f"{pad}  <rdf:Description rdf:nodeID={quoteattr(str(m))}/>")
                # the list cells themselves are re-created by the reader
                cell = o
                while cell != RDF.nil:
                    self.written.add(cell)
                    cell = self.g.value(cell, RDF.rest)
                lines.append(f"{pad}</{name}>")
            else:
                lines.append(f"{pad}<{name}>")
                self.node(o, depth + 1, lines, None)
                lines.append(f"{pad}</{name}>")
        else:
            lines.append(f"{pad}<{name} rdf:nodeID={quoteattr(str(o))}/>")

    def write(self) -> str:
        body: list[str] = []
        subjects = sorted(set(self.g.subjects()), key=lambda s: (isinstance(s, BNode), str(s)))
        for s in subjects:
            if s in self.written or (isinstance(s, BNode) and s in self.once):
                continue
            attr = f"rdf:about={quoteattr(str(s))}" if isinstance(s, URIRef) else f"rdf:nodeID={quoteattr(str(s))}"
            self.node(s, 1, body, attr)
        # Blank nodes used once but only from a cycle of such nodes: write flat.
        for s in subjects:
            if s not in self.written:
                self.once.discard(s)
                self.node(s, 1, body, f"rdf:nodeID={quoteattr(str(s))}")
        decls = "".join(f"\n   xmlns:{self.prefixes[ns]}={quoteattr(ns)}"
                        for ns in sorted(self.used, key=lambda n: self.prefixes[n]))
        return '<?xml version="1.0" encoding="utf-8"?>\n<rdf:RDF' + decls + ">\n" + "\n".join(body) + \
            ("\n" if body else "") + "</rdf:RDF>\n"


def write_rdfxml(graph: Graph) -> str:
    """RDF/XML for `graph`, byte-identical for equal graphs with equal bnode labels."""
    return _XMLWriter(graph).write()
