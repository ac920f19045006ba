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
    # The lines of the files diagnostics point into, read once when first shown
    # (or given by the front end for text that is not on disk): the reporter's
    # own, so a long-running host never shows a stale copy of an edited file.
    sources: dict[str, list[str] | None] = field(default_factory=dict, repr=False, compare=False)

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
        return "".join(render(d, color=color, sources=self.sources) for d in self.diagnostics)

    def remember_source(self, path: str, text: str) -> None:
        """Let the renderer show lines of a source that is not on disk (stdin, tests)."""
        self.sources[path] = text.splitlines()


def source_line(path: str, line: int, sources: dict[str, list[str] | None] | None = None) -> str | None:
    """The text of one line of a file, or None when it cannot be read (or
    `line` is 0: the whole file; a device or FIFO is never read). `sources`
    caches the files' lines."""
    if line < 1:
        return None
    sources = sources if sources is not None else {}
    if path not in sources:
        sources[path] = None
        if os.path.isfile(path):  # opening a FIFO would wait for a writer
            try:
                with open(path, encoding="utf-8", errors="replace") as f:
                    sources[path] = f.read().splitlines()
            except OSError:
                pass
    lines = sources[path]
    if lines is None or not 1 <= line <= len(lines):
        return None
    text = lines[line - 1]
    # Binary or mis-decoded input: showing the line would only print garbage.
    if "\ufffd" in text or any(ord(ch) < 32 and ch != "\t" for ch in text):
        return None
    return text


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


def render(d: Diagnostic, color: bool = False, sources: dict[str, list[str] | None] | None = None) -> str:
    """`PATH:LINE:COL: severity: message [code]`, the line, a caret, notes
    (`sources`: the lines of files already read, see `Reporter.sources`)."""
    sources = sources if sources is not None else {}
    where = f"{d.span}: " if d.span else "recompile: "
    out = [f"{where}{_paint(d.severity + ':', d.severity, color)} {d.message} [{d.code}]\n"]
    if d.span:
        text = source_line(d.span.path, d.span.line, sources)
        if text is not None:
            out.append(f"  {text.rstrip()}\n  {_caret(text, d.span)}\n")
    for span, message in d.related:
        out.append(f"{span}: note: {message}\n")
        text = source_line(span.path, span.line, sources)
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
