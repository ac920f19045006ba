"""A file made ready for the store: read by the front end, as the compiler
reads it, then described (entries.py) and given its attachments
(attachments.py). Nothing is written here: a file the front end rejects is
reported with the front end's own diagnostics, and the caller stores nothing.

The graph stored is the file's own (`Ontology.own`, its imports left out),
in the front end's one vocabulary; the bytes are kept as they were, so
`get` gives the file back byte for byte.
"""
from __future__ import annotations

import hashlib
import os
from dataclasses import dataclass, field
from datetime import datetime, timezone

from rdflib import OWL, RDF, BNode

from ..compiler.diagnostics import Abort, Reporter, Span
from ..compiler.frontend import load
from ..compiler.frontend.rdf import file_span, sniff_bytes
from ..compiler.limits import Limits
from . import attachments, sparql
from .entries import description as describe, kind_and_identifier, roboearth_id, valid_identifier
from .index import index_of
from .store import NewVersion


@dataclass(frozen=True)
class UploadOptions:
    """How a file is read and described (the `kb upload` flags)."""

    search_path: tuple[str, ...] = ()
    kind: str | None = None  # --kind: instead of detecting it
    identifier: str | None = None  # --id
    description: str | None = None  # --description
    uploader: str = ""
    attach: tuple[str, ...] = ()  # --attach FILE...
    max_attachment_size: int = attachments.MAX_SIZE
    limits: Limits = field(default_factory=Limits)


def utc_now() -> str:
    return datetime.now(timezone.utc).replace(microsecond=0).isoformat().replace("+00:00", "Z")


def prepare(path: str, reporter: Reporter, options: UploadOptions, cache=None, now: str | None = None) -> NewVersion:
    """The new version `path` makes; reports and raises `Abort` when the
    file cannot be stored."""
    where = file_span(path)
    try:
        size = os.path.getsize(path)
    except OSError:
        size = 0  # the front end reports a missing file in its own words
    if size > options.max_attachment_size:
        reporter.error("E0806", f"{path} has {size:,} bytes, more than {options.max_attachment_size:,} (the size "
                       "limit of a stored file; raise it with --max-attachment-size BYTES)", where)
        raise Abort()
    onto = load(path, list(options.search_path), reporter, cache, options.limits)
    reporter.check()
    with open(path, "rb") as f:
        data = f.read()
    kind, identifier, subject = kind_and_identifier(onto, options.kind)
    given = roboearth_id(onto.own)
    if given is not None and given != identifier and options.identifier is None:
        reporter.warning("W0804", f"roboearthObjID {given!r} is no class.id identifier: the entry is "
                         f"{identifier} (--id CLASS.ID names it otherwise)", where)
    if options.identifier is not None:
        identifier = options.identifier
    if identifier is None:
        reporter.error("E0805", f"no identifier for this {kind}: it has no roboearthObjID and no class to name it "
                       "by; give one with --id CLASS.ID", where)
        raise Abort()
    if not valid_identifier(identifier):
        reporter.error("E0804", f"{identifier!r} is no identifier: class.id, lower case letters, digits, `_` and "
                       "`-`, parts joined by `.` (cabinet.ikeaexpedit2x4)", where)
        raise Abort()
    found = [attachments.read(p, name, span, options.max_attachment_size, reporter)
             for name, p, span in attachments.linked(onto, os.path.dirname(os.path.abspath(path)), reporter)]
    for extra in options.attach:
        name = os.path.basename(extra)
        found.append(attachments.read(extra, name, Span(extra, 0, 0), options.max_attachment_size, reporter))
    by_name = {a.name: a for a in found}  # --attach of a linked file's name: the given file wins
    try:
        graph, renamed = sparql.storable(onto.own)
        if renamed:
            reporter.warning("W0802", f"{len(renamed)} IRI(s) of this file are no valid IRIs, stored "
                             f"percent-encoded: <{renamed[0]}>" + (" and more" if len(renamed) > 1 else ""),
                             where, notes=("`get` returns the file as it is",))
        triples = sparql.triples(graph)
        ontologies = tuple(sorted({str(s) for s in onto.own.subjects(RDF.type, OWL.Ontology)
                                   if not isinstance(s, BNode)}))
        for o in ontologies:
            sparql.iri(o)
    except sparql.UnsafeTerm as exc:
        reporter.error("E0811", f"this file cannot be stored: {exc}", where)
        raise Abort() from None
    return NewVersion(kind=kind, id=identifier, triples=triples, source=data,
                      sha256=hashlib.sha256(data).hexdigest(), file_name=os.path.basename(path),
                      syntax=sniff_bytes(data),
                      description=options.description if options.description is not None else describe(onto, subject),
                      uploader=options.uploader, uploaded=now or utc_now(), ontologies=ontologies,
                      attachments=tuple(by_name[n] for n in sorted(by_name)), index=index_of(graph))

