"""Parsing and mapping a large Manchester file on two cores: the same graph, sooner.

For a file over `MIN_SIZE` on a machine with a second core, the driver
(manchester.py) parses the header, then forks. The child takes the frames
from a frame line about `CHILD_SHARE` from the end, the parent the ones
before it, each with the same LALR parser starting at `frames` (as after an
error). Then each part is mapped to RDF on its own core:

1. child -> parent: did my part parse cleanly, and which entities do its
   frames declare (the mapping tells object from data properties by them);
2. parent -> child: the same for the parent's part;
3. each maps its own frames knowing both parts' declarations; the child
   sends its triples, spans and diagnostics, and the parent puts them where
   the serial mapping would have put them: the declaration triples of the
   child's part after the parent's, its frames' triples at the end; the span
   of an entity is its first frame's, else its first mention's, in file
   order. Blank nodes are named by their frame's offset (owl_to_rdf.py), so
   the child names them as the whole-file mapping does.

The split is at a line that starts with a frame keyword. That is a frame
boundary unless it lies inside a multi-line string literal, and then the
first part ends inside an unterminated string and fails. So the result is
used only if every part parsed with no diagnostic at all (no error, no
missing-comma warning, no ill-typed literal) and no symmetric axiom of the
child's part repeats one of the parent's (the serial mapping writes such an
axiom once); otherwise, or if anything about the fork fails, it is thrown
away and the file is parsed serially, which reports exactly what it always
did.
"""
from __future__ import annotations

import io
import os
import pickle
import re
import struct
import threading

from rdflib import BNode, URIRef

from .manchester_frames import FRAME_KEYWORDS
from .positions import FileSpans

MIN_SIZE = 1_000_000  # bytes of text; below this the fork and the messages cost more than they save
CHILD_SHARE = 0.5    # the parent also indexes and merges; the child packs its part: half and half balances

_FRAME_LINE = re.compile(r"^(?=(?:%s):)" % "|".join(FRAME_KEYWORDS), re.M)


def available(text: str) -> bool:
    return len(text) >= MIN_SIZE and hasattr(os, "fork") and _cores() > 1


def _cores() -> int:
    try:
        return len(os.sched_getaffinity(0))  # the cores this process may run on
    except (AttributeError, OSError):
        return os.cpu_count() or 1


def split_points(text: str) -> tuple[int, int] | None:
    """(end of the header, start of the child's part), both at frame lines."""
    first = _FRAME_LINE.search(text)
    if first is None:
        return None
    at = first.start() + int((len(text) - first.start()) * (1 - CHILD_SHARE))
    second = _FRAME_LINE.search(text, at)
    if second is None or second.start() <= first.start():
        return None
    return first.start(), second.start()


# ------------------------------------------------------------ the messages

# Terms travel as their text and are rebuilt without rdflib's validation;
# an IRI the parent already has becomes the parent's own object (dict
# look-ups then find it by identity, without rdflib's Python-level __eq__).
_INTERN: dict[str, URIRef] = {}


def _uri(iri: str) -> URIRef:
    node = _INTERN.get(iri)
    if node is None:
        node = _INTERN[iri] = str.__new__(URIRef, iri)
    return node


def _bnode(label: str) -> BNode:
    return str.__new__(BNode, label)


_REDUCERS = {
    URIRef: lambda node: (_uri, (str(node),)),
    BNode: lambda node: (_bnode, (str(node),)),
}


def _message(message) -> memoryview:
    """`message` pickled, after its length."""
    buf = io.BytesIO()
    buf.write(b"\0" * 8)
    pickler = pickle.Pickler(buf, protocol=pickle.HIGHEST_PROTOCOL)
    pickler.dispatch_table = _REDUCERS
    pickler.dump(message)
    data = buf.getbuffer()
    data[:8] = struct.pack("<Q", len(data) - 8)
    return memoryview(data)


def _write(fd: int, view: memoryview) -> None:
    while view:
        view = view[os.write(fd, view):]


def _send(fd: int, message) -> None:
    _write(fd, _message(message))


def _receive(fd: int):
    """The next message, or None if the other side is gone or it is broken."""
    try:
        head = _read(fd, 8)
        if head is None:
            return None
        body = _read(fd, struct.unpack("<Q", head)[0])
        return None if body is None else pickle.loads(body)
    except Exception:  # a truncated or broken message: parse serially instead
        return None


def _read(fd: int, size: int) -> bytes | None:
    chunks, left = [], size
    while left:
        chunk = os.read(fd, min(left, 1 << 20))
        if not chunk:
            return None
        chunks.append(chunk)
        left -= len(chunk)
    return b"".join(chunks)


# ------------------------------------------------------------- the child

class Child:
    """The child process and its two pipes."""

    def __init__(self, pid: int, inbox: int, outbox: int):
        self.pid, self.inbox, self.outbox = pid, inbox, outbox
        self.writer: threading.Thread | None = None

    def declarations(self):
        """(parsed cleanly, its declarations) or None."""
        return _receive(self.inbox)

    def go(self, ok: bool, kinds) -> None:
        """Tell the child whether to map its part, with our declarations,
        without waiting for it to read them (a thread writes: the child may
        itself still be writing its declarations, which we read later, and
        both messages can be larger than a pipe holds)."""
        view = _message((ok, kinds))

        def write():
            try:
                _write(self.outbox, view)
            except OSError:
                pass
        self.writer = threading.Thread(target=write, daemon=True)
        self.writer.start()

    def result(self):
        """The child's mapped part, or None."""
        return _receive(self.inbox)

    def close(self) -> None:
        if self.writer is not None:
            self.writer.join()
        for fd in (self.inbox, self.outbox):
            try:
                os.close(fd)
            except OSError:
                pass
        os.waitpid(self.pid, 0)


def fork_part(parse_part, doc, begin: int, end: int, declared: dict) -> Child | None:
    """Start parsing and mapping text[begin:end] in a child process, or
    None if no child could be started."""
    from .owl_to_rdf import declared_kinds, map_part

    try:
        up_read, up_write = os.pipe()
        down_read, down_write = os.pipe()
    except OSError:
        return None
    try:
        pid = os.fork()
    except OSError:
        for fd in (up_read, up_write, down_read, down_write):
            os.close(fd)
        return None
    if pid == 0:  # the child: parse, agree, map, send, leave without cleanup
        status = 1
        try:
            os.close(up_read)
            os.close(down_write)
            mentioned = len(doc.first_mention)
            diagnostics = doc.reporter.diagnostics
            shown = len(diagnostics)
            ok = parse_part(doc, "frames", begin, end) and len(diagnostics) == shown
            _send(up_write, (ok, declared_kinds(doc) if ok else None))
            reply = _receive(down_read) if ok else None
            if reply is not None and reply[0]:
                mentions = dict(list(doc.first_mention.items())[mentioned:])
                mapper = map_part(doc, declared, reply[1], header=False, mentions=mentions)
                triples, cut = mapper.triples, mapper.declarations_end
                axioms, places, at = mapper.axioms, mapper.places, mapper.declaration_axioms_end
                # places are ints (positions.py): they pickle at C speed
                _send(up_write, (triples[:cut], triples[cut:], mapper.spans, mapper.framed,
                                 (axioms[:at], places[:at], axioms[at:], places[at:]),
                                 list(mapper.seen), diagnostics[shown:]))
            status = 0
        finally:
            os._exit(status)
    os.close(up_write)
    os.close(down_read)
    return Child(pid, up_read, down_write)


def merge(mapper, result, reporter) -> tuple[list, list, FileSpans] | None:
    """Put the child's part together with the parent's `mapper`, and its
    diagnostics into `reporter`. Returns the file's triples in the serial
    mapping's order, the child's among them, and the file's spans; None if
    the parts cannot be put together exactly."""
    declarations, frames, theirs, their_framed, (their_axioms, their_places, their_frame_axioms,
                                                  their_frame_places), seen, diagnostics = result
    mine = mapper.seen
    for s, p, o, key in seen:
        if (o, p, s, key) in mine or (s, p, o, key) in mine:
            return None  # written in both parts: the serial mapping keeps only the first
    # An entity's place is its first frame's, else its first mention's, in
    # file order. The parent's part comes first, so its places win, except
    # for an entity framed only in the child's part: the three dicts are
    # chained, not merged (a lookup tries each).
    ours = mapper.spans
    framed_there = {node: theirs[node] for node in their_framed - mapper.framed if node in ours}
    # The serial mapping writes all declarations before any frame.
    at = mapper.declaration_axioms_end
    axioms, places = mapper.axioms, mapper.places
    spans = FileSpans(mapper.doc.lines, [framed_there, ours, theirs],
                      axioms[:at] + their_axioms + axioms[at:] + their_frame_axioms,
                      places[:at] + their_places + places[at:] + their_frame_places)
    reporter.diagnostics.extend(diagnostics)
    triples = mapper.triples
    cut = mapper.declarations_end
    return triples[:cut] + declarations + triples[cut:] + frames, declarations + frames, spans


def prepare_intern(doc) -> None:
    """Let the child's IRIs become the parent's objects where it has them."""
    from . import owl_to_rdf

    _INTERN.clear()
    for node in doc.first_mention:
        if type(node) is URIRef:
            _INTERN[str(node)] = node
    for value in vars(owl_to_rdf).values():
        if type(value) is URIRef:
            _INTERN[str(value)] = value
