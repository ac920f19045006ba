"""Manchester syntax front end: text -> frames -> RDF graph, with diagnostics.

The pipeline of one file: `grammars/manchester.lark` (LALR(1), contextual
lexer) parsed by lark's own LALR parser with a `Builder` (manchester_frames.py)
as the inline transformer (no lark tree is built), giving frames; then
owl_to_rdf.py maps the frames to triples. Each parse makes its own `Lark`
around its own builder, so parses share no state (two threads may parse at
once); lark's grammar cache spares each of them the grammar analysis.

This module is the entry point and the driver, which owns error handling:
  * a list item on a new line where the parser wanted a comma gets a comma
    inserted and warning W0101 (the RoboEarth paper's listings leave the
    commas out);
  * any other syntax error is reported and parsing resumes at the next frame
    keyword (`Class:`, `Individual:`, ...), so every broken frame is reported;
  * the frames then go to `owl_to_rdf` (declarations first, then axioms), and
    if anything in the file was an error, `Abort` is raised at the end.
"""
from __future__ import annotations

import bisect
import functools
import re
from importlib.resources import files
from pathlib import Path

from lark import Lark, TextSlice, Token
from lark.exceptions import UnexpectedCharacters, UnexpectedInput, UnexpectedToken
from lark.parsers.lalr_interactive_parser import InteractiveParser
from rdflib import Graph
from rdflib.term import Node

from ..diagnostics import Abort, Reporter, Span
from ..limits import Limits
from .manchester_frames import FRAME_KEYWORDS, KEYWORD_NAMES, Builder, Document, KeywordAsName
from .owl_to_rdf import to_rdf

# Package data, read through importlib.resources (a real folder: lark and the import search read it as files).
GRAMMAR = Path(str(files("recompile.grammars").joinpath("manchester.lark")))

# Where to resume after a syntax error: the next frame keyword outside strings,
# IRIs and comments (`Rule:` too, so each SWRL rule is reported on its own).
_RESUME = re.compile(r'"(?:[^"\\]|\\[\s\S])*"|<[^<>"{}|^`\\\x00-\x20]*>|#[^\n]*|(?<![\w:.\-])((?:%s|Rule):)'
                     % "|".join(FRAME_KEYWORDS))


@functools.lru_cache(maxsize=1)
def grammar_text() -> str:
    """The grammar (a constant: read once)."""
    return GRAMMAR.read_text(encoding="utf-8")


def parser(builder: Builder | None = None) -> Lark:
    """A LALR parser around `builder` (None: building lark trees); lark caches
    the analysed grammar on disk, so this is no grammar analysis."""
    return Lark(grammar_text(), parser="lalr", lexer="contextual", start=["document", "frames"],
                transformer=builder, cache=True, maybe_placeholders=False)


def parse_manchester(path: str, text: str, reporter: Reporter, declared: dict | None = None,
                     limits: Limits = Limits()) -> tuple[Graph, dict[Node, Span]]:
    """The graph of one Manchester file by the W3C OWL 2 -> RDF mapping, and
    the source span of every entity, blank node and axiom main triple.

    `declared` maps IRIs declared in other files (imports) to their kind
    ('Class', 'ObjectProperty', ...); it decides object versus data properties
    together with this file's own frames. Reports every problem of the file
    into `reporter`; raises `Abort` at the end if any was an error."""
    errors_before = len(reporter.errors())
    shown_before = len(reporter.diagnostics)
    doc = Document(path, text, reporter)
    _parse(doc)
    graph, spans = to_rdf(doc, declared or {}, limits)
    if len(reporter.diagnostics) > shown_before:
        reporter.remember_source(path, text)
        # syntax errors come from the parse, the others from the mapping
        # after it: show them all in file order
        reporter.diagnostics[shown_before:] = sorted(
            reporter.diagnostics[shown_before:], key=lambda d: (d.span.line, d.span.col) if d.span else (0, 0))
    if len(reporter.errors()) > errors_before:
        raise Abort()
    return graph, spans


# ---------------------------------------------------------------- the driver

def _parse(doc: Document) -> None:
    """Run the parser over the whole file, inserting missing commas and
    resuming after errors at the next frame keyword."""
    lark = parser(Builder(doc))
    text = doc.text
    start, offset = "document", 0
    resumes: list[int] | None = None
    last_resume = -1
    while True:
        error = _run(doc, lark, start, lark.parse_interactive(_rest(text, offset), start=start))
        if error is None:
            return
        at = _report(doc, error)
        if resumes is None:
            resumes = [m.start(1) for m in _RESUME.finditer(text) if m.group(1)]
        i = bisect.bisect_left(resumes, max(at, last_resume + 1))
        if i == len(resumes):
            return
        offset = last_resume = resumes[i]
        start = "frames"


def _rest(text: str, offset: int) -> TextSlice:
    """The text from `offset` on (lark counts lines and columns from the start)."""
    return TextSlice(text, offset, len(text))


def _run(doc: Document, lark: Lark, start: str, ip: InteractiveParser) -> UnexpectedInput | None:
    """Feed tokens until the end (None) or an error we cannot repair.

    What the parser expected is lark's `accepts()`, the terminals it would
    shift after its reductions: LALR merges the lookaheads of similar states,
    so the table alone (`choices()`) over-reports what may follow."""
    inserted_at = -1
    while True:
        try:
            _feed(ip)
            ip.feed_eof()
            return None
        except UnexpectedToken as e:
            e.expected = _expected(ip)
            token = e.token
            if token.type == "$END" or token.start_pos is None or token.start_pos == inserted_at:
                return e
            if "_COMMA" not in e.expected or not _starts_line(doc, token):
                return e
            try:
                ip.feed_token(Token.new_borrow_pos("_COMMA", ",", token))
            except UnexpectedToken:
                return e
            doc.warning("W0101", "missing ',' between list items (accepted: the item starts a new line)", token)
            inserted_at = token.start_pos
            # The token was lexed for the state before the comma: lex it again from its start.
            ip.lexer_thread = lark.parse_interactive(_rest(doc.text, token.start_pos), start=start).lexer_thread
        except UnexpectedCharacters as e:
            return e
        except KeywordAsName as k:
            return UnexpectedToken(k.token, k.expected, interactive_parser=ip)


def _feed(ip: InteractiveParser) -> None:
    """Feed the lexer's tokens to the parser (lark's `exhaust_lexer`), and keep
    what the parser expects before each keyword lexed as a name: the builder
    refuses one (`KeywordAsName`) only once it is shifted, when what the parser
    expected in its place is no longer to be asked."""
    expected: set[str] = set()
    try:
        for token in ip.iter_parse():
            if token.type == "NAME" and token.value in KEYWORD_NAMES:
                expected = _expected(ip)
    except KeywordAsName as k:
        k.expected = expected
        raise


def _expected(ip: InteractiveParser) -> set[str]:
    """The terminals the parser would shift next (lark's `accepts()`), less the
    end of the file: diagnostics name what may continue the text, and a file
    may end after any frame."""
    return ip.accepts() - {"$END"}


def _starts_line(doc: Document, token: Token) -> bool:
    """Does `token` begin its own line, as the paper's list items do (a comma
    is inserted before it only then)?"""
    line_start = token.start_pos - (token.column - 1)
    return doc.text[line_start:token.start_pos].strip() == ""


def _report(doc: Document, e: UnexpectedInput) -> int:
    """Report one syntax error; returns the offset to resume after."""
    path = doc.path
    if isinstance(e, UnexpectedCharacters):
        ch = doc.text[e.pos_in_stream] if e.pos_in_stream < len(doc.text) else ""
        if ch == '"':
            msg = "unterminated string literal"
        elif ch == "<":
            msg = "unterminated or malformed IRI (a full IRI is written <...> without spaces)"
        else:
            msg = f"unexpected character {ch!r}"
        doc.reporter.error("E0102", f"{msg}; expected {describe_expected(e.allowed)}", Span(path, e.line, e.column))
        return e.pos_in_stream + 1
    token = e.token
    if token.type == "$END":
        where = _end_span(doc)
        doc.reporter.error("E0101", f"expected {describe_expected(e.expected)}, found end of file", where)
        return len(doc.text)
    if token == "Rule:":
        doc.error("E0107", "SWRL rules (`Rule:`) are an OWL API extension outside the W3C Manchester syntax; "
                  "not supported", token)
        return token.start_pos + 1
    notes = ()
    if f"{token}:" in KEYWORD_NAMES:
        notes = (f"did you mean `{token}:`? keywords end with a colon",)
    doc.error("E0101", f"expected {describe_expected(e.expected)}, found {_shown(token)}", token, notes=notes)
    return token.start_pos


def _end_span(doc: Document) -> Span:
    lines = doc.text.rstrip().splitlines() or [""]
    return Span(doc.path, len(lines), len(lines[-1]) + 1)


def _shown(token: Token) -> str:
    text = str(token)
    if len(text) > 40:
        text = text[:37] + "..."
    return repr(text) if "'" not in text else f'"{text}"'


_DESCRIPTION_START = {"NAME", "FULL_IRI", "NOT", "INVERSE", "LBRACE", "_LPAR"}
_LITERALS = {"STRING", "INTEGER", "DECIMAL", "FLOAT"}
_FRAMES = {k.upper() for k in FRAME_KEYWORDS}
_SHOWN = {
    "_COMMA": "','", "_LPAR": "'('", "_RPAR": "')'", "LBRACE": "'{'", "RBRACE": "'}'", "_LSQB": "'['",
    "RSQB": "']'", "_DTYPE": "'^^'", "LANGTAG": "a language tag", "_OR": "'or'", "_AND": "'and'",
    "_THAT": "'that'", "NOT": "'not'", "SOME": "'some'", "ONLY": "'only'", "VALUE": "'value'",
    "SELF": "'Self'", "CARDINALITY": "'min', 'max' or 'exactly'", "INVERSE": "'inverse'", "_CHAIN_O": "'o'",
    "CHARACTERISTIC": "a characteristic (Functional, Transitive, ...)",
    "FACET": "a facet (length, pattern, ...)", "FACET_OP": "'<', '<=', '>' or '>='",
    "PNAME_NS": "a prefix name such as 'o:'", "BLANK": "an anonymous individual", "$END": "end of file",
    "FULL_IRI": "a full IRI", "INTEGER": "an integer",
}


_OPERATORS = {"_OR", "_AND", "_THAT", "SOME", "ONLY", "VALUE", "SELF", "CARDINALITY", "_LSQB"}


def describe_expected(expected) -> str:
    """What the parser wanted, in words: 'a class expression', ... ."""
    rest = set(expected)
    phrases: list[str] = []
    if {"NAME", "NOT", "LBRACE"} <= rest:
        phrases.append("a class expression")
        rest -= _DESCRIPTION_START | {"ANNOTATIONS"}
    elif "NAME" in rest:
        phrases.append("an IRI")
        rest -= {"NAME", "FULL_IRI"}
    if len(rest & _LITERALS) > 1:
        phrases.append("a literal")
        rest -= _LITERALS
    if "_COMMA" in rest:
        phrases.append("','")
        rest.discard("_COMMA")
    if len(rest & _OPERATORS) >= 3:
        phrases.append("an operator (and, or, some, only, value, min, ...)")
        rest -= _OPERATORS
    sections = {t for t in rest if t not in _SHOWN and t not in _FRAMES}
    if len(sections) > 3:
        phrases.append("a section keyword (" + ", ".join(sorted(_keyword_text().get(k, k) for k in sections)[:3])
                       + ", ...)")
    else:
        phrases.extend(repr(_keyword_text().get(k, k)) for k in sorted(sections))
    rest -= sections
    if rest & _FRAMES:
        phrases.append("a new frame (Class:, Individual:, ...)")
        rest -= _FRAMES
    phrases.extend(sorted(_SHOWN[t] for t in rest if t in _SHOWN))
    if not phrases:
        return "something else"
    return phrases[0] if len(phrases) == 1 else ", ".join(phrases[:-1]) + " or " + phrases[-1]


@functools.lru_cache(maxsize=1)
def _keyword_text() -> dict[str, str]:
    """Terminal name -> its text, for the keywords (SUBCLASSOF -> 'SubClassOf:'):
    a constant of the grammar, read once."""
    return {t.name: t.pattern.value for t in parser().terminals if t.pattern.type == "str"}


