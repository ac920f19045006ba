"""Diagnostics: what went wrong, where, and how to show it.

Every stage reports problems as `Diagnostic` values into a `Reporter` instead
of raising; the CLI renders them GCC-style (`PATH:LINE:COL: error: MESSAGE`,
then the source line and a caret) so editors can jump to them.  A stage that
cannot go on after an error raises `Abort`; the CLI turns that into exit 1.
"""
from __future__ import annotations

import os
from dataclasses import dataclass, field
from typing import Iterable

SEVERITIES = ("error", "warning", "note")


@dataclass(frozen=True, order=True)
class Span:
    """A place in a source file. Lines and columns count from 1.

    `end_line`/`end_col` (exclusive) are 0 when only the start is known; the
    caret is then one character wide.
    """

    path: str
    line: int
    col: int
    end_line: int = 0
    end_col: int = 0
    whole_file: bool = False  # the problem is the file's, not its first line's: no excerpt is shown

    def __str__(self) -> str:
        # line 0: the problem concerns the whole file (missing, unreadable...)
        return self.path if self.line == 0 else f"{self.path}:{self.line}:{self.col}"


@dataclass(frozen=True)
class Diagnostic:
    """One finding. `code` is stable (tests and users grep for it)."""

    severity: str
    code: str
    message: str
    span: Span | None = None
    notes: tuple[str, ...] = ()
    related: tuple[tuple[Span, str], ...] = ()  # other places worth showing

    def __post_init__(self) -> None:
        if self.severity not in SEVERITIES:
            raise ValueError(f"bad severity {self.severity!r}")


class Abort(Exception):
    """Raised by a stage after it reported an error it cannot continue past."""


@dataclass
class Reporter:
    """Collects diagnostics from every stage, in the order they were found."""

    diagnostics: list[Diagnostic] = field(default_factory=list)
    verbose: bool = False

    def add(self, diagnostic: Diagnostic) -> Diagnostic:
        self.diagnostics.append(diagnostic)
        return diagnostic

    def error(self, code: str, message: str, span: Span | None = None, **kw) -> Diagnostic:
        return self.add(Diagnostic("error", code, message, span, **kw))

    def warning(self, code: str, message: str, span: Span | None = None, **kw) -> Diagnostic:
        return self.add(Diagnostic("warning", code, message, span, **kw))

    def note(self, code: str, message: str, span: Span | None = None, **kw) -> Diagnostic:
        return self.add(Diagnostic("note", code, message, span, **kw))

    def extend(self, diagnostics: Iterable[Diagnostic]) -> None:
        self.diagnostics.extend(diagnostics)

    @property
    def has_errors(self) -> bool:
        return any(d.severity == "error" for d in self.diagnostics)

    def errors(self) -> list[Diagnostic]:
        return [d for d in self.diagnostics if d.severity == "error"]

    def check(self) -> None:
        """Abort if any error has been reported so far."""
        if self.has_errors:
            raise Abort()

    def render(self, color: bool = False) -> str:
        # Stages add verbose-only notes (redundant constraints...) only when `verbose`.
        return "".join(render(d, color=color) for d in self.diagnostics)


_source_cache: dict[str, list[str] | None] = {}


def source_line(path: str, line: int) -> str | None:
    """The text of one line of a file, or None when it cannot be read."""
    if path not in _source_cache:
        try:
            with open(path, encoding="utf-8", errors="replace") as f:
                _source_cache[path] = f.read().splitlines()
        except OSError:
            _source_cache[path] = None
    lines = _source_cache[path]
    if lines is None or not 1 <= line <= len(lines):
        return None
    text = lines[line - 1]
    # Binary or mis-decoded input: showing the line would only print garbage.
    if "\ufffd" in text or any(ord(ch) < 32 and ch != "\t" for ch in text):
        return None
    return text


def remember_source(path: str, text: str) -> None:
    """Let the renderer show lines of a source that is not on disk (stdin, tests)."""
    _source_cache[path] = text.splitlines()


def _caret(text: str, span: Span) -> str:
    start = max(span.col - 1, 0)
    if span.end_line == span.line and span.end_col > span.col:
        width = span.end_col - span.col
    else:
        width = 1
    width = max(1, min(width, max(len(text) - start, 1)))
    # Keep tabs so the caret lines up under the offending text.
    pad = "".join(ch if ch == "\t" else " " for ch in text[:start])
    return pad + "^" + "~" * (width - 1)


def _paint(text: str, severity: str, color: bool) -> str:
    if not color:
        return text
    code = {"error": "31", "warning": "35", "note": "36"}[severity]
    return f"\x1b[1;{code}m{text}\x1b[0m"


def render(d: Diagnostic, color: bool = False) -> str:
    """`PATH:LINE:COL: severity: message [code]`, the line, a caret, notes."""
    where = f"{d.span}: " if d.span else "recompile: "
    out = [f"{where}{_paint(d.severity + ':', d.severity, color)} {d.message} [{d.code}]\n"]
    if d.span and not d.span.whole_file:
        text = source_line(d.span.path, d.span.line)
        if text is not None:
            out.append(f"  {text.rstrip()}\n  {_caret(text, d.span)}\n")
    for span, message in d.related:
        out.append(f"{span}: note: {message}\n")
        text = source_line(span.path, span.line)
        if text is not None:
            out.append(f"  {text.rstrip()}\n  {_caret(text, span)}\n")
    for note in d.notes:
        out.append(f"  = {note}\n")
    return "".join(out)


def display_path(path: str) -> str:
    """Paths in diagnostics are relative to the working directory when that is shorter."""
    try:
        rel = os.path.relpath(path)
    except ValueError:
        return path
    return rel if len(rel) < len(path) else path
