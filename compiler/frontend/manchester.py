"""Manchester syntax front end: text -> frames (a small AST) -> RDF graph.

The grammar lives in `grammars/manchester.lark` (LALR(1), contextual lexer).
The parser is built once per process (lark's grammar cache makes later
processes fast) and runs with this module's `_Builder` as its inline
transformer, so no lark parse tree is ever built: each rule's callback makes a
tuple node while the parser reduces. Nodes are `(tag, first_token,
last_token, ...)` so that any node's source span is known.

The driver below owns error handling:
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
import hashlib
import logging
import re
from pathlib import Path

from lark import Lark, Token, Transformer
from lark.exceptions import UnexpectedCharacters, UnexpectedInput, UnexpectedToken
from lark.lexer import LexerState, LineCounter
from lark.utils import TextSlice
from rdflib import BNode, Graph, Literal, URIRef
from rdflib.namespace import XSD
from rdflib.term import Node

from ..diagnostics import Abort, Reporter, Span, remember_source
from . import lalr_loop

GRAMMAR = Path(__file__).resolve().parent.parent.parent / "grammars" / "manchester.lark"

# The spec's default prefixes (section 2.1 of the Manchester syntax).
DEFAULT_PREFIXES = {
    "rdf": "http://www.w3.org/1999/02/22-rdf-syntax-ns#",
    "rdfs": "http://www.w3.org/2000/01/rdf-schema#",
    "xsd": "http://www.w3.org/2001/XMLSchema#",
    "owl": "http://www.w3.org/2002/07/owl#",
}

FACETS = {
    "length": XSD.length, "minLength": XSD.minLength, "maxLength": XSD.maxLength,
    "pattern": XSD.pattern, "langRange": URIRef(DEFAULT_PREFIXES["rdf"] + "langRange"),
    "totalDigits": XSD.totalDigits, "fractionDigits": XSD.fractionDigits,
    "<=": XSD.maxInclusive, "<": XSD.maxExclusive, ">=": XSD.minInclusive, ">": XSD.minExclusive,
}

FRAME_KEYWORDS = ("Class", "ObjectProperty", "DataProperty", "AnnotationProperty", "Individual", "Datatype",
                  "EquivalentClasses", "DisjointClasses", "EquivalentProperties", "DisjointProperties",
                  "SameIndividual", "DifferentIndividuals")
# Where to resume after a syntax error: the next frame keyword outside strings,
# IRIs and comments (`Rule:` too, so each SWRL rule is reported on its own).
_RESUME = re.compile(r'"(?:[^"\\]|\\[\s\S])*"|<[^<>"{}|^`\\\x00-\x20]*>|#[^\n]*|(?<![\w:.\-])((?:%s|Rule):)'
                     % "|".join(FRAME_KEYWORDS))


@functools.lru_cache(maxsize=1)
def parser() -> Lark:
    """The LALR parser, built once per process; lark caches the analysed
    grammar on disk so a fresh process loads it in a few milliseconds."""
    return Lark(GRAMMAR.read_text(encoding="utf-8"), parser="lalr", lexer="contextual",
                start=["document", "frames"], transformer=_BUILDER, cache=True, maybe_placeholders=False)


def parse_manchester(path: str, text: str, reporter: Reporter, declared: dict | None = None
                     ) -> tuple[Graph, dict[Node, Span]]:
    """The graph of one Manchester file by the W3C OWL 2 -> RDF mapping, and
    the source span of every entity, blank node and axiom main triple.

    `declared` maps IRIs declared in other files (imports) to their kind
    ('Class', 'ObjectProperty', ...); it decides object versus data properties
    together with this file's own frames. Reports every problem of the file
    into `reporter`; raises `Abort` at the end if any was an error."""
    from .owl_to_rdf import to_rdf

    errors_before = len(reporter.errors())
    shown_before = len(reporter.diagnostics)
    doc = _Document(path, text, reporter)
    # The parse allocates millions of small tuples that all stay alive until
    # the end: the cyclic GC would rescan them again and again for nothing
    # (a third of the time, growing with the file).
    collecting = gc.isenabled()
    gc.disable()
    # rdflib logs a traceback for every ill-typed literal; we report W0105.
    term_log = logging.getLogger("rdflib.term")
    was_disabled, term_log.disabled = term_log.disabled, True
    try:
        _parse(doc)
        graph, spans = to_rdf(doc, declared or {})
    finally:
        term_log.disabled = was_disabled
        if collecting:
            gc.enable()
    if len(reporter.diagnostics) > shown_before:
        remember_source(path, text)
    if len(reporter.errors()) > errors_before:
        raise Abort()
    return graph, spans


class _Document:
    """What parsing one file produces: frames in source order plus the
    header, and the bookkeeping the RDF mapping needs (first mentions)."""

    def __init__(self, path: str, text: str, reporter: Reporter):
        self.path = path
        self.text = text
        self.reporter = reporter
        self.prefixes = dict(DEFAULT_PREFIXES)
        self.ontology: list = []          # [iri_node | None, version_node | None, header token]
        self.imports: list = []
        self.ontology_annotations: list = []
        self.frames: list = []
        self.first_mention: dict[URIRef, Token] = {}
        self.bad_prefixes: set[str] = set()
        self.iri_cache: dict[str, URIRef] = {}
        digest = hashlib.sha1(text.encode("utf-8", "surrogatepass")).hexdigest()[:8]
        self.bnode_prefix = f"mn{digest}"   # deterministic, distinct per file content
        self.anonymous: dict[str, BNode] = {}

    def span(self, first: Token, last: Token | None = None) -> Span:
        last = last if last is not None else first
        return make_span(self.path, first.line, first.column, last.end_line, last.end_column)

    def node_span(self, node) -> Span:
        return self.span(node[1], node[2])

    def error(self, code: str, message: str, first: Token, last: Token | None = None, **kw) -> None:
        self.reporter.error(code, message, self.span(first, last), **kw)

    def warning(self, code: str, message: str, first: Token, last: Token | None = None, **kw) -> None:
        self.reporter.warning(code, message, self.span(first, last), **kw)


def make_span(path: str, line: int, col: int, end_line: int, end_col: int) -> Span:
    """`Span(...)` without the frozen dataclass's per-field `object.__setattr__`
    (a fifth of the RDF mapping's time on big files); same value, same type."""
    span = _new_span(Span)
    span.__dict__.update(path=path, line=line, col=col, end_line=end_line, end_col=end_col)
    return span


_new_span = object.__new__


# ---------------------------------------------------------------- the driver

def _parse(doc: _Document) -> None:
    """Run the parser over the whole file, inserting missing commas and
    resuming after errors at the next frame keyword."""
    lark = parser()
    frontend = lark.parser
    _BUILDER.doc = doc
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
        _BUILDER.doc = None


def _run(doc: _Document, state, thread) -> UnexpectedInput | None:
    """Feed tokens until the end (None) or an error we cannot repair.

    The fast loop (lalr_loop) takes every token it can; the one it stops at
    goes through lark's own lexer and parser, whose exceptions drive the
    repairs and reports below."""
    inserted_at = -1
    lark = parser()
    while True:
        try:
            if lalr_loop.run(lark, state, thread) == lalr_loop.EOF:
                counter = thread.state.line_ctr
                end = Token("$END", "", counter.char_pos, counter.line, counter.column)
                state.feed_token(end, True)
                return None
            token = next(iter(thread.lex(state)), None)
            if token is not None:
                state.feed_token(token)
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
        except _KeywordAsName as k:
            stack = state.state_stack[:-1]  # the shift was pushed before the callback ran
            return UnexpectedToken(k.token, _expected(state, stack), state=state)


def _comma_fits(doc: _Document, state, token: Token) -> bool:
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


def _report(doc: _Document, e: UnexpectedInput) -> int:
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
    doc.error("E0101", f"expected {describe_expected(e.expected)}, found {_shown(token)}", token)
    return token.start_pos


def _end_span(doc: _Document) -> Span:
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
        phrases.append("a section keyword (" + ", ".join(sorted(_KEYWORD_TEXT.get(k, k) for k in sections)[:3])
                       + ", ...)")
    else:
        phrases.extend(repr(_KEYWORD_TEXT.get(k, k)) for k in sorted(sections))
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
    return {t.name: t.pattern.value for t in parser().terminals if t.pattern.type == "str"}


class _KeywordText(dict):
    def get(self, key, default=None):
        return _keyword_text().get(key, default)


_KEYWORD_TEXT = _KeywordText()


# ------------------------------------------------------------ the transformer

def _first(node):
    return node[1]


def _last(node):
    return node[2]


class _KeywordAsName(Exception):
    """A keyword lexed as a name where the parser wanted a name."""

    def __init__(self, token):
        self.token = token


_KEYWORD_NAMES = {k + ":" for k in FRAME_KEYWORDS} | {
    k + ":" for k in ("Prefix", "Ontology", "Import", "Annotations", "SubClassOf", "EquivalentTo", "DisjointWith",
                      "DisjointUnionOf", "HasKey", "Domain", "Range", "Characteristics", "SubPropertyOf",
                      "InverseOf", "SubPropertyChain", "Types", "Facts", "SameAs", "DifferentFrom", "Rule")}


class _Builder(Transformer):
    """Inline LALR callbacks: one per rule, each returning a tuple node.

    Expression nodes: ('N', tok, tok, URIRef) named entity; ('B', tok, tok,
    BNode) anonymous individual; ('L', tok, tok, Literal); ('or'|'and', first,
    last, [nodes]); ('not', NOT, last, node); ('some'|'only', first, last,
    property, filler); ('value', first, last, property, value); ('self', first,
    last, property); ('min'|'max'|'exactly', first, last, property, n, filler
    or None); ('facets', first, last, datatype, [(facet IRI, literal node)]);
    ('oneof', first, last, [nodes]); ('inv', INVERSE, last, named node).
    Annotations: ('A', property node, value node, [nested annotations]).
    """

    doc: _Document | None = None

    # -- terminals
    def NAME(self, tok):
        doc = self.doc
        if tok in _KEYWORD_NAMES:
            raise _KeywordAsName(tok)  # e.g. `Class:` right after `A or`
        uri = doc.iri_cache.get(tok)
        if uri is None:
            i = tok.find(":")
            prefix, local = (tok[:i], tok[i + 1:]) if i >= 0 else ("", str(tok))
            ns = doc.prefixes.get(prefix)
            if ns is None:
                if prefix not in doc.bad_prefixes:
                    doc.bad_prefixes.add(prefix)
                    if prefix:
                        doc.error("E0103", f"undefined prefix '{prefix}:' in '{tok}'", tok,
                                  notes=(f"declare it with `Prefix: {prefix}: <...>` before the ontology",))
                    else:
                        doc.error("E0103", f"undefined empty prefix ':' for the simple name '{tok}'", tok,
                                  notes=("a bare name abbreviates ':name'; declare `Prefix: : <...>`",))
                ns = f"urn:undefined-prefix:{prefix}:"
            uri = URIRef(ns + local)
            doc.iri_cache[str(tok)] = uri
        if uri not in doc.first_mention:
            doc.first_mention[uri] = tok
        return ("N", tok, tok, uri)

    def FULL_IRI(self, tok):
        uri = URIRef(tok[1:-1])
        doc = self.doc
        if uri not in doc.first_mention:
            doc.first_mention[uri] = tok
        return ("N", tok, tok, uri)

    def BLANK(self, tok):
        doc = self.doc
        label = tok[2:]
        node = doc.anonymous.get(label)
        if node is None:
            node = doc.anonymous[label] = BNode(f"{doc.bnode_prefix}a{label.replace('.', '_')}")
            doc.first_mention[node] = tok
        return ("B", tok, tok, node)

    # -- literals
    def plain_literal(self, c):
        return ("L", c[0], c[0], Literal(_unescape(c[0])))

    def lang_literal(self, c):
        return ("L", c[0], c[1], Literal(_unescape(c[0]), lang=c[1][1:]))

    def typed_literal(self, c):
        return ("L", c[0], c[1][2], self._typed(_unescape(c[0]), c[1][3], c[0], c[1][2]))

    def integer_literal(self, c):
        return ("L", c[0], c[0], Literal(str(c[0]), datatype=XSD_INTEGER))

    def decimal_literal(self, c):
        return ("L", c[0], c[0], Literal(str(c[0]), datatype=XSD_DECIMAL))

    def float_literal(self, c):
        return ("L", c[0], c[0], Literal(str(c[0])[:-1], datatype=XSD_FLOAT))

    def _typed(self, lexical: str, datatype: URIRef, first, last) -> Literal:
        literal = Literal(lexical, datatype=datatype)
        if literal.ill_typed:
            self.doc.warning("W0105", f"ill-typed literal: {lexical!r} is not a valid <{datatype}>", first, last)
        return literal

    # -- expressions
    def union(self, c):
        return ("or", c[0][1], c[-1][2], c)

    def intersection(self, c):
        return ("and", c[0][1], c[-1][2], c)

    def complement(self, c):
        return ("not", c[0], c[1][2], c[1])

    def some(self, c):
        return ("some", c[0][1], c[2][2], c[0], c[2])

    def only(self, c):
        return ("only", c[0][1], c[2][2], c[0], c[2])

    def has_value(self, c):
        return ("value", c[0][1], c[2][2], c[0], c[2])

    def has_self(self, c):
        return ("self", c[0][1], c[1], c[0])

    def cardinality(self, c):
        filler = c[3] if len(c) > 3 else None
        return (str(c[1]), c[0][1], filler[2] if filler else c[2], c[0], c[2], filler)

    def datatype_restriction(self, c):
        return ("facets", c[0][1], c[-1], c[0], c[1:-1])

    def facet(self, c):
        return (FACETS[str(c[0])], c[1])

    def one_of(self, c):
        return ("oneof", c[0], c[-1], c[1:-1])

    def inverse(self, c):
        return ("inv", c[0], c[1][2], c[1])

    # -- annotations and lists
    def annotations(self, c):
        return c[1]

    def annotation_list(self, c):
        return c

    def annotation(self, c):
        if len(c) == 3:
            return ("A", c[1], c[2], c[0])
        return ("A", c[0], c[1], [])

    def annotated_description(self, c):
        return (c[0], c[1]) if len(c) == 2 else ([], c[0])

    annotated_property = annotated_individual = annotated_description

    def description_list(self, c):
        return c

    description_list2 = property_list = property_list2 = individual_list = individual_list2 = description_list

    def characteristic(self, c):
        return (c[0], c[1]) if len(c) == 2 else ([], c[0])

    def fact(self, c):
        anns, i = ([], 0) if not isinstance(c[0], list) else (c[0], 1)
        negative = isinstance(c[i], Token)  # the NOT keyword
        if negative:
            i += 1
        return ("fact", negative, c[i], c[i + 1], anns)

    # -- sections: (keyword token, kind, annotations, payload)
    def annotation_section(self, c):
        return (c[0], "Annotations", [], c[1])

    def description_section(self, c):
        return (c[0], c[0][:-1], [], c[1])

    property_section = individuals_section = description_section

    def disjoint_union_section(self, c):
        return (c[0], "DisjointUnionOf", c[1] if len(c) == 3 else [], c[-1])

    def haskey_section(self, c):
        anns = c[1] if isinstance(c[1], list) else []
        return (c[0], "HasKey", anns, [x for x in c[1:] if not isinstance(x, list)])

    def characteristics_section(self, c):
        return (c[0], "Characteristics", [], c[1:])

    def chain_section(self, c):
        anns = c[1] if isinstance(c[1], list) else []
        return (c[0], "SubPropertyChain", anns, [x for x in c[1:] if not isinstance(x, list)])

    def facts_section(self, c):
        return (c[0], "Facts", [], c[1:])

    # -- frames: (kind, keyword token, declaration annotations, subject, sections)
    def _frame(self, kind, c):
        anns = c[1] if isinstance(c[1], list) else []
        i = 2 if isinstance(c[1], list) else 1
        self.doc.frames.append((kind, c[0], anns, c[i], c[i + 1:]))

    def class_frame(self, c):
        self._frame("Class", c)

    def property_frame(self, c):
        self._frame(str(c[0])[:-1], c)

    def individual_frame(self, c):
        self._frame("Individual", c)

    def datatype_frame(self, c):
        self._frame("Datatype", c)

    def misc_frame(self, c):
        anns = c[1] if len(c) == 3 else []
        self.doc.frames.append((str(c[0])[:-1], c[0], anns, None, c[-1]))

    # -- header
    def prefix_decl(self, c):
        self.doc.prefixes[str(c[1])[:-1]] = str(c[2][3])
        if self.doc.first_mention.get(c[2][3]) is c[2][1]:
            del self.doc.first_mention[c[2][3]]  # a namespace, not an entity
        self.doc.iri_cache.clear()  # a redeclared prefix changes what names mean

    def ontology_header(self, c):
        iris = [x for x in c[1:] if isinstance(x, tuple) and x[0] == "N"]
        self.doc.ontology = [iris[0] if iris else None, iris[1] if len(iris) > 1 else None, c[0]]

    def import_decl(self, c):
        self.doc.imports.append(c[1])

    def ontology_annotations(self, c):
        self.doc.ontology_annotations.extend(c[0])

    def document(self, c):
        return None

    frames = document


_BUILDER = _Builder()


def _unescape(tok: str) -> str:
    body = tok[1:-1]
    if "\\" not in body:
        return body
    # Only \" and \\ are escapes (spec 2.1); any other backslash stays.
    return re.sub(r'\\(["\\])', r"\1", body)


XSD_INTEGER, XSD_DECIMAL, XSD_FLOAT = XSD.integer, XSD.decimal, XSD.float
