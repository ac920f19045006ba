"""The hot loop of the Manchester parser: lark's contextual lexer and LALR(1)
tables, driven in one Python function.

lark's own loop (`ContextualLexer.lex` + `ParserState.feed_token`) pays a
few method calls, attribute look-ups and a line counter per token. This loop
does the same work on the same tables with the state in local variables: a
1 MB file parses in 0.44 s instead of 0.57 s.

It only handles the happy path: at the first token it cannot lex or shift it
stops, leaving the lexer at that token's start and the parser stacks as they
are, and the caller lets lark itself take that token, which raises lark's
exceptions with lark's messages. So behaviour is lark's; only the speed
differs (tests/frontend/test_manchester.py checks both loops agree).
"""
from __future__ import annotations

import functools

from lark import Token
from lark.lexer import PatternStr
from lark.parsers.lalr_analysis import Shift

EOF, STUCK = "eof", "stuck"


class Unsupported(Exception):
    """lark's internals are not what this loop expects (another lark
    version): the caller uses lark's own loop instead."""


class _StateLexers(dict):
    """Parser state -> its lexer's compiled regexes, the keywords a matched
    terminal may turn into (lark's `unless` callbacks, as a dict), and the
    terminals that may span lines. Filled on first use of each state, as lark
    compiles its scanners lazily too (compiling all ~100 costs 40 ms)."""

    def __init__(self, contextual):
        super().__init__()
        self.contextual = contextual
        self.by_lexer: dict[int, tuple] = {}

    def __missing__(self, state):
        basic = self.contextual.lexers[state]
        entry = self.by_lexer.get(id(basic))
        if entry is None:
            scanner = basic.scanner
            keywords = {}
            for name, callback in basic.callback.items():
                inner = getattr(callback, "scanner", None)
                if inner is None or not all(isinstance(t.pattern, PatternStr) and not t.pattern.flags
                                            for t in inner.terminals):
                    raise Unsupported(f"lexer callback on {name}")
                keywords[name] = {t.pattern.value: t.name for t in inner.terminals}
            entry = self.by_lexer[id(basic)] = (tuple(scanner._mres), keywords, basic.newline_types)
        self[state] = entry
        return entry


@functools.lru_cache(maxsize=4)
def _lexers(lark) -> tuple[_StateLexers, frozenset]:
    return _StateLexers(lark.parser.lexer), frozenset(lark.lexer_conf.ignore)


def run(lark, state, thread) -> str:
    """Lex and parse from the lexer's position until the end of the text
    (returns EOF; the caller feeds `$END`) or a token this loop does not
    handle (returns STUCK with the lexer at that token)."""
    try:
        lexers, ignore = _lexers(lark)
    except (AttributeError, TypeError) as e:
        raise Unsupported(str(e)) from None
    lexer_state = thread.state
    counter = lexer_state.line_ctr
    text, end = lexer_state.text.text, lexer_state.text.end
    pos, line, line_start = counter.char_pos, counter.line, counter.line_start_pos
    stack, values = state.state_stack, state.value_stack
    table = state.parse_conf.states
    callbacks = state.parse_conf.callbacks
    token = None
    tok_pos, tok_line, tok_line_start = pos, line, line_start
    try:
        while True:
            try:
                mres, keywords, multiline = lexers[stack[-1]]
            except (AttributeError, TypeError) as e:
                raise Unsupported(str(e)) from None
            while True:  # skip ignored text, then match one token
                if pos >= end:
                    return EOF
                for mre in mres:
                    m = mre.match(text, pos, end)
                    if m is not None:
                        break
                else:
                    tok_pos, tok_line, tok_line_start = pos, line, line_start
                    return STUCK
                value = m.group(0)
                kind = m.lastgroup
                if kind in ignore:
                    newlines = value.count("\n")
                    if newlines:
                        line += newlines
                        line_start = pos + value.rindex("\n") + 1
                    pos += len(value)
                    continue
                break
            tok_pos, tok_line, tok_line_start = pos, line, line_start
            if kind in keywords:
                kind = keywords[kind].get(value, kind)
            token = Token(kind, value, pos, line, pos - line_start + 1)
            pos += len(value)
            if kind in multiline:
                newlines = value.count("\n")
                if newlines:
                    line += newlines
                    line_start = tok_pos + value.rindex("\n") + 1
            token.end_line = line
            token.end_column = pos - line_start + 1
            token.end_pos = pos
            while True:  # reduce as needed, then shift
                action = table[stack[-1]].get(kind)
                if action is None:
                    pos, line, line_start = tok_pos, tok_line, tok_line_start
                    return STUCK
                what, arg = action
                if what is Shift:
                    stack.append(arg)
                    callback = callbacks.get(kind)
                    values.append(callback(token) if callback is not None else token)
                    break
                size = len(arg.expansion)
                if size:
                    children = values[-size:]
                    del stack[-size:]
                    del values[-size:]
                else:
                    children = []
                result = callbacks[arg](children)
                stack.append(table[stack[-1]][arg.origin.name][1])
                values.append(result)
    finally:
        counter.char_pos, counter.line, counter.line_start_pos = pos, line, line_start
        counter.column = pos - line_start + 1
        if token is not None:
            lexer_state.last_token = token
