"""An input file's bytes and text, read as every input is: what the front end,
the BT.CPP reader and the drivers share, without loading rdflib.

`read_source` reads the bytes (refusing an unreadable, empty or binary file),
`decode` makes UTF-8 text of them, `file_span` is where a whole-file problem is
reported (`PATH:1:1: error: ...`)."""
from __future__ import annotations

from .diagnostics import Abort, Reporter, Span


def file_span(path: str) -> Span:
    """The span of a problem of a whole file (`PATH: error: ...`): missing,
    unreadable, a directory, an import not found."""
    return Span(path, 1, 1, whole_file=True)


def read_source(path: str, reporter: Reporter, data: bytes | None = None) -> bytes:
    """The bytes of `path` (or `data`, read elsewhere: standard input);
    reports and aborts when they cannot be read or are no text."""
    if data is None:
        try:
            with open(path, "rb") as f:
                data = f.read()
        except OSError as exc:
            reason = exc.strerror or type(exc).__name__
            reporter.error("E0002", f"cannot read file: {reason}", file_span(path))
            raise Abort() from None
    if not data.strip():
        reporter.error("E0004", "empty file: expected an ontology (Manchester, RDF/XML or Turtle)", file_span(path))
        raise Abort()
    nul = data.find(b"\x00", 0, 8192)
    if nul >= 0 and not data.startswith((b"\xff\xfe", b"\xfe\xff")):  # UTF-16 XML has NULs
        line, col = line_col_bytes(data, nul)
        reporter.error("E0003", "not a text file (binary data)", Span(path, line, col))
        raise Abort()
    return data


def decode(path: str, data: bytes, reporter: Reporter) -> str:
    """UTF-8 text of a non-XML input (XML carries its own encoding)."""
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError as exc:
        line, col = line_col_bytes(data, exc.start)
        reporter.error("E0003", f"not UTF-8 text (byte 0x{data[exc.start]:02x})", Span(path, line, col))
        raise Abort() from None
    return text.lstrip("\ufeff")


def line_col_bytes(data: bytes, offset: int) -> tuple[int, int]:
    line = data.count(b"\n", 0, offset) + 1
    start = data.rfind(b"\n", 0, offset) + 1
    return line, len(data[start:offset].decode("utf-8", errors="replace")) + 1
