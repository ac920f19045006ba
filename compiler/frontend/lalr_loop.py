"""The hot loop of the Manchester parser: lark's contextual lexer and LALR(1)
tables, driven in one Python function.

lark's own loop (`ContextualLexer.lex` + `ParserState.feed_token`) pays a
few method calls, attribute look-ups and a line counter per token. This loop
does the same work on the same tables with the state in local variables, and
three shortcuts with the same results: a run of whitespace and comments is
skipped with one regex (only if no other terminal can start with those
characters, checked on the grammar's patterns); tokens are built by setting
their slots directly; and a unit rule whose lark callback just returns its
only child (`?description: conjunction`) changes the state stack only. A
10 MB file parses in 2.6 s instead of 3.4 s before these shortcuts (lark's own
loop: 4.5 s).

It only handles the happy path: at the first token it cannot lex or shift it
stops, leaving the lexer at that token's start and the parser stacks as they
are, and the caller lets lark itself take that token, which raises lark's
exceptions with lark's messages. So behaviour is lark's; only the speed
differs (tests/frontend/test_manchester.py checks both loops agree).
"""
from __future__ import annotations

import functools
import re

from lark import Token
from lark.lexer import PatternStr
from lark.parse_tree_builder import ExpandSingleChild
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


# The ignored text of this grammar (its %ignore WS and COMMENT), matched in
# one go: where the text has one of `_SKIP_FIRST` and no other terminal can
# start with it (checked on the grammar's own patterns, `_may_start`), lark's
# lexers would match WS or COMMENT, token after token, to the same end.
_SKIP_FIRST = frozenset(" \t\f\r\n\ufeff#")
_SKIP = re.compile(r"(?:[ \t\f\r\n\ufeff]+|#[^\n]*)+")
_IGNORED = {"WS": "[ \t\f\r\n\ufeff]+", "COMMENT": "#[^\n]*"}


def _may_start(items, ch: str) -> bool | None:
    """Can the parsed regex `items` (re._parser) match a text starting with
    `ch`? True/False, or None if it can match the empty string there.
    Conservative: whatever it does not understand may start with `ch`."""
    from re import _constants as c

    code = ord(ch)
    for op, arg in items:
        if op is c.LITERAL:
            return arg == code
        if op is c.NOT_LITERAL:
            return arg != code
        if op is c.IN:
            return _in_set(arg, ch)
        if op in (c.ASSERT, c.ASSERT_NOT, c.AT):
            continue  # zero width: the next item decides (ignoring the assertion is conservative)
        if op is c.SUBPATTERN or op is getattr(c, "ATOMIC_GROUP", None):
            inner = _may_start(arg[-1] if op is c.SUBPATTERN else arg, ch)
        elif op is c.BRANCH:
            found = [_may_start(branch, ch) for branch in arg[1]]
            if True in found:
                return True
            inner = None if None in found else False
        elif op in (c.MAX_REPEAT, c.MIN_REPEAT, getattr(c, "POSSESSIVE_REPEAT", None)):
            inner = _may_start(arg[2], ch)
            if inner is False and arg[0] == 0:
                inner = None
        else:
            return True
        if inner is not None:
            return inner
    return None


def _in_set(items, ch: str) -> bool:
    from re import _constants as c

    negate, hit = False, False
    for op, arg in items:
        if op is c.NEGATE:
            negate = True
        elif op is c.LITERAL:
            hit |= arg == ord(ch)
        elif op is c.RANGE:
            hit |= arg[0] <= ord(ch) <= arg[1]
        elif op is c.CATEGORY:
            pattern = {c.CATEGORY_DIGIT: r"\d", c.CATEGORY_NOT_DIGIT: r"\D", c.CATEGORY_SPACE: r"\s",
                       c.CATEGORY_NOT_SPACE: r"\S", c.CATEGORY_WORD: r"\w", c.CATEGORY_NOT_WORD: r"\W"}.get(arg)
            hit |= pattern is None or re.match(pattern, ch) is not None
        else:
            return True
    return hit != negate


def _skip_ignored(lark, ignore) -> frozenset:
    """`_SKIP_FIRST` if skipping ignored text in one match is exact for this
    grammar, else nothing (match ignored text as lark does)."""
    from re import _parser

    patterns = {t.name: t.pattern for t in lark.lexer_conf.terminals}
    if ignore != set(_IGNORED) or any(n not in patterns or patterns[n].value != v or patterns[n].flags
                                      for n, v in _IGNORED.items()):
        return frozenset()
    for name, pattern in patterns.items():
        if name in ignore:
            continue
        try:
            parsed = _parser.parse(pattern.to_regexp())
        except Exception:
            return frozenset()
        if any(_may_start(parsed.data, ch) is not False for ch in _SKIP_FIRST):
            return frozenset()
    return _SKIP_FIRST


class _RuleTable(dict):
    """Rule -> (length, name of its nonterminal, callback), filled on first
    use. The callback is None where lark's is `ExpandSingleChild` on a
    one-symbol rule (`?description: conjunction`): it returns its only child
    as it is, so the loop leaves the value stack alone."""

    def __init__(self, callbacks):
        super().__init__()
        self.callbacks = callbacks

    def __missing__(self, rule):
        callback = self.callbacks[rule]
        size = len(rule.expansion)
        if size == 1 and type(callback) is ExpandSingleChild:
            callback = None
        entry = self[rule] = (size, rule.origin.name, callback)
        return entry


@functools.lru_cache(maxsize=4)
def _lexers(lark) -> tuple[_StateLexers, frozenset, tuple]:
    ignore = frozenset(lark.lexer_conf.ignore)
    return _StateLexers(lark.parser.lexer), ignore, (_skip_ignored(lark, ignore), _SKIP.match)


def run(lark, state, thread) -> str:
    """Lex and parse from the lexer's position until the end of the text
    (returns EOF; the caller feeds `$END`) or a token this loop does not
    handle (returns STUCK with the lexer at that token)."""
    try:
        lexers, ignore, skip = _lexers(lark)
    except (AttributeError, TypeError) as e:
        raise Unsupported(str(e)) from None
    skip_first, skip_match = skip
    new_str = str.__new__
    lexer_state = thread.state
    counter = lexer_state.line_ctr
    text, end = lexer_state.text.text, lexer_state.text.end
    pos, line, line_start = counter.char_pos, counter.line, counter.line_start_pos
    stack, values = state.state_stack, state.value_stack
    table = state.parse_conf.states
    callbacks = state.parse_conf.callbacks
    rules = _RuleTable(callbacks)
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
                if text[pos] in skip_first:  # whitespace and comments, in one match
                    m = skip_match(text, pos, end)
                    if m is not None:
                        value = m.group(0)
                        newlines = value.count("\n")
                        if newlines:
                            line += newlines
                            line_start = pos + value.rindex("\n") + 1
                        pos = m.end()
                        continue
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
            # Token(kind, value, pos, ...) without its two Python-level
            # constructor calls: the same slots, set here
            token = new_str(Token, value)
            token.type = kind
            token.value = value
            token.start_pos = pos
            token.line = line
            token.column = pos - line_start + 1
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
                size, origin, callback = rules[arg]
                if callback is None:  # a unit rule whose node is its child's
                    del stack[-1]
                    stack.append(table[stack[-1]][origin][1])
                    continue
                if size:
                    children = values[-size:]
                    del stack[-size:]
                    del values[-size:]
                else:
                    children = []
                result = callback(children)
                stack.append(table[stack[-1]][origin][1])
                values.append(result)
    finally:
        counter.char_pos, counter.line, counter.line_start_pos = pos, line, line_start
        counter.column = pos - line_start + 1
        if token is not None:
            lexer_state.last_token = token
