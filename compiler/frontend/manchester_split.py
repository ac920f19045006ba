"""Parsing a large Manchester file on two cores: the same frames, sooner.

For a file over `MIN_SIZE` on a machine with a second core, the driver
(manchester.py) parses the header, then forks: the child parses the last
`CHILD_SHARE` of the frames, the parent the rest, each with the same LALR
parser starting at `frames` (as after an error), and the child's frames come
back pickled through a pipe and are appended in source order. The RDF
mapping then runs once over all frames, so blank node numbering, spans and
triples are exactly those of the serial parse.

The split is at a line that starts with a frame keyword. That is a frame
boundary unless it lies inside a multi-line string literal, and then the
first part ends inside an unterminated string and fails. So the result is
used only if every part parsed with no diagnostic at all (no error, no
missing-comma warning, no ill-typed literal); otherwise, or if anything
about the fork fails, it is thrown away and the file is parsed serially,
which reports exactly what it always did.
"""
from __future__ import annotations

import io
import os
import pickle
import re

from lark import Token

from .manchester_frames import FRAME_KEYWORDS

MIN_SIZE = 1_000_000  # bytes of text; below this the fork and the pickling cost more than they save
CHILD_SHARE = 0.35    # the child also pickles its frames (half as long as parsing them): 35% balances best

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


def _token(type_, value, start_pos, line, column, end_line, end_column, end_pos):
    token = str.__new__(Token, value)
    token.type, token.value, token.start_pos, token.line, token.column = type_, value, start_pos, line, column
    token.end_line, token.end_column, token.end_pos = end_line, end_column, end_pos
    return token


def _reduce_token(t: Token):
    # lark's own __reduce__ drops the end positions, which spans need
    return _token, (t.type, t.value, t.start_pos, t.line, t.column, t.end_line, t.end_column, t.end_pos)


def fork_part(parse_part, doc, begin: int, end: int):
    """Start parsing text[begin:end] in a child process. Returns a handle for
    `join`, or None if no child could be started."""
    try:
        read_fd, write_fd = os.pipe()
    except OSError:
        return None
    try:
        pid = os.fork()
    except OSError:
        os.close(read_fd)
        os.close(write_fd)
        return None
    if pid == 0:  # the child: parse, send the frames, leave without cleanup
        status = 1
        try:
            os.close(read_fd)
            mentioned = len(doc.first_mention)
            shown = len(doc.reporter.diagnostics)
            ok = parse_part(doc, "frames", begin, end) and len(doc.reporter.diagnostics) == shown
            result = (doc.frames, list(doc.first_mention.items())[mentioned:], list(doc.anonymous.items())) \
                if ok else None
            buf = io.BytesIO()
            pickler = pickle.Pickler(buf, protocol=pickle.HIGHEST_PROTOCOL)
            pickler.dispatch_table = {Token: _reduce_token}
            pickler.dump(result)
            with os.fdopen(write_fd, "wb") as out:
                out.write(buf.getbuffer())
            status = 0
        finally:
            os._exit(status)
    os.close(write_fd)
    return pid, read_fd


def join(handle):
    """The child's (frames, new first mentions, anonymous individuals), or
    None if it failed."""
    pid, read_fd = handle
    try:
        with os.fdopen(read_fd, "rb") as f:
            data = f.read()
    finally:
        _, status = os.waitpid(pid, 0)
    if status != 0 or not data:
        return None
    try:
        return pickle.loads(data)
    except Exception:  # a truncated or broken message: parse serially instead
        return None
