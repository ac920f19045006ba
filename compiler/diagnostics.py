"""Diagnostics: what went wrong, where, and how to show it.

Every stage reports problems as `Diagnostic` values into a `Reporter` instead
of raising; the CLI renders them GCC-style (`PATH:LINE:COL: error: MESSAGE`,
then the source line and a caret) so editors can jump to them.  A stage that
cannot go on after an error raises `Abort`; the CLI turns that into exit 1.

A `Printer` shows a reporter's diagnostics the way a user reads them: notes
only when verbose, each identical diagnostic once, a run of one warning code
in one file cut after the first three, warnings as errors with `-Werror`.
"""
from __future__ import annotations

import os
from dataclasses import dataclass, field
from typing import Callable, Iterable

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
        # line 0 or whole_file: the problem concerns the whole file (missing, unreadable...): `PATH`
        return self.path if self.line == 0 or self.whole_file else f"{self.path}:{self.line}:{self.col}"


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
    # -Werror: every warning counts as an error (has_errors, check); the
    # diagnostics keep their severity and code, the Printer shows them as errors.
    werror: bool = False
    # Called after each diagnostic is added (the CLI prints a run's warnings as they occur).
    listener: Callable[[], None] | None = None

    def add(self, diagnostic: Diagnostic) -> Diagnostic:
        self.diagnostics.append(diagnostic)
        if self.listener is not None:
            self.listener()
        return diagnostic

    def error(self, code: str, message: str, span: Span | None = None, **kw) -> Diagnostic:
        return self.add(Diagnostic("error", code, message, span, **kw))

    def warning(self, code: str, message: str, span: Span | None = None, **kw) -> Diagnostic:
        return self.add(Diagnostic("warning", code, message, span, **kw))

    def note(self, code: str, message: str, span: Span | None = None, **kw) -> Diagnostic:
        return self.add(Diagnostic("note", code, message, span, **kw))

    def extend(self, diagnostics: Iterable[Diagnostic]) -> None:
        self.diagnostics.extend(diagnostics)
        if self.listener is not None:
            self.listener()

    def is_error(self, d: Diagnostic) -> bool:
        return d.severity == "error" or (self.werror and d.severity == "warning")

    @property
    def has_errors(self) -> bool:
        return any(self.is_error(d) for d in self.diagnostics)

    def errors(self) -> list[Diagnostic]:
        return [d for d in self.diagnostics if self.is_error(d)]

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


COLLAPSE_AFTER = 3  # a run of one warning code in one file shows this many, then a count


class Printer:
    """Writes a reporter's diagnostics as they are found, each once.

    `flush(reporter)` writes what was added since the last flush; `finish(reporter)`
    writes anything not shown yet (a stage may reorder what it added) and
    closes a pending run of warnings. Identical diagnostics are shown once;
    notes only when `verbose`; of consecutive warnings with one code in one
    file, unless `verbose`, the first three and then `PATH: ... and N more
    like this [CODE]`;
    with `werror`, a warning says `error:`, keeps its W code and a note says
    it was promoted.
    """

    def __init__(self, write: Callable[[str], None], verbose: bool = False, werror: bool = False,
                 color: bool = False):
        self.write = write
        self.verbose = verbose
        self.werror = werror
        self.color = color
        self.done = 0  # how many of the reporter's diagnostics were looked at
        self.seen: set[Diagnostic] = set()
        self.run: tuple[str, str] | None = None  # (path, code) of the current run of warnings
        self.shown = 0
        self.hidden = 0

    def flush(self, reporter: Reporter) -> None:
        new = reporter.diagnostics[self.done:]
        self.done = len(reporter.diagnostics)
        for d in new:
            self.show(d, reporter.sources)

    def show(self, d: Diagnostic, sources: dict | None = None) -> None:
        if (d.severity == "note" and not self.verbose) or d in self.seen:
            return
        self.seen.add(d)
        key = (d.span.path if d.span else "", d.code) if d.severity == "warning" else None
        if key is not None and key == self.run:
            if self.shown >= COLLAPSE_AFTER and not self.verbose:
                self.hidden += 1
                return
            self.shown += 1
        else:
            self.finish()
            self.run, self.shown = key, 1
        if self.werror and d.severity == "warning":
            d = Diagnostic("error", d.code, d.message, d.span, d.notes + ("a warning, made an error by -Werror",),
                           d.related)
        self.write(render(d, color=self.color, sources=sources))

    def finish(self, reporter: Reporter | None = None) -> None:
        if reporter is not None:
            for d in reporter.diagnostics:
                if d not in self.seen:
                    self.show(d, reporter.sources)
        if self.hidden:
            path, code = self.run
            self.write(f"{path or 'recompile'}: ... and {self.hidden} more like this [{code}]\n")
        self.run, self.shown, self.hidden = None, 0, 0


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
    if d.span and not d.span.whole_file:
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


def a_or_an(word: str) -> str:
    """`word` with its indefinite article, as messages say it: "an object",
    "an IKArmController", "a recipe" (by its first letter; a word that
    starts with a "you" sound takes "a": "a UrdfLink", "a UniversalJoint")."""
    lower = word.lower()
    vowel = lower[:1] in "aeiou" and not lower.startswith(("ur", "uni", "use", "usu", "eu"))
    return f"{'an' if vowel else 'a'} {word}"
