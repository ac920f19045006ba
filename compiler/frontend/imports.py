"""Imports: resolved by ontology IRI against a search path, never the network.

`file://` and `package://` locations in real files are build artefacts; only
the imported ontology's IRI counts. Every `.owl`, `.owl.in`, `.omn`, `.ttl`,
`.nt` file under the search path is indexed by the ontology IRI it declares.
"""
from __future__ import annotations

import os
import re
from pathlib import Path

from rdflib import OWL, RDF, Graph, URIRef

from ..diagnostics import Abort, Reporter, Span
from . import Ontology
from .rdf import parse_rdf, sniff
from .vocab import normalise, normalise_iri

SUFFIXES = (".owl", ".owl.in", ".omn", ".ttl", ".nt", ".rdf", ".xml")
BUNDLED = Path(__file__).resolve().parent.parent.parent / "ontology"

_IRI_PATTERNS = (
    re.compile(r"<owl:Ontology\s+rdf:about=\"([^\"]*)\""),
    re.compile(r"xml:base=\"([^\"]*)\""),
    re.compile(r"^\s*Ontology:\s*<([^>]*)>", re.M),
    re.compile(r"<([^>]*)>\s+(?:a|rdf:type|<http://www.w3.org/1999/02/22-rdf-syntax-ns#type>)\s+owl:Ontology"),
)


def _iri_key(iri: str) -> str:
    iri = normalise_iri(iri.strip())
    return iri.rstrip("#/")


def read_text(path: str, reporter: Reporter) -> str:
    try:
        with open(path, "rb") as f:
            data = f.read()
    except OSError as exc:
        reporter.error("E0002", f"cannot read file: {exc.strerror}", None)
        raise Abort() from None
    return data.decode("utf-8", errors="replace")


class SearchPath:
    """Maps ontology IRIs to files under the given directories (first wins)."""

    def __init__(self, dirs: list[str]):
        self.dirs = [d for d in dirs] + ([str(BUNDLED)] if BUNDLED.is_dir() else [])
        self._index: dict[str, str] | None = None

    def _build(self) -> dict[str, str]:
        index: dict[str, str] = {}
        for d in self.dirs:
            for root, subdirs, files in os.walk(d):
                subdirs.sort()
                for name in sorted(files):
                    if not name.endswith(SUFFIXES):
                        continue
                    path = os.path.join(root, name)
                    for iri in _declared_iris(path):
                        index.setdefault(_iri_key(iri), path)
        return index

    def find(self, iri: str) -> str | None:
        if self._index is None:
            self._index = self._build()
        return self._index.get(_iri_key(iri))


def _declared_iris(path: str) -> list[str]:
    try:
        with open(path, encoding="utf-8", errors="replace") as f:
            head = f.read(20000)
    except OSError:
        return []
    head = _expand_entities(head)
    out = []
    for pat in _IRI_PATTERNS:
        m = pat.search(head)
        if m and m.group(1) and not m.group(1).startswith("file:"):
            out.append(m.group(1))
    return out


def _expand_entities(text: str) -> str:
    entities = dict(re.findall(r"<!ENTITY\s+([\w.-]+)\s+[\"']([^\"']*)[\"']\s*>", text))
    return re.sub(r"&([\w.-]+);", lambda m: entities.get(m.group(1), m.group(0)), text)


def parse_file(path: str, reporter: Reporter, declared=None) -> tuple[Graph, dict]:
    """One file to a graph (old vocabulary normalised) and its spans."""
    text = read_text(path, reporter)
    fmt = sniff(text)
    if fmt == "manchester":
        from .manchester import parse_manchester

        graph, spans = parse_manchester(path, text, reporter, declared=declared)
    else:
        graph = parse_rdf(path, text, fmt, reporter)
        spans = {}
        try:
            from .sourcemap import xml_spans

            if fmt == "xml":
                spans = xml_spans(path, text)
        except ImportError:
            pass
    normalise(graph)
    return graph, spans


def ontology_iri(graph: Graph) -> str | None:
    iris = sorted(str(s) for s in graph.subjects(RDF.type, OWL.Ontology) if isinstance(s, URIRef))
    return iris[0] if iris else None


def load_closure(path: str, dirs: list[str], reporter: Reporter) -> Ontology:
    search = SearchPath(dirs + [str(Path(path).resolve().parent)])
    own, spans = parse_file(path, reporter)
    merged = Graph()
    for prefix, ns in own.namespaces():
        merged.bind(prefix, ns, override=False)
    merged += own
    files = [path]
    seen = {_iri_key(i) for i in _own_iris(own)}
    queue = sorted(str(o) for o in own.objects(None, OWL.imports))
    while queue:
        iri = queue.pop(0)
        key = _iri_key(iri)
        if key in seen:
            continue
        seen.add(key)
        found = search.find(iri)
        if found is None:
            reporter.warning("W0003", f"import not found: <{iri}> (add its folder with -I DIR)", Span(path, 1, 1))
            continue
        try:
            g, s = parse_file(found, reporter)
        except Abort:
            continue
        merged += g
        for k, v in s.items():
            spans.setdefault(k, v)
        files.append(found)
        queue.extend(sorted(str(o) for o in g.objects(None, OWL.imports)))
    return Ontology(path=path, iri=ontology_iri(own), graph=merged, own=own, spans=spans, files=files)


def _own_iris(graph: Graph) -> list[str]:
    return [str(s) for s in graph.subjects(RDF.type, OWL.Ontology) if isinstance(s, URIRef)]
