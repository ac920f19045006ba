"""Parsing and mapping a large Manchester file on two cores: the same graph, sooner.

For a file over `MIN_SIZE` on a machine with a second core, the driver
(manchester.py) parses the header, then forks. The child takes the frames
from the first frame line after half of the text, the parent the ones
before it, each with the same LALR parser starting at `frames` (as after an
error). Then each part is mapped to RDF on its own core:

1. the parent tells the child whether its part parsed cleanly and which
   properties and datatypes it declares (from a thread: it does not wait to
   be read), and maps its part at once; the child, done parsing, tells the
   parent the same of its part. Only if one of the child's declarations
   would have changed a decision of the parent's mapping (object or data
   property, datatype or class) does the parent map its part again;
2. the child maps its frames knowing both parts' declarations and sends
   what it has made as it goes: its declarations' triples first, then every
   `CHUNK_FRAMES` frames the triples, spans and symmetric axioms added
   since (written by a thread, so the child never waits for the busy
   parent), then its diagnostics;
3. the parent indexes its own triples into the merged graph, then each of
   the child's messages as it arrives, and puts the parts where the serial
   mapping would have put them: the child's declaration triples after the
   parent's, its frames' triples at the end; the span of an entity is its
   first frame's, else its first mention's, in file order. Blank nodes are
   named by their frame's offset (owl_to_rdf.py), so the child names them
   as the whole-file mapping does.

The split is at a line that starts with a frame keyword. That is a frame
boundary unless it lies inside a multi-line string literal, and then the
first part ends inside an unterminated string and fails. So the result is
used only if every part parsed with no diagnostic at all (no error, no
missing-comma warning, no ill-typed literal) and no symmetric axiom of the
child's part repeats one of the parent's (the serial mapping writes such an
axiom once: checked for each message before it is indexed, so every triple
indexed is also one of the serial mapping's); otherwise, or if anything
about the fork fails, it is thrown away and the file is parsed serially,
which reports exactly what it always did, and its triples go into the
merged graph on top of those already there.
"""
from __future__ import annotations

import io
import os
import pickle
import queue
import re
import struct
import threading
from itertools import islice

from rdflib import BNode, URIRef

from .manchester_frames import FRAME_KEYWORDS
from .positions import FileSpans

MIN_SIZE = 1_000_000  # bytes of text; below this the fork and the messages cost more than they save
CHUNK_FRAMES = 4000  # frames the child maps between two messages of triples
CHILD_SHARE = 0.5    # the parent indexes the child's part as it arrives: half and half measured best (0.46: 0.07 s slower)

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


_BNODES: dict[str, BNode] = {}  # likewise, one object per label across the child's messages


def _uri(iri: str) -> URIRef:
    return _INTERN.get(iri) or _INTERN.setdefault(iri, str.__new__(URIRef, iri))


def _bnode(label: str) -> BNode:
    return _BNODES.get(label) or _BNODES.setdefault(label, str.__new__(BNode, label))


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


class _Outbox:
    """Messages pickled here and written by a thread, so that the sender
    goes on while the other side, busy with its own part, does not read (a
    pipe holds 64 KB)."""

    def __init__(self, fd: int):
        self.fd = fd
        self.queue: queue.SimpleQueue = queue.SimpleQueue()
        self.thread = threading.Thread(target=self._run, daemon=True)
        self.thread.start()

    def put(self, message) -> None:
        self.queue.put(_message(message))

    def _run(self) -> None:
        while (view := self.queue.get()) is not None:
            try:
                _write(self.fd, view)
            except OSError:
                return

    def close(self) -> None:
        self.queue.put(None)
        self.thread.join()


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
        self.writer: _Outbox | None = None

    def declarations(self):
        """(parsed cleanly, its declarations) or None."""
        return _receive(self.inbox)

    def go(self, ok: bool, kinds) -> None:
        """Tell the child whether to map its part, with our declarations,
        without waiting for it to read them (a thread writes: the child may
        itself still be writing its declarations, which we read later, and
        both messages can be larger than a pipe holds)."""
        self.writer = _Outbox(self.outbox)
        self.writer.put((ok, kinds))

    def messages(self):
        """The child's mapped part as it comes: ("triples", triples, axioms,
        their places, symmetric axioms, (node, place) pairs, the entities
        framed or None) for its declarations (with the entities framed),
        then for every `CHUNK_FRAMES` frames; then ("end", diagnostics).
        Stops early (without "end") if the child is gone or a message is
        broken."""
        while True:
            message = _receive(self.inbox)
            if message is None:
                return
            yield message
            if message[0] == "end":
                return

    def close(self) -> None:
        if self.writer is not None:
            self.writer.close()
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
                outbox = _Outbox(up_write)
                sent = [0, 0, 0, 0]

                def progress(mapper):
                    # what was added since the last message: triples, with
                    # the axioms and places among them (pickled together:
                    # each triple once), spans (places are ints: they pickle
                    # at C speed), symmetric axioms; the entities framed
                    # are known from the first (the declarations)
                    t, a, n, k = sent
                    outbox.put(("triples", mapper.triples[t:], mapper.axioms[a:], mapper.places[a:],
                                list(islice(mapper.seen, k, None)), list(islice(mapper.spans.items(), n, None)),
                                None if t else mapper.framed))
                    sent[:] = len(mapper.triples), len(mapper.axioms), len(mapper.spans), len(mapper.seen)

                mapper = map_part(doc, declared, reply[1], header=False, mentions=mentions,
                                  progress=progress, every=CHUNK_FRAMES)
                progress(mapper)
                outbox.put(("end", diagnostics[shown:]))
                outbox.close()
            status = 0
        finally:
            os._exit(status)
    os.close(up_write)
    os.close(down_read)
    return Child(pid, up_read, down_write)


def collides(mapper, seen: list) -> bool:
    """Is one of the child's symmetric axioms `seen` also written in the
    parent's part? (The serial mapping writes it once: the parts do not fit.)"""
    mine = mapper.seen
    return any((o, p, s, key) in mine or (s, p, o, key) in mine for s, p, o, key in seen)


def merge(mapper, parts: list, end, reporter) -> tuple[list, FileSpans]:
    """Put the child's part together with the parent's `mapper`: `parts`,
    its ("triples", ...) messages in order (the first holds its
    declarations), `end` its ("end", ...) message, whose diagnostics go to
    `reporter`. Returns the file's triples in the serial mapping's order
    and the file's spans."""
    _, diagnostics = end
    theirs: dict = {}
    for part in parts:
        theirs.update(part[5])
    their_framed = parts[0][6]
    # An entity's place is its first frame's, else its first mention's, in
    # file order. The parent's part comes first, so its places win, except
    # for an entity framed only in the child's part: the three dicts are
    # chained, not merged (a lookup tries each).
    ours = mapper.spans
    framed_there = {node: theirs[node] for node in their_framed - mapper.framed if node in ours}
    # The serial mapping writes all declarations before any frame: ours,
    # the child's (its first message), our frames', the child's.
    declarations, frames = parts[0], parts[1:]

    def serial(mine: list, cut: int, field: int) -> list:
        out = mine[:cut] + declarations[field] + mine[cut:]
        for part in frames:
            out += part[field]
        return out

    at = mapper.declaration_axioms_end
    triples = serial(mapper.triples, mapper.declarations_end, 1)
    spans = FileSpans(mapper.doc.lines, [framed_there, ours, theirs],
                      serial(mapper.axioms, at, 2), serial(mapper.places, at, 3))
    reporter.diagnostics.extend(diagnostics)
    return triples, spans


def prepare_intern(doc) -> None:
    """Let the child's IRIs become the parent's objects where it has them."""
    from . import owl_to_rdf

    _INTERN.clear()
    _BNODES.clear()
    for node in doc.first_mention:
        if type(node) is URIRef:
            _INTERN[str(node)] = node
    for value in vars(owl_to_rdf).values():
        if type(value) is URIRef:
            _INTERN[str(value)] = value
