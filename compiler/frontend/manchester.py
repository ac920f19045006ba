"""Manchester syntax front end: text -> frames -> RDF graph, with diagnostics.

The pipeline of one file: `grammars/manchester.lark` (LALR(1), contextual
lexer) parsed by the hot loop in lalr_loop.py with manchester_frames.BUILDER
as the inline transformer (no lark tree is built), giving frames; then
owl_to_rdf.py maps the frames to triples. The parser is built once per
process and lark's grammar cache makes a fresh process load it in ~15 ms.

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
import gc
import logging
import re
from importlib.resources import files
from pathlib import Path

from lark import Lark, Token
from lark.exceptions import UnexpectedCharacters, UnexpectedInput, UnexpectedToken
from lark.lexer import LexerState, LineCounter
from lark.utils import TextSlice
from rdflib import Graph
from rdflib.term import Node

from ..diagnostics import Abort, Reporter, Span, remember_source
from . import lalr_loop, manchester_split
from .manchester_frames import AT_OFFSETS, BUILDER, FRAME_KEYWORDS, KEYWORD_NAMES, Document, KeywordAsName

# Package data, read through importlib.resources (a real folder: lark and the import search read it as files).
GRAMMAR = Path(str(files("recompile.grammars").joinpath("manchester.lark")))
FAST = True  # drive the parse with lalr_loop (False: lark's own loop; same results, slower)

# Where to resume after a syntax error: the next frame keyword outside strings,
# IRIs and comments (`Rule:` too, so each SWRL rule is reported on its own).
_RESUME = re.compile(r'"(?:[^"\\]|\\[\s\S])*"|<[^<>"{}|^`\\\x00-\x20]*>|#[^\n]*|(?<![\w:.\-])((?:%s|Rule):)'
                     % "|".join(FRAME_KEYWORDS))


@functools.lru_cache(maxsize=1)
def parser() -> Lark:
    """The LALR parser, built once per process; lark caches the analysed
    grammar on disk so a fresh process loads it in a few milliseconds."""
    lark = Lark(GRAMMAR.read_text(encoding="utf-8"), parser="lalr", lexer="contextual",
                start=["document", "frames"], transformer=BUILDER, cache=True, maybe_placeholders=False)
    lalr_loop.prepare(lark)  # its callbacks become the parser's own, for both loops
    return lark


def parse_manchester(path: str, text: str, reporter: Reporter, declared: dict | None = None
                     ) -> tuple[Graph, dict[Node, Span]]:
    """The graph of one Manchester file by the W3C OWL 2 -> RDF mapping, and
    the source span of every entity, blank node and axiom main triple.

    `declared` maps IRIs declared in other files (imports) to their kind
    ('Class', 'ObjectProperty', ...); it decides object versus data properties
    together with this file's own frames. Reports every problem of the file
    into `reporter`; raises `Abort` at the end if any was an error."""
    graph, spans, _ = _parse_manchester(path, text, reporter, declared, fill=True)
    return graph, spans


def parse_manchester_triples(path: str, text: str, reporter: Reporter, declared: dict | None = None,
                             index=None) -> tuple[Graph, dict[Node, Span], list]:
    """`parse_manchester`, but the graph is left empty (prefixes bound) and
    its triples are returned as a list in mapping order, for the caller to
    index where it needs them (the front end: straight into the merged graph).
    `index(part)`, if given, is called with parts of that list as soon as
    each is ready (together they are all of it, each triple once); if the
    file has errors, what it was given is to be thrown away (`Abort`)."""
    return _parse_manchester(path, text, reporter, declared, fill=False, index=index)


MAX_NESTING = 1000  # brackets inside brackets; real files nest a handful
_BRACKETS = re.compile(r'"(?:[^"\\]|\\.)*"|<[^>\s]*>|[(){}\[\]]')


def _check_nesting(path: str, text: str, reporter: Reporter) -> None:
    """E0108 at the first bracket nested deeper than MAX_NESTING, before the
    parse: the parser's memory grows with the square of the depth (strings
    and IRIs are skipped)."""
    depth = 0
    for m in _BRACKETS.finditer(text):
        ch = m.group()
        if ch in "({[":
            depth += 1
            if depth > MAX_NESTING:
                line = text.count("\n", 0, m.start()) + 1
                col = m.start() - (text.rfind("\n", 0, m.start()) + 1) + 1
                remember_source(path, text)
                reporter.error("E0108", f"expression nests too deeply to translate: brackets more than "
                                        f"{MAX_NESTING} deep", Span(path, line, col, line, col + 1))
                raise Abort()
        elif ch in ")}]":
            depth = max(depth - 1, 0)


def _parse_manchester(path: str, text: str, reporter: Reporter, declared: dict | None, fill: bool, index=None):
    from .owl_to_rdf import fill_store, map_frames

    _check_nesting(path, text, reporter)
    errors_before = len(reporter.errors())
    shown_before = len(reporter.diagnostics)
    doc = Document(path, text, reporter)
    # The parse allocates millions of small tuples that all stay alive until
    # the end: the cyclic GC would rescan them again and again for nothing
    # (a third of the time, growing with the file).
    collecting = gc.isenabled()
    gc.disable()
    # rdflib logs a traceback for every ill-typed literal; we report W0105.
    term_log = logging.getLogger("rdflib.term")
    was_disabled, term_log.disabled = term_log.disabled, True
    try:
        mapped = _parse_split(doc, declared or {}, index)
        if mapped is None:
            doc = Document(path, text, reporter)
            _parse(doc)
            mapped = map_frames(doc, declared or {})
            if index is not None:
                index(mapped[2])
        graph, spans, triples = mapped
        if fill:
            fill_store(graph.store, triples)
    finally:
        term_log.disabled = was_disabled
        if collecting:
            gc.enable()
    if len(reporter.diagnostics) > shown_before:
        remember_source(path, text)
        # syntax errors come from the parse, the others from the mapping
        # after it: show them all in file order
        reporter.diagnostics[shown_before:] = sorted(
            reporter.diagnostics[shown_before:], key=lambda d: (d.span.line, d.span.col) if d.span else (0, 0))
    if len(reporter.errors()) > errors_before:
        raise Abort()
    return graph, spans, triples


# ---------------------------------------------------------------- the driver

def _parse(doc: Document) -> None:
    """Run the parser over the whole file, inserting missing commas and
    resuming after errors at the next frame keyword."""
    lark = parser()
    frontend = lark.parser
    BUILDER.doc = doc
    text = doc.text
    start, offset = "document", 0
    resumes: list[int] | None = None
    last_resume = -1
    try:
        while True:
            ip = frontend.parse_interactive(TextSlice(text, offset, len(text)), start=start)
            state, thread = ip.parser_state, ip.lexer_thread
            error = _run(doc, state, thread)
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
    finally:
        BUILDER.doc = None


def _parse_split(doc: Document, declared: dict, index=None):
    """The two-core parse and mapping of a large file (manchester_split.py):
    (graph, spans, triples) as `map_frames` gives them, or None (with
    nothing reported, `index` not called) if the caller must parse serially.
    `index(part)`: the parent's part is handed over while the child is still
    at work, the child's once merged."""
    from .owl_to_rdf import declared_kinds, map_part

    if not FAST or not manchester_split.available(doc.text):
        return None
    points = manchester_split.split_points(doc.text)
    if points is None:
        return None
    header_end, child_start = points
    diagnostics = doc.reporter.diagnostics
    shown = len(diagnostics)
    child, done = None, False
    try:
        if not _parse_part(doc, "document", 0, header_end) or len(diagnostics) != shown:
            return None
        child = manchester_split.fork_part(_parse_part, doc, child_start, len(doc.text), declared)
        if child is None:
            return None
        ok = _parse_part(doc, "frames", header_end, child_start) and len(diagnostics) == shown
        child.go(ok, declared_kinds(doc) if ok else None)
        if not ok:
            return None
        # Mapped before the child's declarations are known (the child is
        # still parsing, most often): if one of them would have changed a
        # decision, mapped again knowing them.
        mapped_at = len(diagnostics)
        mapper = map_part(doc, declared)
        theirs = child.declarations()
        if theirs is None or not theirs[0]:
            return None
        if mapper.depends_on(theirs[1]):
            del diagnostics[mapped_at:]
            mapper = map_part(doc, declared, theirs[1])
        manchester_split.prepare_intern(doc)
        if index is not None:
            # While the child maps its part. Should the parts not fit after
            # all, the serial triples include these (the parent's part maps
            # the same either way), and indexing a triple again changes nothing.
            index(mapper.triples)
        # The child's triples as it sends them, indexed as they come unless
        # the parts do not fit: every triple indexed is then one of the
        # serial mapping's too (see above).
        parts, end = [], None
        for message in child.messages():
            if message[0] == "end":
                end = message
                break
            if manchester_split.collides(mapper, message[4]):
                return None
            parts.append(message)
            if index is not None:
                index(message[1])
        if end is None:
            return None
        triples, spans = manchester_split.merge(mapper, parts, end, doc.reporter)
        done = True
        return mapper.graph, spans, triples
    finally:
        if child is not None:
            child.close()
        if not done:
            del diagnostics[shown:]  # the serial parse reports them again, in full
        BUILDER.doc = None


def _parse_part(doc: Document, start: str, begin: int, end: int) -> bool:
    """Parse text[begin:end] from rule `start` into `doc`; True if it parsed
    to its end without a syntax error."""
    frontend = parser().parser
    BUILDER.doc = doc
    try:
        ip = frontend.parse_interactive(TextSlice(doc.text, begin, end), start=start)
        return _run(doc, ip.parser_state, ip.lexer_thread) is None
    except Exception:  # anything unusual: the serial parse will report it properly
        return False
    finally:
        BUILDER.doc = None


def _run(doc: Document, state, thread) -> UnexpectedInput | None:
    """Feed tokens until the end (None) or an error we cannot repair.

    The fast loop (lalr_loop) takes every token it can; the one it stops at
    goes through lark's own lexer and parser, whose exceptions drive the
    repairs and reports below."""
    inserted_at = -1
    lark = parser()
    fast = FAST
    while True:
        try:
            if fast:
                try:
                    finished = lalr_loop.run(lark, state, thread, AT_OFFSETS) == lalr_loop.EOF
                except lalr_loop.Unsupported:
                    fast = False
                    continue
                if not finished:  # lark takes the token the fast loop stopped at
                    token = next(iter(thread.lex(state)), None)
                    if token is not None:
                        state.feed_token(token)
                    continue
            else:
                for token in thread.lex(state):
                    state.feed_token(token)
            counter = thread.state.line_ctr
            state.feed_token(Token("$END", "", counter.char_pos, counter.line, counter.column), True)
            return None
        except UnexpectedToken as e:
            e.expected = _expected(state)
            token = e.token
            if token.type == "$END" or token.start_pos is None or token.start_pos == inserted_at:
                return e
            if not _comma_fits(doc, state, token):
                return e
            try:
                state.feed_token(Token.new_borrow_pos("_COMMA", ",", token))
            except UnexpectedToken:
                return e
            doc.warning("W0101", "missing ',' between list items (accepted: the item starts a new line)", token)
            inserted_at = token.start_pos
            _rewind(thread, token)
        except UnexpectedCharacters as e:
            return e
        except KeywordAsName as k:
            stack = state.state_stack[:-1]  # the shift was pushed before the callback ran
            return UnexpectedToken(doc.located(k.token), _expected(state, stack), state=state)


def _comma_fits(doc: Document, state, token: Token) -> bool:
    """A comma may be inserted before `token` when the parser could take one
    here and the token begins its own line, as list items do in the paper."""
    if not _viable(state.parse_conf.states, state.state_stack, "_COMMA"):
        return False
    line_start = token.start_pos - (token.column - 1)
    return doc.text[line_start:token.start_pos].strip() == ""


def _rewind(thread, token: Token) -> None:
    """Move the lexer back to the start of `token` so it is lexed again in the
    parser's new state (the error path lexed it with the root lexer)."""
    counter = LineCounter("\n")
    counter.char_pos = token.start_pos
    counter.line = token.line
    counter.column = token.column
    counter.line_start_pos = token.start_pos - token.column + 1
    thread.state = LexerState(thread.state.text, counter)


def _viable(states, stack: list, terminal: str) -> bool:
    """Would the parser shift `terminal` after its reductions? LALR merges
    lookaheads of similar states, so the table alone over-reports what may
    follow; this replays the reductions on a copy of the state stack."""
    stack = list(stack)
    from lark.parsers.lalr_analysis import Shift

    for _ in range(10000):
        action = states[stack[-1]].get(terminal)
        if action is None:
            return False
        kind, arg = action
        if kind is Shift:
            return True
        size = len(arg.expansion)
        if size:
            del stack[-size:]
        goto = states[stack[-1]].get(arg.origin.name)
        if goto is None:
            return False
        stack.append(goto[1])
    return False


def _expected(state, stack: list | None = None) -> set[str]:
    states = state.parse_conf.states
    stack = stack if stack is not None else state.state_stack
    return {t for t in states[stack[-1]] if t.isupper() and _viable(states, stack, t)}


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
    """Terminal name -> its text, for the keywords (SUBCLASSOF -> 'SubClassOf:')."""
    return {t.name: t.pattern.value for t in parser().terminals if t.pattern.type == "str"}


