"""RDF inputs through rdflib: RDF/XML, Turtle, N-Triples, told apart by content.

RoboEarth names every file `.owl` (or `.owl.in`), whatever its syntax, so the
extension says nothing; the first characters that are not blanks or comments
do: `<` starts XML (an XML declaration, a DOCTYPE with the entity
declarations every KnowRob file has, or `<rdf:RDF>`), `@prefix`/`PREFIX`/
`<iri> <iri>`/`_:` start Turtle (N-Triples is a subset and is read by the
Turtle parser, which reports line and column), anything else is Manchester.

Every way a file can be bad becomes one diagnostic with a location, never an
exception: unreadable, a directory, empty, binary, undecodable, malformed
XML (expat's line and column), bad Turtle (the parser's offset).
"""
from __future__ import annotations

import ast
import pathlib
import re

from rdflib import Graph
from rdflib.plugins.parsers.notation3 import BadSyntax
from rdflib.term import Node

from ..diagnostics import Abort, Reporter, Span
from ..limits import Limits, TooDeep, too_deep_message
from ..source import decode, file_span, line_col_bytes, read_source  # noqa: F401 (the front end's names)
from .sourcemap import parse_turtle, parse_xml

_TURTLE_START = re.compile(r"(@prefix|@base|PREFIX\s|BASE\s|<[^>\s]*>\s*(<|a\s|[\w-]*:|\[)|_:|\[|\()", re.I)
_XML_ROOT = re.compile(r"<[A-Za-z_][\w.-]*(:[\w.-]+)?(\s[^>]*)?/?>", re.S)
_COMMENT_OR_BLANK = re.compile(r"(\s+|#[^\n]*)*")


def sniff(text: str) -> str:
    """'xml', 'turtle' or 'manchester', from the content alone."""
    body = text.lstrip("\ufeff")
    m = _COMMENT_OR_BLANK.match(body)  # Turtle, N-Triples and Manchester allow `#` comments
    if m:
        body = body[m.end():]
    if body.startswith(("<?xml", "<!")):
        return "xml"
    root = _XML_ROOT.match(body)
    if root and "xmlns" in root.group(0):  # RDF/XML's root element declares namespaces
        return "xml"
    if _TURTLE_START.match(body):
        return "turtle"
    return "manchester"


def sniff_bytes(data: bytes) -> str:
    head = data[:4096]
    if head.startswith((b"\xff\xfe", b"\xfe\xff")):
        return "xml"
    return sniff(head.decode("utf-8", errors="replace"))


def public_id(path: str) -> str:
    """The base IRI of a file without xml:base/@base: its file: URI."""
    return pathlib.Path(path).resolve().as_uri()


def parse_rdf_spans(path: str, data: bytes | str, fmt: str, reporter: Reporter,
                    limits: Limits = Limits()) -> tuple[Graph, dict[Node, Span]]:
    """Parse RDF/XML or Turtle; the graph and where its subjects are written."""
    graph = Graph(store="SimpleMemory")  # no named graphs; lists triples in the order parsed
    try:
        if fmt == "xml":
            raw = data.encode("utf-8") if isinstance(data, str) else data
            check_entities(path, raw, limits, reporter)
            spans = parse_xml(path, raw, public_id(path), graph, limits.max_depth)
        else:
            text = data if isinstance(data, str) else decode(path, data, reporter)
            spans = parse_turtle(path, text, public_id(path), graph, limits.max_depth)
    except Abort:
        raise
    except TooDeep as exc:
        reporter.error("E0006", too_deep_message(limits), Span(path, *clamp(data, exc.line, exc.col)))
        raise Abort() from None
    except RecursionError:  # only under a raised --max-depth: rdflib's parsers recurse per level
        reporter.error("E0006", f"input nests too deeply for rdflib's {_NAMES[fmt]} parser at --max-depth "
                       f"{limits.max_depth}: lower it", Span(path, 1, 1, whole_file=True))
        raise Abort() from None
    except Exception as exc:  # rdflib and expat raise many kinds; all are bad input here
        line, col = _position(exc, data)
        if isinstance(data, str):
            reporter.remember_source(path, data)
        reporter.error("E0001", f"cannot read {_NAMES[fmt]} input: {_message(exc)}", Span(path, line, col))
        raise Abort() from None
    return graph, spans


_NAMES = {"xml": "RDF/XML", "turtle": "Turtle", "nt": "N-Triples"}

_ENTITY_DECL = re.compile(r"""<!ENTITY\s+(%\s+)?([^\s"'%>]+)\s+(?:"([^"]*)"|'([^']*)'|(SYSTEM|PUBLIC)\b[^>]*)\s*>""")
_ENTITY_REF = re.compile(r"&([^\s#&;<>\"']+);")


def check_entities(path: str, data: bytes, limits: Limits, reporter: Reporter) -> None:
    """The DOCTYPE's entities against `limits`, before the XML parser expands
    them: what each entity expands to (entities within entities counted
    through), how deeply they nest, and the total of every reference in the
    document. Linear in the file; the parser never meets an overrun."""
    text = data.decode("utf-16") if data.startswith((b"\xff\xfe", b"\xfe\xff")) else \
        data.decode("utf-8", errors="replace")
    doctype = text.find("<!DOCTYPE")
    if doctype < 0:
        return
    values: dict[str, str | None] = {}  # name -> replacement text; None: an external entity
    where: dict[str, int] = {}
    end = doctype
    for m in _ENTITY_DECL.finditer(text, doctype):
        if text.find("]>", end, m.start()) >= 0:  # past the internal subset
            break
        end = m.end()
        if m.group(1) or m.group(2) in values:  # parameter entities; the first declaration binds
            continue
        values[m.group(2)] = None if m.group(5) else (m.group(3) if m.group(3) is not None else m.group(4))
        where[m.group(2)] = m.start()
    if not values:
        return
    sizes: dict[str, int] = {}

    def over(offset: int, message: str) -> None:
        line = text.count("\n", 0, offset) + 1
        reporter.error("E0005", message, Span(path, line, offset - text.rfind("\n", 0, offset)))
        raise Abort()

    def size(name: str, depth: int) -> int:
        if name in sizes:
            return sizes[name]
        if depth > limits.max_entity_depth:
            over(where[name], f"entities refer to entities more than {limits.max_entity_depth} deep (the entity "
                 "nesting limit; raise it with --max-expansion N --max-entity-depth N)")
        sizes[name] = 0  # a cycle: expat reports it
        value = values[name] or ""
        total = len(value)
        for ref in _ENTITY_REF.finditer(value):
            if ref.group(1) in values:
                total += size(ref.group(1), depth + 1) - len(ref.group(0))
            if total > limits.max_expansion:
                over(where[name], f"entity &{name}; expands to more than {limits.max_expansion:,} characters (the "
                     "entity expansion limit; raise it with --max-expansion N)")
        sizes[name] = total
        return total

    for name in values:
        size(name, 1)
    total = 0
    external_warned = False
    for ref in _ENTITY_REF.finditer(text, end):
        name = ref.group(1)
        if name not in values:
            continue
        if values[name] is None and not external_warned:
            external_warned = True
            line = text.count("\n", 0, ref.start()) + 1
            reporter.warning("W0006", f"external entity &{name}; is not read: recompile reads no file or "
                             "address through an entity", Span(path, line, ref.start() - text.rfind("\n", 0, ref.start())))
        total += sizes[name]
        if total > limits.max_expansion:
            over(ref.start(), f"the entities of this file expand to more than {limits.max_expansion:,} characters "
                 "(the entity expansion limit; raise it with --max-expansion N)")


def clamp(data: bytes | str, line: int, col: int) -> tuple[int, int]:
    """(line, col) moved to the nearest real place of the file: parsers report
    line 0, negative columns or places past the end on some inputs."""
    text = data.decode("utf-8", errors="replace") if isinstance(data, bytes) else data
    lines = text.split("\n")
    if text.endswith("\n") and len(lines) > 1:
        lines.pop()  # no line after the final newline
    line = min(max(line, 1), len(lines))
    return line, min(max(col, 1), len(lines[line - 1]) + 1)


_EXCERPT = re.compile(r"""(b'(?:[^'\\]|\\.)*'|b"(?:[^"\\]|\\.)*")\^(b'(?:[^'\\]|\\.)*'|b"(?:[^"\\]|\\.)*")""", re.S)


def _turtle_position(exc, data: bytes | str) -> tuple[int, int]:
    """Where a Turtle BadSyntax points: its public `message` quotes up to 60
    bytes either side of the place (`...b'before'^b'after'...`), found in the
    source near its public line number `lines` (counted from 0)."""
    raw = data.encode("utf-8") if isinstance(data, str) else data
    line = exc.lines + 1
    m = _EXCERPT.search(exc.message)
    if m is None:
        return line, 1
    before, after = ast.literal_eval(m.group(1)), ast.literal_eval(m.group(2))
    best = None
    at = raw.find(before + after)
    while at >= 0:
        found = raw.count(b"\n", 0, at + len(before)) + 1
        if best is None or abs(found - line) < abs(best[0] - line):
            best = (found, at + len(before))
        if found >= line:
            break
        at = raw.find(before + after, at + 1)
    if best is None:
        return line, 1
    offset = best[1]
    start = raw.rfind(b"\n", 0, offset) + 1
    return best[0], len(raw[start:offset].decode("utf-8", errors="replace")) + 1


def _position(exc: Exception, data: bytes | str) -> tuple[int, int]:
    if isinstance(exc, BadSyntax):
        return clamp(data, *_turtle_position(exc, data))
    # expat/SAX: line from 1, column from 0.
    if hasattr(exc, "getLineNumber"):
        return clamp(data, int(exc.getLineNumber() or 1), int(exc.getColumnNumber() or 0) + 1)
    # rdflib's RDF/XML handler: "SYSTEMID:LINE:COL: message".
    m = re.search(r":(\d+):(\d+): ", str(exc))
    if m:
        return clamp(data, int(m.group(1)), int(m.group(2)) + 1)
    m = re.search(r"line (\d+)(?:, column (\d+))?", str(exc))
    if m:
        return clamp(data, int(m.group(1)), int(m.group(2) or 0) + 1)
    return 1, 1


def _message(exc: Exception) -> str:
    if isinstance(exc, BadSyntax):  # "at line N of <uri>:\nBad syntax (WHY) at ^ in:\n..."
        text = exc.message
        start, end = text.find("Bad syntax ("), text.rfind(") at ^ in:")
        return text[start + len("Bad syntax ("):end] if 0 <= start < end else text.splitlines()[0]
    if hasattr(exc, "getMessage") and hasattr(exc, "getLineNumber"):
        return str(exc.getMessage())
    text = str(exc).strip().splitlines()[0] if str(exc).strip() else type(exc).__name__
    text = re.sub(r"^\S*:\d+:\d+: ", "", text)  # the location is in the span already
    return re.sub(r"^<[^>]*>:", "", text).strip()
