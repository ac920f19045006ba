"""Imports: resolved by ontology IRI against a search path, never the network.

Each import is looked for, in this order, in:
1. the importing file's own folder (without its subfolders), so the file
   beside the importer is the one meant, for every import, not only the
   input's;
2. the `-I DIR`s, in the order given, with their subfolders;
3. the project's bundled `ontology/` folder (a fallback: any user file
   declaring the same IRI overrides it without a word).
Every `.owl`, `.owl.in`, `.omn`, `.ttl`, `.nt`, `.rdf` file there is
indexed by the ontology IRI it declares, found by a linear scan of the head
of the file (kept in the caller's `ImportCache` by path, size and mtime).

An import `<X>` resolves to, in order of preference:
1. a file that declares ontology IRI X (old KnowRob IRIs normalised, a
   trailing `#` or `/` ignored);
2. failing that, for a `file:` / `package:` path or a KnowRob IRI only
   (`by_name_allowed`), a file whose name (without `.in`) is X's last path
   segment. This is how real files resolve:
   `file://@SRDL_PACKAGE_PATH@/owl/srdl2.owl` and
   `package://knowrob_common/owl/knowrob.owl` are build artefacts that name
   no ontology, and serve_drink.owl imports
   `http://ias.cs.tum.edu/kb/roboearth.owl` while roboearth.owl declares
   itself `http://www.roboearth.org/kb/roboearth.owl`. Warning W1003 names both.
Among several candidates: the earlier place above first, then a file
named like the IRI's last segment, then more trailing path segments in
common with the IRI (`knowrob_common/owl/knowrob.owl`), then the file
nearest the importing file, then path order. When files with different
contents declare the same IRI, warning W1004 names them all and the one
taken, once per IRI. An import nobody provides is warning W0003 naming the
IRI and the folders searched; a file importing its own IRI is W0005, once.
Each file is read once and a broken one reported once; cycles are fine.
An imported file larger than `Limits.max_import_size` is E0007 at the import.

Manchester files need to know what their imports declare (is `objectActedOn`
an object or a data property?), so their `Import:` lines are pre-scanned and
the imports loaded first; their declarations are passed to the parser.
"""
from __future__ import annotations

import hashlib
import os
import re
from dataclasses import dataclass
from importlib.resources import files
from pathlib import Path
from urllib.parse import unquote, urljoin, urlsplit

from rdflib import OWL, RDF, RDFS, Graph, Literal, URIRef

from typing import Callable

from ..diagnostics import Abort, Reporter, Span, display_path
from .ontology import Ontology
from ..limits import Limits
from ..sniff import root_of_bytes
from .rdf import decode, file_span, parse_rdf_spans, read_source, sniff, sniff_bytes
from .vocab import NEW_BASE, OLD_BASE, normalise, normalise_iri, normalise_spans

# An import source of last resort (the knowledge base, which the Session
# wires in): an ontology IRI -> (its name in diagnostics, its bytes), or None.
Fetch = Callable[[str], "tuple[str, bytes] | None"]

SUFFIXES = (".owl", ".owl.in", ".omn", ".ttl", ".nt", ".rdf", ".xml")
BUNDLED = Path(str(files("recompile.ontology")))  # package data: the bundled vocabulary
HEAD = 65536  # bytes scanned for the ontology IRI

_ENTITY = re.compile(r"<!ENTITY\s+([\w.-]+)\s+(?:\"([^\"]*)\"|'([^']*)')\s*>")
_XML_BASE = re.compile(r"xml:base\s*=\s*(?:\"([^\"]*)\"|'([^']*)')")
_XML_ONTOLOGY = re.compile(r"<owl:Ontology\b[^>]*?rdf:about\s*=\s*(?:\"([^\"]*)\"|'([^']*)')")
_OMN_ONTOLOGY = re.compile(r"^\s*Ontology:\s*<([^>]*)>", re.M)
_OMN_IMPORT = re.compile(r"^\s*Import:\s*(<[^>]*>|\S+)", re.M)
_OMN_PREFIX = re.compile(r"^\s*Prefix:\s*([\w.-]*):\s*<([^>]*)>", re.M)
_TTL_PREFIX = re.compile(r"(?:@prefix|PREFIX)\s+([\w.-]*):\s*<([^>]*)>", re.I)
_TTL_ONTOLOGY = ("owl:Ontology", "<http://www.w3.org/2002/07/owl#Ontology>")
_TTL_TYPE = ("a", "rdf:type", "<http://www.w3.org/1999/02/22-rdf-syntax-ns#type>")
_TTL_SUBJECT = re.compile(r"<[^>\s]*>|[\w.-]*:[\w.-]*")

# What a type says about an entity, for the Manchester parser's first pass.
_DECLARATION_KINDS = {
    OWL.Class: "Class", RDFS.Class: "Class", OWL.ObjectProperty: "ObjectProperty",
    OWL.DatatypeProperty: "DataProperty", OWL.AnnotationProperty: "AnnotationProperty",
    OWL.NamedIndividual: "NamedIndividual", RDFS.Datatype: "Datatype",
    OWL.TransitiveProperty: "ObjectProperty", OWL.SymmetricProperty: "ObjectProperty",
    OWL.AsymmetricProperty: "ObjectProperty", OWL.ReflexiveProperty: "ObjectProperty",
    OWL.IrreflexiveProperty: "ObjectProperty", OWL.InverseFunctionalProperty: "ObjectProperty",
}


def iri_key(iri: str) -> str:
    """The form in which two ontology IRIs are compared."""
    return normalise_iri(iri.strip()).rstrip("#/")


def _stem(name: str) -> str:
    return name[:-3] if name.endswith(".in") else name


def _segments(iri: str) -> list[str]:
    """The path segments of an IRI, `package://pkg/owl/x.owl` -> [pkg, owl, x.owl]."""
    parts = urlsplit(iri.strip())
    path = unquote(parts.path)
    segs = [s for s in path.split("/") if s]
    if parts.scheme == "package" and parts.netloc:
        segs.insert(0, parts.netloc)
    return segs


def _turtle_ontologies(head: str):
    """The subjects of `S a owl:Ontology` in a Turtle head, found from each
    `owl:Ontology` by reading the two words before it: linear in the head
    (a regex tried at every position backtracks quadratically on a long line)."""
    for obj in _TTL_ONTOLOGY:
        i = head.find(obj)
        while i >= 0:
            before = head[max(0, i - 2048):i].split()  # an IRI longer than 2 KB is not an ontology's
            if len(before) >= 2 and before[-1] in _TTL_TYPE and _TTL_SUBJECT.fullmatch(before[-2]):
                yield before[-2]
            i = head.find(obj, i + len(obj))


class ImportCache:
    """What reading imports learnt, kept by its owner (a `Session`) between
    loads: the ontology IRIs each file's head declares, and the parsed
    graphs of imported files, keyed by path, size and mtime (a changed file
    is read again). Library code holds no such state itself: a long-running
    host owns, and can drop, its caches."""

    def __init__(self) -> None:
        self.heads: dict[tuple[str, int, int], tuple[str, ...]] = {}
        # (path, size, mtime, display, declarations) -> (graph, spans, diagnostics). The
        # graphs are shared, so they are only ever merged into new graphs, never handed out.
        self.parsed: dict[tuple, tuple[Graph, dict, list]] = {}


def declared_iris(path: str, cache: ImportCache | None = None) -> tuple[str, ...]:
    """The ontology IRIs a file declares, from its head only."""
    try:
        st = os.stat(path)
    except OSError:
        return ()
    heads = cache.heads if cache is not None else {}
    key = (path, st.st_size, st.st_mtime_ns)
    if key not in heads:
        try:
            with open(path, "rb") as f:
                head = f.read(HEAD).decode("utf-8", errors="replace")
        except OSError:
            head = ""
        heads[key] = tuple(_scan_head(path, head))
    return heads[key]


def _scan_head(path: str, head: str) -> list[str]:
    fmt = sniff(head) if head.strip() else "none"
    found: list[str] = []
    if fmt == "xml":
        entities = {m.group(1): m.group(2) if m.group(2) is not None else m.group(3) for m in _ENTITY.finditer(head)}
        expand = lambda s: re.sub(r"&([\w.-]+);", lambda m: entities.get(m.group(1), m.group(0)), s)  # noqa: E731
        base_m = _XML_BASE.search(head)
        base = expand(base_m.group(1) or base_m.group(2) or "") if base_m else Path(path).resolve().as_uri()
        m = _XML_ONTOLOGY.search(head)
        if m:
            found.append(urljoin(base, expand(m.group(1) if m.group(1) is not None else m.group(2))))
    elif fmt == "manchester":
        found += [m.group(1) for m in _line_matches(_OMN_ONTOLOGY, "Ontology:", head)][:1]
    elif fmt == "turtle":
        prefixes = dict(_TTL_PREFIX.findall(head))
        for term in _turtle_ontologies(head):
            if term.startswith("<"):
                found.append(term[1:-1])
            elif term.split(":", 1)[0] in prefixes:
                found.append(prefixes[term.split(":", 1)[0]] + term.split(":", 1)[1])
    return [iri for iri in found if iri and not iri.startswith("file:")]


def by_name_allowed(iri: str) -> bool:
    """May `iri` resolve to a file that is only named like it? Yes for paths of
    another machine (`file:`, `package:`: build artefacts that name no
    ontology) and for the KnowRob vocabulary, whose files were renamed with
    their hosts (serve_drink.owl imports `http://ias.cs.tum.edu/kb/roboearth.owl`,
    which declares itself `http://www.roboearth.org/kb/roboearth.owl`); not
    for any other web IRI, which names a document somewhere else."""
    scheme = urlsplit(iri.strip()).scheme.lower()
    return scheme in ("file", "package") or normalise_iri(iri.strip()).startswith(NEW_BASE)


@dataclass(frozen=True)
class Resolution:
    """Where an import went: the file (None: nowhere), whether only its file
    name matched (no file declares the IRI), and the other files that declare
    the IRI too and lost (the bundled vocabulary never counts: it is the
    fallback any user file overrides)."""
    path: str | None
    by_name: bool = False
    others: tuple[str, ...] = ()

    def rivals(self) -> tuple[str, ...]:
        """The `others` whose contents differ from the file taken (read and
        hashed here, so only when a warning may be due)."""
        return _distinct(self.path, list(self.others)) if self.others else ()


class SearchPath:
    """Maps ontology IRIs to files, for one importing file at a time, in this
    order: the importing file's own folder (without subfolders), then each
    of `dirs` (the `-I`s, in the order given, with their subfolders), then
    the bundled vocabulary. A folder is indexed once, when first needed."""

    def __init__(self, dirs: list[str], cache: ImportCache | None = None):
        self.dirs: list[str] = []
        for d in [*dirs, *([str(BUNDLED)] if BUNDLED.is_dir() else [])]:
            d = os.path.abspath(d)
            if d not in self.dirs:
                self.dirs.append(d)
        self.bundled = len(self.dirs) - 1 if BUNDLED.is_dir() else None  # its rank
        self.cache = cache
        self._tree: _Index | None = None  # the -I folders and the bundled vocabulary
        self._folders: dict[str, _Index] = {}  # importing file's folder -> its files

    def _index(self, folder: str) -> _Index:
        if folder not in self._folders:
            try:
                names = sorted(e.name for e in os.scandir(folder) if e.is_file())
            except OSError:
                names = []
            self._folders[folder] = _Index.of([(-1, os.path.join(folder, n)) for n in names], self.cache)
        return self._folders[folder]

    def _dirs_index(self) -> _Index:
        if self._tree is None:
            files: list[tuple[int, str]] = []
            for rank, d in enumerate(self.dirs):
                for root, subdirs, names in os.walk(d):
                    subdirs[:] = sorted(s for s in subdirs if not s.startswith((".", "__")))
                    files += [(rank, os.path.join(root, n)) for n in sorted(names)]
            self._tree = _Index.of(files, self.cache)
        return self._tree

    def resolve(self, iri: str, importer: str, any_name: bool = False) -> Resolution:
        """The file providing ontology `iri` for `importer` (the importer itself
        when it declares `iri`). A file found by name only (no file declares
        the IRI) is taken for an import only when `by_name_allowed`; with
        `any_name`, for any IRI: looking for a map or an SRDL vocabulary by its
        document's name is a guess that is checked afterwards."""
        importer = os.path.abspath(importer)
        near, far = self._index(os.path.dirname(importer)), self._dirs_index()
        segs = _segments(iri)
        declaring = _first_rank_per_path(near.by_iri.get(iri_key(iri), []) + far.by_iri.get(iri_key(iri), []))
        if any(path == importer for _, path in declaring):
            return Resolution(importer)
        if declaring:
            best = self._best(declaring, segs, importer)
            others = tuple(sorted(p for rank, p in declaring if rank != self.bundled and p != best))
            return Resolution(best, others=others)
        if not any_name and not by_name_allowed(iri):
            return Resolution(None)
        name = segs[-1] if segs else ""
        by_name = [c for c in _first_rank_per_path(near.by_name.get(name, []) + far.by_name.get(name, []))
                   if c[1] != importer] if name else []
        if by_name:
            return Resolution(self._best(by_name, segs, importer), by_name=True)
        return Resolution(None)

    def searched(self, importer: str) -> list[str]:
        """The folders searched for `importer`'s imports, in order."""
        return [os.path.dirname(os.path.abspath(importer)), *self.dirs]

    def find(self, iri: str) -> str | None:
        """The file declaring `iri` (or named like it) under `dirs`, from nowhere in particular."""
        return self.resolve(iri, os.path.join(self.dirs[0] if self.dirs else ".", "-"), any_name=True).path

    @staticmethod
    def _best(candidates: list[tuple[int, str]], segs: list[str], importer: str) -> str:
        def rank(c: tuple[int, str]):
            dir_rank, path = c
            parts = Path(path).parts
            named = _stem(parts[-1]) == (segs[-1] if segs else None)
            trailing = 0
            for a, b in zip(reversed(parts[:-1]), reversed(segs[:-1])):
                if a != b:
                    break
                trailing += 1
            near = len(os.path.commonpath([path, importer]))
            return (dir_rank, not named, -trailing, -near, path)

        return min(candidates, key=rank)[1]


@dataclass(frozen=True)
class _Index:
    """The ontology files of some folders by declared IRI and by file name:
    (search rank, absolute path) lists."""
    by_iri: dict[str, list[tuple[int, str]]]
    by_name: dict[str, list[tuple[int, str]]]

    @staticmethod
    def of(files: list[tuple[int, str]], cache: ImportCache | None) -> "_Index":
        by_iri: dict[str, list[tuple[int, str]]] = {}
        by_name: dict[str, list[tuple[int, str]]] = {}
        for rank, path in files:
            name = os.path.basename(path)
            if not name.endswith(SUFFIXES):
                continue
            by_name.setdefault(_stem(name), []).append((rank, path))
            for iri in declared_iris(path, cache):
                by_iri.setdefault(iri_key(iri), []).append((rank, path))
        return _Index(by_iri, by_name)


def _first_rank_per_path(candidates: list[tuple[int, str]]) -> list[tuple[int, str]]:
    """Each path once, at its earliest rank (a folder under -I can also be the importer's)."""
    best: dict[str, int] = {}
    for rank, path in candidates:
        best[path] = min(rank, best.get(path, rank))
    return [(rank, path) for path, rank in best.items()]


def _distinct(taken: str, others: list[str]) -> tuple[str, ...]:
    """The files among `others` whose bytes differ from `taken`'s (a verbatim
    copy declaring the same IRI is no conflict), sorted."""
    def digest(path: str) -> bytes | None:
        try:
            return hashlib.sha256(Path(path).read_bytes()).digest()
        except OSError:
            return None
    mine = digest(taken)
    return tuple(sorted(p for p in set(others) if digest(p) != mine))


def import_iris(graph: Graph) -> list[str]:
    """What a graph imports, sorted (only the ontology header's imports count,
    but real files put them nowhere else)."""
    return sorted({str(o) for o in graph.objects(None, OWL.imports) if isinstance(o, URIRef)})


def _line_matches(pattern: re.Pattern, keyword: str, text: str):
    """`pattern.finditer(text)` for a pattern `^\\s*KEYWORD...` (re.M), found
    from the keyword's occurrences instead of trying `^\\s*` at every line
    of a large file. Same matches: a match
    can only start at the start of the keyword's line, after whitespace."""
    find, end = text.find, 0
    i = find(keyword)
    while i >= 0:
        line_start = text.rfind("\n", 0, i) + 1
        if line_start >= end and text[line_start:i].isspace() or line_start == i:
            m = pattern.match(text, line_start)
            if m is not None:
                yield m
                end = m.end()
                i = find(keyword, max(end, i + 1))
                continue
        i = find(keyword, i + 1)


def prescan_manchester_imports(text: str) -> list[str]:
    """The IRIs of a Manchester file's `Import:` lines, without parsing it.
    Only the header may have them, so the scan stops at the first line that
    starts a frame (a large recipe is not read twice more)."""
    from .manchester_frames import FRAME_KEYWORDS  # a Manchester file: lark is loaded anyway

    first = re.search(r"^(?:%s):" % "|".join(FRAME_KEYWORDS), text, re.M)
    if first is not None:
        text = text[:first.start()]
    prefixes = {m.group(1): m.group(2) for m in _line_matches(_OMN_PREFIX, "Prefix:", text)}
    out = []
    for m in _line_matches(_OMN_IMPORT, "Import:", text):
        term = m.group(1)
        if term.startswith("<"):
            out.append(term[1:-1])
        elif ":" in term and term.split(":", 1)[0] in prefixes:
            out.append(prefixes[term.split(":", 1)[0]] + term.split(":", 1)[1])
    return out


def declarations(graphs: list[Graph]) -> dict[str, str]:
    """IRI -> 'Class' | 'ObjectProperty' | 'DataProperty' | 'AnnotationProperty' |
    'NamedIndividual' | 'Datatype', from the typing triples of `graphs`."""
    out: dict[str, str] = {}
    for g in graphs:
        for t, kind in _DECLARATION_KINDS.items():
            for s in g.subjects(RDF.type, t):
                if isinstance(s, URIRef):
                    # A property declared both ways keeps its first kind; punned
                    # class/individual names stay what they were first.
                    out.setdefault(str(s), kind)
    return out


# XML files recompile reads elsewhere, by their root element: what each is, and where it goes.
_NOT_ONTOLOGIES = {
    "robot": ("this is a URDF robot description, not an ontology",
              ("to match or run a recipe with this robot, give it as `--robot FILE`; to print the "
               "self-model recompile derives from it, `recompile FILE --emit robot`",)),
    "root": ("this is a BehaviorTree.CPP XML, not an ontology",
             ("recompile runs it (`recompile FILE --run`) and prints it (`--emit tree` or `--emit xml`)",)),
}


def refuse_non_ontology_xml(path: str, data: bytes, reporter: Reporter) -> None:
    """Report E0008 and raise `Abort` when `data` is an XML file that is no
    ontology but one recompile reads elsewhere (a URDF, a BehaviorTree.CPP
    tree), naming what it is and what to do with it; return otherwise."""
    known = _NOT_ONTOLOGIES.get(root_of_bytes(data) or "")
    if known is not None:
        message, notes = known
        reporter.error("E0008", message, file_span(path), notes=notes)
        raise Abort()


def parse_file(path: str, reporter: Reporter, declared=None, data: bytes | None = None,
               limits: Limits = Limits()) -> tuple[Graph, dict]:
    """One file to a graph (old vocabulary normalised) and its spans."""
    if data is None:
        data = read_source(path, reporter)
    fmt = sniff_bytes(data)
    if fmt == "xml":
        refuse_non_ontology_xml(path, data, reporter)
    if fmt == "manchester":
        from .manchester import parse_manchester  # lark and the grammar: only for a Manchester file

        text = decode(path, data, reporter)
        graph, spans = parse_manchester(path, text, reporter, declared=declared, limits=limits)
        # An old-namespace IRI can only come from the text: a full IRI or a
        # prefix's namespace (local names hold no '/', so the namespace itself
        # spells the whole old base). Without one there is nothing to rewrite,
        # and the two passes over every triple and span are skipped.
        stale = OLD_BASE in text
    else:
        graph, spans = parse_rdf_spans(path, data, fmt, reporter, limits)
        stale = True
    if stale:
        normalise(graph)
        spans = normalise_spans(spans)
    _check_literals(path, graph, spans, reporter)
    return graph, spans


def _bind_prefixes(merged: Graph, own: Graph) -> Graph:
    for prefix, ns in sorted(own.namespaces()):
        merged.bind(prefix, ns, override=False)
    return merged


def _check_literals(path: str, graph: Graph, spans: dict, reporter: Reporter) -> None:
    """W0004 for literals whose text is not of their datatype ("x"^^xsd:integer):
    kept as written, but worth knowing before a step uses one as a number."""
    nm = graph.namespace_manager
    literals = {o for o in graph.objects() if isinstance(o, Literal)}
    bad = sorted({(s, o) for o in literals if o.ill_typed for s in graph.subjects(None, o)},
                 key=lambda so: (str(so[0]), str(so[1])))
    for s, o in bad[:5]:
        reporter.warning("W0004", f"literal {o.n3(nm)} is not a valid "
                         f"{nm.normalizeUri(o.datatype)}", spans.get(s) or file_span(path))
    if len(bad) > 5:
        reporter.warning("W0004", f"{len(bad) - 5} more ill-typed literals", file_span(path))


def ontology_iri(graph: Graph) -> str | None:
    iris = sorted(str(s) for s in graph.subjects(RDF.type, OWL.Ontology) if isinstance(s, URIRef))
    return iris[0] if iris else None


def _parse_import(path: str, display: str, reporter: Reporter, data: bytes, declared,
                  cache: ImportCache | None, limits: Limits, fetched: bool = False) -> tuple[Graph, dict]:
    """An imported file parsed, once per cache: a compile that imports
    knowrob.owl twice (or a test session loading the corpus) parses it once,
    and its diagnostics are replayed."""
    if cache is None:
        return parse_file(display, reporter, declared=declared, data=data, limits=limits)
    if fetched:  # no file: known by its content
        where = (path, len(data), hashlib.sha256(data).hexdigest())
    else:
        st = os.stat(path)
        where = (os.path.abspath(path), st.st_size, st.st_mtime_ns)
    key = (*where, display, tuple(sorted(declared.items())) if declared else (), limits)
    if key not in cache.parsed:
        local = Reporter()
        try:
            graph, spans = parse_file(display, local, declared=declared, data=data, limits=limits)
        finally:
            reporter.extend(local.diagnostics)
        cache.parsed[key] = (graph, spans, list(local.diagnostics))
        return graph, spans
    graph, spans, diagnostics = cache.parsed[key]
    reporter.extend(diagnostics)
    return graph, spans


class _Closure:
    """Loads a file and everything it imports, each file once."""

    def __init__(self, root: str, dirs: list[str], reporter: Reporter, cache: ImportCache | None, limits: Limits,
                 data: bytes | None = None, fetch: Fetch | None = None):
        self.search = SearchPath(dirs, cache=cache)
        self.cache = cache
        self.limits = limits
        self.reporter = reporter
        self.root, self.root_data = root, data  # the input's bytes when it is not on disk (stdin)
        self.fetch = fetch
        self.fetched: dict[str, bytes] = {}  # name -> bytes of imports the fetch gave
        self.graphs: dict[str, Graph] = {}  # absolute path -> graph, in load order
        self.spans: dict = {}
        self.files: list[str] = []
        self.loading: set[str] = set()
        self.failed: set[str] = set()  # imports that could not be read: reported once
        self.self_imports: set[str] = set()  # files that import themselves: warned once
        self.contested: set[str] = set()  # ontology IRIs declared by several files: warned once

    def load(self, path: str, display: str, imported_at: Span | None) -> Graph | None:
        key = path if path in self.fetched else os.path.abspath(path)
        if key in self.graphs or key in self.loading or key in self.failed:
            return self.graphs.get(key)  # a cycle: fine, the file is already on its way
        self.loading.add(key)
        try:
            if imported_at is not None:
                self.check_size(path, display, imported_at)
            given = self.root_data if imported_at is None and display == self.root else self.fetched.get(path)
            data = read_source(display, self.reporter, given)
            declared = None
            if sniff_bytes(data) == "manchester":
                # Imports first, so the parser knows their entities' kinds.
                text = decode(display, data, self.reporter)
                for iri in prescan_manchester_imports(text):
                    self.load_import(iri, display)
                declared = declarations(list(self.graphs.values()))
            if imported_at is None:  # the input itself: a fresh graph the caller may change
                graph, spans = parse_file(display, self.reporter, declared=declared, data=data, limits=self.limits)
            else:
                graph, spans = _parse_import(path, display, self.reporter, data, declared, self.cache, self.limits,
                                             fetched=path in self.fetched)
        except Abort:
            if imported_at is None:
                raise
            self.failed.add(key)
            return None
        finally:
            self.loading.discard(key)
        self.graphs[key] = graph
        self.files.append(display)
        for node, span in spans.items():
            self.spans.setdefault(node, span)  # the earlier files' spans win
        for iri in import_iris(graph):
            self.load_import(iri, display)
        return graph

    def check_size(self, path: str, display: str, imported_at: Span) -> None:
        """An imported file over `Limits.max_import_size` is not read (reported at the import)."""
        try:
            size = len(self.fetched[path]) if path in self.fetched else os.path.getsize(path)
        except OSError:
            return  # read_source reports it
        if size > self.limits.max_import_size:
            self.reporter.error("E0007", f"imported file {display} has {size:,} bytes, more than "
                                f"{self.limits.max_import_size:,} (the import size limit; raise it with "
                                "--max-import-size BYTES)", imported_at)
            raise Abort()

    def load_import(self, iri: str, importer: str) -> None:
        found = self.search.resolve(iri, importer)
        if found.path is None and self.fetch is not None and self.fetch_import(iri, importer):
            return
        if found.path is None:
            self.reporter.warning("W0003", f"import not found: <{iri}>", file_span(importer),
                                  notes=("searched, in order: " + ", ".join(self.search.searched(importer)),
                                         "add the folder that holds it with -I DIR"))
            return
        shown = display_path(found.path)
        if os.path.abspath(found.path) == os.path.abspath(importer):
            if found.path not in self.self_imports:
                self.self_imports.add(found.path)
                self.reporter.warning("W0005", f"this file imports itself (<{iri}>): nothing to import",
                                      file_span(importer))
            return
        if found.by_name and os.path.abspath(found.path) not in self.graphs:
            self.reporter.warning("W1003", f"no ontology declares <{iri}>; using {shown}, which has its "
                                  "file name", file_span(importer),
                                  notes=(f"declare <{iri}> in {shown}, or import the IRI it declares",))
        rivals = ()
        if found.others and iri_key(iri) not in self.contested:
            self.contested.add(iri_key(iri))  # compared once per IRI
            rivals = found.rivals()
        if rivals:
            others = ", ".join(display_path(p) for p in rivals)
            self.reporter.warning("W1004", f"<{iri}> is declared by {shown} and by {others}; using {shown}",
                                  file_span(importer),
                                  notes=("imports are looked for in the importing file's folder, then in the "
                                         "-I folders in the order given, then in the bundled vocabulary",))
        self.load(found.path, shown, file_span(importer))

    def fetch_import(self, iri: str, importer: str) -> bool:
        """Ask the fetch for an import no folder provides; loaded from its bytes."""
        got = self.fetch(iri)
        if got is None:
            return False
        name, data = got
        if name not in self.fetched:
            self.fetched[name] = data
            self.reporter.remember_source(name, data.decode("utf-8", errors="replace"))  # shown under diagnostics
            self.reporter.note("N1004", f"<{iri}> is in no folder searched; using {name} from the knowledge base",
                               file_span(importer))
        self.load(name, name, file_span(importer))
        return True


def load_closure(path: str, dirs: list[str], reporter: Reporter, cache: ImportCache | None = None,
                 limits: Limits = Limits(), also: list[str] = (), data: bytes | None = None,
                 fetch: Fetch | None = None) -> Ontology:
    """`path` (its bytes in `data` when it is standard input), the files in
    `also` merged in as imports are, and everything they import; an import
    found nowhere on the search path is asked of `fetch` (the knowledge base)."""
    also = list(also)
    closure = _Closure(path, dirs, reporter, cache, limits, data, fetch)
    own = closure.load(path, path, None)
    for extra in also:  # further input files join as imports of the first do
        closure.load(extra, extra, file_span(path))
    # the input first, then its imports in load order (a Manchester file loads its imports first)
    files = [path] + [f for f in closure.files if f != path]
    merged = _bind_prefixes(Graph(store="SimpleMemory"), own)
    merged += own
    for graph in closure.graphs.values():
        if graph is not own:
            merged += graph
    return Ontology(path=path, iri=ontology_iri(own), graph=merged, own=own, spans=closure.spans, files=files)
