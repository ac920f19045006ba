"""The knowledge base's one interface, written once over three primitives.

`KnowledgeBase` is what the command line, the finders and the compiler use:

- `select(sparql)`      rows of a SELECT, each a dict variable -> value
                        (IRIs and strings as str, numbers as int/float, booleans as bool);
                        `ask(sparql)` an ASK's answer
- `construct(sparql)`   a CONSTRUCT/DESCRIBE's triples as N-Triples text
- `upload(entry)`       store a new entry (version 1); `update(id, entry)` version N+1
- `get(id, version)`    the stored file and its attachments (`Stored`)
- `delete(id)`, `list(kind)`, `entry_for_ontology(iri)`, `versions(id)`

A store implements `select`, `construct` and `apply(update)`, the last
applying one SPARQL UPDATE request as one transaction (the embedded store:
one pyoxigraph `update`; a server: one request). Every write here is a
single such request whose WHERE clause re-checks what it relies on (no
entry of that identifier yet; the latest version still N), so two writers
never interleave into a half-entry, and a conflicting write changes nothing
and is reported. The layout of what is written is layout.py's.
"""
from __future__ import annotations

import base64
import uuid
from abc import ABC, abstractmethod
from dataclasses import dataclass

from ..compiler.diagnostics import a_or_an
from . import sparql
from .index import Index, hierarchy_prune, index_quads
from .layout import ATTACHMENTS, KB, META, content_iri, entry_iri, version_graph

RDF_TYPE = "http://www.w3.org/1999/02/22-rdf-syntax-ns#type"


class KBError(Exception):
    """A knowledge base problem a user can act on. `where` is what it is
    about (the store's folder or URL, an identifier, a file); `code` the
    diagnostic code (docs/knowledge-base.md)."""

    def __init__(self, code: str, message: str, where: str = ""):
        super().__init__(message)
        self.code, self.message, self.where = code, message, where


@dataclass(frozen=True)
class Attachment:
    """A binary file an entry carries: its name (a relative path, as the
    entry links to it), size, hash and, when read, its bytes."""

    name: str
    sha256: str
    size: int
    data: bytes | None = None


@dataclass(frozen=True)
class Version:
    """One stored version of an entry: its metadata record."""

    kind: str
    id: str
    version: int
    sha256: str
    file_name: str
    syntax: str
    description: str
    uploader: str
    uploaded: str  # UTC, ISO 8601
    ontologies: tuple[str, ...] = ()
    attachments: tuple[Attachment, ...] = ()

    @property
    def graph(self) -> str:
        """The named graph holding this version's triples."""
        return version_graph(self.kind, self.id, self.version)


@dataclass(frozen=True)
class Entry:
    """An entry as `list` shows it: its latest version's record."""

    kind: str
    id: str
    latest: int
    description: str


@dataclass(frozen=True)
class Stored:
    """What `get` returns: the version's record, the file's bytes as
    uploaded and the attachments with their bytes."""

    version: Version
    source: bytes
    attachments: tuple[Attachment, ...]

    def files(self) -> list[tuple[str, bytes]]:
        """(name, bytes) of the file as uploaded and of each attachment: what
        `get -o DIR` and `--download` write (names checked by the caller)."""
        return [(self.version.file_name, self.source)] + [(a.name, a.data or b"") for a in self.attachments]


@dataclass(frozen=True)
class NewVersion:
    """What an upload writes (entries.py builds it from a file): the file's
    graph as SPARQL triples, its bytes, its metadata, its attachments."""

    kind: str
    id: str
    triples: str  # sparql.triples(graph)
    source: bytes
    sha256: str
    file_name: str
    syntax: str
    description: str
    uploader: str
    uploaded: str
    ontologies: tuple[str, ...] = ()
    attachments: tuple[Attachment, ...] = ()  # with their bytes
    index: Index = Index()  # what `find` reads of it (index.py), written with it


def kb_term(term: str) -> str:
    """A term of the metadata vocabulary (layout.KB), as SPARQL writes it."""
    return sparql.iri(KB + term)


class KnowledgeBase(ABC):
    """See the module docstring. `location` names the store in messages."""

    location: str = ""

    # --- what a store implements ------------------------------------------

    @abstractmethod
    def select(self, query: str) -> list[dict]:
        """The rows of a SPARQL SELECT (of an ASK: `[{"result": bool}]`)."""

    @abstractmethod
    def construct(self, query: str) -> str:
        """The triples of a SPARQL CONSTRUCT or DESCRIBE, as N-Triples."""

    @abstractmethod
    def results(self, query: str):
        """A query's answer as pyoxigraph's result objects (QuerySolutions,
        QueryBoolean, or triples), whatever its form: `recompile kb query`.
        KBError E0814 for a malformed query, with the parser's message."""

    @abstractmethod
    def apply(self, update: str) -> None:
        """One SPARQL UPDATE request, as one transaction."""

    def ask(self, query: str) -> bool:
        """The answer of a SPARQL ASK."""
        return bool(self.select(query)[0]["result"])

    def close(self) -> None:
        """Let go of the store (the embedded store's lock)."""

    def __enter__(self):
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    # --- reading ----------------------------------------------------------

    def list(self, kind: str | None = None) -> list[Entry]:
        """Every entry (of `kind`), by identifier."""
        where = f"?e {kb_term('kind')} {sparql.literal(kind)} ." if kind else ""
        rows = self.select(f"""SELECT ?id ?kind ?latest ?description WHERE {{ GRAPH {sparql.iri(META)} {{
            ?e a {kb_term('Entry')} ; {kb_term('id')} ?id ; {kb_term('kind')} ?kind ; {kb_term('latest')} ?latest ;
               {kb_term('current')} ?v . {where}
            OPTIONAL {{ ?v {kb_term('description')} ?description }} }} }}""")
        entries = [Entry(r["kind"], r["id"], int(r["latest"]), r.get("description") or "") for r in rows]
        return sorted(entries, key=lambda e: (e.id, e.kind))

    def entry(self, identifier: str) -> Entry | None:
        rows = self.select(f"""SELECT ?kind ?latest ?description WHERE {{ GRAPH {sparql.iri(META)} {{
            ?e a {kb_term('Entry')} ; {kb_term('id')} {sparql.literal(identifier)} ; {kb_term('kind')} ?kind ;
               {kb_term('latest')} ?latest ; {kb_term('current')} ?v .
            OPTIONAL {{ ?v {kb_term('description')} ?description }} }} }}""")
        if not rows:
            return None
        r = min(rows, key=lambda r: r["kind"])
        return Entry(r["kind"], identifier, int(r["latest"]), r.get("description") or "")

    def version(self, identifier: str, version: int | None = None) -> Version:
        """The record of `identifier`'s version (the latest when None);
        KBError E0803 when there is no such entry or version."""
        entry = self.entry(identifier)
        if entry is None:
            raise KBError("E0803", f"no entry {identifier} in the knowledge base {self.location}", identifier)
        n = entry.latest if version is None else version
        v = sparql.iri(version_graph(entry.kind, identifier, n))
        rows = self.select(f"""SELECT ?p ?o WHERE {{ GRAPH {sparql.iri(META)} {{
            {v} a {kb_term('Version')} ; ?p ?o }} }}""")
        if not rows:
            raise KBError("E0803", f"{identifier} has no version {n} (versions 1 to {entry.latest})",
                          f"{identifier}@{n}")
        fields: dict[str, list] = {}
        for r in rows:
            fields.setdefault(r["p"], []).append(r["o"])

        def one(term: str, default=""):
            values = fields.get(KB + term)
            return values[0] if values else default

        atts = self.select(f"""SELECT ?name ?sha ?size WHERE {{ GRAPH {sparql.iri(META)} {{
            {v} {kb_term('attachment')} ?a . ?a {kb_term('name')} ?name ; {kb_term('content')} ?c }}
            GRAPH {sparql.iri(ATTACHMENTS)} {{ ?c {kb_term('sha256')} ?sha ; {kb_term('size')} ?size }} }}""")
        return Version(kind=entry.kind, id=identifier, version=n, sha256=one("sha256"),
                       file_name=one("fileName"), syntax=one("syntax"), description=one("description"),
                       uploader=one("uploader"), uploaded=str(one("uploaded")),
                       ontologies=tuple(sorted(fields.get(KB + "ontology", ()))),
                       attachments=tuple(sorted((Attachment(a["name"], a["sha"], int(a["size"])) for a in atts),
                                                key=lambda a: a.name)))

    def versions(self, identifier: str) -> list[Version]:
        latest = self.version(identifier)
        return [self.version(identifier, n) for n in range(1, latest.version)] + [latest]

    def get(self, identifier: str, version: int | None = None) -> Stored:
        """The file as it was uploaded, and its attachments with their bytes."""
        record = self.version(identifier, version)
        rows = self.select(f"""SELECT ?source WHERE {{ GRAPH {sparql.iri(META)} {{
            {sparql.iri(record.graph)} {kb_term('source')} ?source }} }}""")
        source = base64.b64decode(rows[0]["source"]) if rows else b""
        attachments = []
        for a in record.attachments:
            got = self.select(f"""SELECT ?bytes WHERE {{ GRAPH {sparql.iri(ATTACHMENTS)} {{
                {sparql.iri(content_iri(a.sha256))} {kb_term('bytes')} ?bytes }} }}""")
            data = base64.b64decode(got[0]["bytes"]) if got else b""
            attachments.append(Attachment(a.name, a.sha256, a.size, data))
        return Stored(record, source, tuple(attachments))

    def graph(self, identifier: str, version: int | None = None) -> str:
        """The triples of a version, as N-Triples (what the finders query)."""
        return self.graph_triples(self.version(identifier, version).graph)

    def graph_triples(self, graph: str) -> str:
        """The triples of the named graph `graph`, as N-Triples."""
        return self.construct(f"CONSTRUCT {{ ?s ?p ?o }} WHERE {{ GRAPH {sparql.iri(graph)} {{ ?s ?p ?o }} }}")

    def entry_for_ontology(self, ontology: str) -> Entry | None:
        """The entry whose current version declares the ontology IRI
        `ontology` (compared without a trailing `#` or `/`), or None."""
        bare = ontology.rstrip("#/")
        rows = self.select(f"""SELECT ?id ?o WHERE {{ GRAPH {sparql.iri(META)} {{
            ?e {kb_term('id')} ?id ; {kb_term('current')} ?v . ?v {kb_term('ontology')} ?o .
            FILTER (STR(?o) IN ({sparql.literal(bare)}, {sparql.literal(bare + '#')}, {sparql.literal(bare + '/')})) }} }}""")
        ids = sorted({r["id"] for r in rows})
        return self.entry(ids[0]) if ids else None

    # --- writing ----------------------------------------------------------

    def upload(self, new: NewVersion) -> int:
        """Store `new` as version 1 of a new entry; KBError E0808 when an
        entry of that identifier exists (of any kind). Returns 1."""
        absent = f"""FILTER NOT EXISTS {{ GRAPH {sparql.iri(META)} {{ ?any {kb_term('id')} {sparql.literal(new.id)} }} }}"""
        e = sparql.iri(entry_iri(new.kind, new.id))
        entry = f"""{e} a {kb_term('Entry')} ; {kb_term('kind')} {sparql.literal(new.kind)} ;
            {kb_term('id')} {sparql.literal(new.id)} ; {kb_term('latest')} {sparql.integer(1)} ;
            {kb_term('current')} {sparql.iri(version_graph(new.kind, new.id, 1))} ."""
        write = uuid.uuid4().hex
        self.apply(f"INSERT {{ {self._version_quads(new, 1, entry, write)} }} WHERE {{ {absent} }}")
        if not self._took_effect(new, 1, write):
            raise KBError("E0808", f"an entry {new.id} is already in the knowledge base {self.location}: "
                          f"`recompile kb update {new.id} FILE` adds a version, --id ID names a new entry", new.id)
        return 1

    def update(self, identifier: str, new: NewVersion) -> int:
        """Store `new` as the next version of `identifier`; earlier versions
        stay readable. Returns the new version's number."""
        current = self.entry(identifier)
        if current is None:
            raise KBError("E0803", f"no entry {identifier} in the knowledge base {self.location} "
                          "(`recompile kb upload FILE` adds one)", identifier)
        if new.kind != current.kind:
            raise KBError("E0812", f"{identifier} is {a_or_an(current.kind)} entry, and this file holds {a_or_an(new.kind)}",
                          identifier)
        n = current.latest + 1
        e = sparql.iri(entry_iri(current.kind, identifier))
        old_latest, old_current = sparql.integer(current.latest), sparql.iri(
            version_graph(current.kind, identifier, current.latest))
        entry = f"{e} {kb_term('latest')} {sparql.integer(n)} ; {kb_term('current')} {sparql.iri(version_graph(new.kind, identifier, n))} ."
        write = uuid.uuid4().hex
        self.apply(f"""DELETE {{ GRAPH {sparql.iri(META)} {{ {e} {kb_term('latest')} {old_latest} ; {kb_term('current')} {old_current} }} }}
            INSERT {{ {self._version_quads(new, n, entry, write)} }}
            WHERE {{ GRAPH {sparql.iri(META)} {{ {e} {kb_term('latest')} {old_latest} }} }} ;
            {hierarchy_prune(version_graph(current.kind, identifier, current.latest))}""")
        if not self._took_effect(new, n, write):
            raise KBError("E0813", f"{identifier} was changed by another writer while this update was sent: "
                          "nothing was stored; try again", identifier)
        return n

    def delete(self, identifier: str) -> int:
        """Remove every version of `identifier` and the attachment contents
        no other version uses; returns how many versions there were."""
        current = self.entry(identifier)
        if current is None:
            raise KBError("E0803", f"no entry {identifier} in the knowledge base {self.location}", identifier)
        e = sparql.iri(entry_iri(current.kind, identifier))
        meta, att = sparql.iri(META), sparql.iri(ATTACHMENTS)
        graphs = [version_graph(current.kind, identifier, n) for n in range(1, current.latest + 1)]
        drops = " ;\n".join(f"DROP SILENT GRAPH {sparql.iri(g)}" for g in graphs)
        # The metadata first (so the entry is no longer current), then the
        # class edges only its current version stated, then its graphs.
        self.apply(f"""DELETE {{ GRAPH {meta} {{ ?a ?ap ?ao }} }} WHERE {{ GRAPH {meta} {{ ?v {kb_term('entry')} {e} ; {kb_term('attachment')} ?a . ?a ?ap ?ao }} }} ;
            DELETE {{ GRAPH {meta} {{ ?a ?ap ?ao }} }} WHERE {{ GRAPH {meta} {{ ?v {kb_term('entry')} {e} ; {kb_term('address')} ?a . ?a ?ap ?ao }} }} ;
            DELETE {{ GRAPH {meta} {{ ?v ?p ?o }} }} WHERE {{ GRAPH {meta} {{ ?v {kb_term('entry')} {e} ; ?p ?o }} }} ;
            DELETE WHERE {{ GRAPH {meta} {{ {e} ?p ?o }} }} ;
            {hierarchy_prune(graphs[-1])} ;
            {drops} ;
            DELETE {{ GRAPH {att} {{ ?c ?p ?o }} }} WHERE {{ GRAPH {att} {{ ?c ?p ?o }}
                FILTER NOT EXISTS {{ GRAPH {meta} {{ ?x {kb_term('content')} ?c }} }} }}""")
        return current.latest

    def _took_effect(self, new: NewVersion, n: int, write: str) -> bool:
        """Did the conditional write `write` store version `n`? (Its WHERE
        clause may have found the entry taken or changed: then nothing was.)"""
        v = sparql.iri(version_graph(new.kind, new.id, n))
        return bool(self.select(f"""SELECT ?v WHERE {{ GRAPH {sparql.iri(META)} {{
            ?v {kb_term('write')} {sparql.literal(write)} . FILTER (?v = {v}) }} }}"""))

    def _version_quads(self, new: NewVersion, n: int, entry: str, write: str) -> str:
        """The quads of version `n` of `new`: its graph, its metadata record
        (with `entry`, the entry's own triples) and its attachments."""
        lit = sparql.literal
        v = sparql.iri(version_graph(new.kind, new.id, n))
        record = [f"{v} a {kb_term('Version')} ; {kb_term('entry')} {sparql.iri(entry_iri(new.kind, new.id))} ;",
                  f"  {kb_term('version')} {sparql.integer(n)} ; {kb_term('sha256')} {lit(new.sha256)} ;",
                  f"  {kb_term('fileName')} {lit(new.file_name)} ; {kb_term('syntax')} {lit(new.syntax)} ;",
                  f"  {kb_term('description')} {lit(new.description)} ; {kb_term('uploader')} {lit(new.uploader)} ;",
                  f"  {kb_term('uploaded')} {lit(new.uploaded, sparql.XSD + 'dateTime')} ;",
                  f"  {kb_term('source')} {lit(base64.b64encode(new.source).decode('ascii'), sparql.XSD + 'base64Binary')} ."]
        record.append(f"{v} {kb_term('write')} {lit(write)} .")
        record += [f"{v} {kb_term('ontology')} {sparql.iri(o)} ." for o in new.ontologies]
        contents = []
        for i, a in enumerate(new.attachments):
            c = sparql.iri(content_iri(a.sha256))
            record.append(f"{v} {kb_term('attachment')} _:att{i} . _:att{i} {kb_term('name')} {lit(a.name)} ; "
                          f"{kb_term('content')} {c} .")
            contents.append(f"{c} {kb_term('sha256')} {lit(a.sha256)} ; {kb_term('size')} {sparql.integer(a.size)} ; "
                            f"{kb_term('bytes')} {lit(base64.b64encode(a.data or b'').decode('ascii'), sparql.XSD + 'base64Binary')} .")
        out = f"GRAPH {v} {{\n{new.triples}\n}}\nGRAPH {sparql.iri(META)} {{\n{entry}\n" + "\n".join(record) + "\n}"
        out += "\n" + index_quads(new.index, version_graph(new.kind, new.id, n))
        if contents:
            out += f"\nGRAPH {sparql.iri(ATTACHMENTS)} {{\n" + "\n".join(contents) + "\n}"
        return out
