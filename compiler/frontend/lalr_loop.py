"""The hot loop of the Manchester parser: lark's contextual lexer and LALR(1)
tables, driven in one Python function.

lark's own loop (`ContextualLexer.lex` + `ParserState.feed_token`) pays a
few method calls, attribute look-ups and a line counter per token. This loop
does the same work on the same tables, prepared once per parser
(`_Tables`) so that each token costs one regex match and a few dict look-ups:

* **one match per token.** Each parser state's lexer (lark's terminals for
  that state, in lark's order) becomes one regex that first skips whitespace
  and comments (only if no terminal can start with those characters,
  checked on the grammar's patterns) and then tries only the terminals that
  can start with the next character (a lookahead per first character, so
  the order among the candidates, and so the match, is lark's);
* **flat tables.** lark's `(Shift, state)` / `(Reduce, rule)` pairs become a
  state number or `(length, nonterminal, callback)`, so no `Rule` is hashed
  per reduction, and a unit rule whose callback returns its only child
  (`?description: conjunction`) just replaces the top state;
* **lists, not trees, for repetitions.** lark builds a `Tree` for each step of
  its `__x_star_n` helper rules and splices its children into the parent;
  `compiled_callbacks` gives those rules and their parents callbacks with the
  same results that keep a plain list instead. They are installed as the
  parser's own callbacks, so lark's loop, which takes over on errors, uses
  them too.

It only handles the happy path: at the first token it cannot lex or shift it
stops, leaving the lexer at that token's start and the parser stacks as they
are, and the caller lets lark itself take that token, which raises lark's
exceptions with lark's messages. So behaviour is lark's; only the speed
differs (tests/frontend/test_lalr_loop.py checks both loops agree).
"""
from __future__ import annotations

import functools
import re
import string
from functools import partial

from lark import Token
from lark.lexer import PatternStr, _create_unless
from lark.parse_tree_builder import ChildFilterLALR_NoPlaceholders, ExpandSingleChild
from lark.parsers.lalr_analysis import Shift

EOF, STUCK = "eof", "stuck"


class Unsupported(Exception):
    """lark's internals are not what this loop expects (another lark
    version, another grammar's shape): the caller uses lark's own loop."""


# ------------------------------------------------------------------ lexing

# The ignored text of this grammar (its %ignore WS and COMMENT): skipped in
# front of every token, inside the token's own match.
_SKIP_FIRST = frozenset(" \t\f\r\n\ufeff#")
# Possessive: lark's WS and COMMENT each match greedily, and what they took
# is never given back to a later terminal (a comment may hide `Transitive`).
_SKIP = r"(?:[ \t\f\r\n\ufeff]++|#[^\n]*+)*+"
_skip_match = re.compile(_SKIP).match
_IGNORED = {"WS": "[ \t\f\r\n\ufeff]+", "COMMENT": "#[^\n]*"}
_ASCII = [chr(i) for i in range(128)]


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


def _parsed(pattern: str):
    from re import _parser

    try:
        return _parser.parse(pattern).data
    except Exception as e:
        raise Unsupported(f"pattern {pattern!r}: {e}") from None


def _check_ignored(lark) -> None:
    """Skipping ignored text in front of each token is exact only if the
    grammar ignores exactly WS and COMMENT as written here and no other
    terminal can start with their characters."""
    patterns = {t.name: t.pattern for t in lark.lexer_conf.terminals}
    if set(lark.lexer_conf.ignore) != set(_IGNORED) or any(
            n not in patterns or patterns[n].value != v or patterns[n].flags for n, v in _IGNORED.items()):
        raise Unsupported("ignored terminals differ")
    for name, pattern in patterns.items():
        if name not in _IGNORED:
            parsed = _parsed(pattern.to_regexp())
            if any(_may_start(parsed, ch) is not False for ch in _SKIP_FIRST):
                raise Unsupported(f"{name} may start like ignored text")


# Characters whose candidates share one branch: a terminal that cannot start
# with a character only fails there at once, so one branch for everything a
# name may start with (keywords, names, prefixes, blank nodes) keeps the
# regex small and quick to compile.
_CLASSES = [string.ascii_letters + "_:", string.digits] + [c for c in _ASCII if not (c.isalnum() or c in "_:")]


@functools.lru_cache(maxsize=None)
def _first_characters(pattern: str) -> frozenset:
    """The ASCII characters a text matching `pattern` may start with."""
    if re.compile(pattern).groups:
        raise Unsupported(f"capturing group in /{pattern}/")
    parsed = _parsed(pattern)
    return frozenset(ch for ch in _ASCII if _may_start(parsed, ch) is not False)


def _state_regex(terminals) -> tuple:
    """One regex for a state's lexer: skip ignored text, then its terminals
    in lark's order, each a group, tried only where they can start. Returns
    (bound match, terminal name by group number)."""
    alternatives = [t for t in terminals if t.name not in _IGNORED]
    if any(t.pattern.flags for t in alternatives):
        raise Unsupported("flags on a terminal")
    first = [_first_characters(t.pattern.to_regexp()) for t in alternatives]
    # each class of characters -> the terminals, in order, that may start
    # with one of them; classes with the same candidates share one branch
    by_candidates: dict[tuple, list[str]] = {}
    for chars in _CLASSES:
        key = tuple(i for i, starts in enumerate(first) if not starts.isdisjoint(chars))
        if key:
            by_candidates.setdefault(key, []).append(chars)
    branches, names = [], [None]
    for key, classes in by_candidates.items():
        group = "|".join(f"({alternatives[i].pattern.to_regexp()})" for i in key)
        chars = "".join(re.escape(c) for c in "".join(classes))
        branches.append(f"(?=[{chars}])(?:{group})")
        names.extend(alternatives[i].name for i in key)
    # A token starting with a non-ASCII character matches no branch: the
    # loop stops there and lark's own lexer takes that token.
    return re.compile(_SKIP + "(?:" + "|".join(branches) + ")").match, tuple(names)


class _StateLexers(dict):
    """Parser state -> (match, terminal by group, keywords by group). A group's keywords are lark's `unless` callback for
    its terminal as a dict (a NAME whose text is `Class:` is CLASS), or None. Filled on first use of each
    state, as lark compiles its scanners lazily too."""

    def __init__(self, contextual):
        super().__init__()
        self.contextual = contextual
        self.by_lexer: dict[int, tuple] = {}

    def __missing__(self, state):
        basic = self.contextual.lexers[state]
        entry = self.by_lexer.get(id(basic))
        if entry is None:
            # lark's own split of the terminals into scanned ones and keywords
            # (`unless`), without compiling its scanner's regex as well
            terminals, callbacks = _create_unless(basic.terminals, basic.g_regex_flags, basic.re, basic.use_bytes)
            if basic.user_callbacks:
                raise Unsupported("lexer callbacks")
            keywords = {}
            for name, callback in callbacks.items():
                inner = getattr(callback, "scanner", None)
                if inner is None or not all(isinstance(t.pattern, PatternStr) and not t.pattern.flags
                                            for t in inner.terminals):
                    raise Unsupported(f"lexer callback on {name}")
                keywords[name] = {t.pattern.value: t.name for t in inner.terminals}
            match, names = _state_regex(terminals)
            by_group = tuple(keywords.get(name) for name in names)  # a tuple index beats a dict test
            entry = self.by_lexer[id(basic)] = (match, names, by_group)
        self[state] = entry
        return entry


# ------------------------------------------------------------------ parsing

class Run(list):
    """The items of a repetition (lark's `__x_star_n` rules) so far: a list
    lark would have kept as a Tree's children. Only the compiled callbacks
    ever see one (they are installed as lark's own too)."""

    __slots__ = ()


def _is_default_builder(f, name: str) -> bool:
    """Is `f` lark's own node builder for rule `name` (the transformer has no
    method for it)? Then it only makes a Tree of the children."""
    return isinstance(f, partial) and f.args == (name,) and \
        getattr(f.func, "__name__", "") in ("default_callback", "Tree")


def _filter(to_include, build, helper: bool):
    """lark's ChildFilterLALR_NoPlaceholders(to_include, build), for children
    that are Runs: the same items to `build` (a Run for a helper rule)."""
    if to_include == [(1, False)]:
        container = Run if helper else list
        return lambda c: build(container((c[1],)))
    if helper and to_include in ([(0, True), (1, False)], [(0, True), (2, False)]):
        i = to_include[1][0]

        def extend(c):  # left recursion: the run grows in place, as lark's filter does
            run = c[0]
            run.append(c[i])
            return build(run)
        return extend
    if to_include == [(0, False), (1, True)]:
        def prepend(c):
            items = [c[0]]
            items += c[1]
            return build(items)
        return prepend

    def general(c):
        items = []
        for i, expand in to_include:
            if expand:
                items += c[i]
            else:
                items.append(c[i])
        return build(items)
    return general


def compiled_callbacks(callbacks: dict) -> dict:
    """Callbacks equivalent to lark's `callbacks` (rule -> callable), except
    that the repetition helpers give `Run`s instead of Trees. Raises
    Unsupported when any callback is of a shape this does not know."""
    identity = Run  # a helper rule's own node: its (filtered) children
    out = {}
    for rule, cb in callbacks.items():
        if isinstance(rule, str):  # terminal callbacks stay
            continue
        name = rule.origin.name
        helper = name.startswith("_")
        if type(cb) is ChildFilterLALR_NoPlaceholders:
            build = cb.node_builder
            if helper:
                if not _is_default_builder(build, name):
                    raise Unsupported(f"callback on {name}")
                build = _unwrap_run
            out[rule] = _filter(list(cb.to_include), build, helper)
        elif helper:
            if not _is_default_builder(cb, name):
                raise Unsupported(f"callback on {name}")
            out[rule] = identity
        elif any(not s.is_term and s.name.startswith("_") for s in rule.expansion):
            raise Unsupported(f"{name} splices a helper without a filter")
    return out


def _unwrap_run(items):
    return items if type(items) is Run else Run(items)


@functools.lru_cache(maxsize=4)
def _tables(lark) -> tuple:
    """(state lexers, flat action table, memo, terminals no rule keeps) of a
    parser, built once; installs the compiled callbacks as the parser's own."""
    try:
        _check_ignored(lark)
        conf = lark.parser.parser.parser
        callbacks = conf.callbacks
        callbacks.update(compiled_callbacks(callbacks))
        rules = {}
        flat = {}
        for state, actions in conf.parse_table.states.items():
            row = flat[state] = {}
            for symbol, (kind, arg) in actions.items():
                if kind is Shift:
                    row[symbol] = arg
                    continue
                entry = rules.get(id(arg))
                if entry is None:
                    callback = callbacks[arg]
                    size = len(arg.expansion)
                    if size == 1 and type(callback) is ExpandSingleChild:
                        callback = None  # its node is its only child's
                    entry = rules[id(arg)] = (size, arg.origin.name, callback)
                row[symbol] = entry
        lexers = _StateLexers(lark.parser.lexer)
        # terminals that every rule filters out of its children (`_COMMA`)
        kept: dict[str, bool] = {}
        for rule in lark.rules:
            for symbol in rule.expansion:
                if symbol.is_term:
                    kept[symbol.name] = kept.get(symbol.name, False) or not symbol.filter_out
        dropped = frozenset(name for name, keep in kept.items() if not keep)
        return lexers, flat, _Configurations(lexers), dropped
    except (AttributeError, TypeError, KeyError, ValueError) as e:
        raise Unsupported(str(e)) from None


def prepare(lark) -> bool:
    """Build the tables (and install the compiled callbacks) before any
    parse, so that lark's loop and this one always share callbacks. False
    if this loop cannot run with this lark."""
    try:
        _tables(lark)
        return True
    except Unsupported:
        return False


MAX_CONFIGURATIONS = 100_000  # remembered parser stacks; past this the memo starts afresh


class _Configurations(dict):
    """The memo: a parser stack (as a tuple) -> its node
    `[stack, match, terminal by group, keyword map, edges]`.
    `edges` maps a terminal to `(reductions, terminal callback, next node)`:
    what the LALR automaton does when that terminal comes next in that
    configuration, which depends on nothing else. A repetitive file (a recipe
    has thousands of frames of a few shapes) visits few configurations, so
    most tokens are one look-up instead of a walk through the tables."""

    def __init__(self, lexers):
        super().__init__()
        self.lexers = lexers

    def node(self, stack: tuple) -> list:
        node = self.get(stack)
        if node is None:
            if len(self) >= MAX_CONFIGURATIONS:
                self.clear()  # a file of endlessly new nesting: keep memory bounded
            node = self[stack] = [stack, *self.lexers[stack[-1]], {}]
        return node


def _advance(flat, stack: list, values: list, kind: str, token, callbacks) -> list | None:
    """One token through the tables, on the real stacks: the reductions it
    triggers, then its shift. Returns the reductions that called a callback
    (`(length, callback)`, in order), or None if the token cannot be shifted
    (the reductions before that are done, as lark would have done them)."""
    done = []
    action = flat[stack[-1]].get(kind)
    while action is not None:
        if action.__class__ is int:
            stack.append(action)
            callback = callbacks.get(kind)
            values.append(callback(token) if callback is not None else token)
            return done
        size, origin, callback = action
        if callback is None:  # a unit rule whose node is its child's
            stack[-1] = flat[stack[-2]][origin]
        else:
            if size:
                children = values[-size:]
                del stack[-size:]
                del values[-size:]
            else:
                children = []
            values.append(callback(children))
            stack.append(flat[stack[-1]][origin])
            done.append((size, callback))
        action = flat[stack[-1]].get(kind)
    return None


_DROP = object()  # the edge's token is filtered out of every rule it is in: push nothing worth making


def _new_token(new_str, kind: str, value: str, start: int, end: int) -> Token:
    token = new_str(Token, value)
    token.type = kind
    token.value = value
    token.start_pos = start
    token.end_pos = end
    return token


def run(lark, state, thread, at_offsets: dict | None = None) -> str:
    """Lex and parse from the lexer's position until the end of the text
    (returns EOF; the caller feeds `$END`) or a token this loop does not
    handle (returns STUCK with the lexer at that token).

    `at_offsets`: terminal -> a function of (text, start, end) that gives
    what its callback gives for the token; such terminals, and those every
    rule filters out (`_COMMA`), get no Token object on the known path."""
    lexers, flat, configurations, dropped = _tables(lark)
    at_offsets = at_offsets or {}
    new_str = str.__new__
    lexer_state = thread.state
    counter = lexer_state.line_ctr
    text, end = lexer_state.text.text, lexer_state.text.end
    pos = begin = counter.char_pos
    stack, values = state.state_stack, state.value_stack
    callbacks = state.parse_conf.callbacks
    token = shifted = None
    try:
        node = configurations.node(tuple(stack))
    except (AttributeError, TypeError, KeyError) as e:
        raise Unsupported(str(e)) from None
    config, match, names, keywords, edges = node
    live = True  # is `stack` the real stack? (while replaying, `config` is)
    try:
        while True:
            m = match(text, pos, end)
            if m is None:  # nothing but ignored text left, or a token lark must take
                if _skip_match(text, pos, end).end() == end:
                    pos = end
                    return EOF
                return STUCK
            group = m.lastindex
            kind = names[group]
            start, stop = m.span(group)
            value = text[start:stop]
            spelled = keywords[group]
            if spelled is not None:
                kind = spelled.get(value, kind)
            edge = edges.get(kind)
            if edge is None and kind not in flat[config[-1]]:  # lark raises its error from the token's start
                pos = start
                return STUCK
            pos = stop
            if edge is None:  # first time here: walk the tables, remember the walk
                token = _new_token(new_str, kind, value, start, stop)
                if not live:
                    stack[:] = config
                    live = True
                reductions = _advance(flat, stack, values, kind, token, callbacks)
                if reductions is None:
                    pos = start
                    return STUCK
                shifted, shifted_kind = m, kind
                nxt = configurations.node(tuple(stack))
                direct = _DROP if kind in dropped else at_offsets.get(kind)
                edges[kind] = (tuple(reductions), callbacks.get(kind), direct, nxt)
                config, match, names, keywords, edges = nxt
                continue
            reductions, callback, direct, nxt = edge
            live = False
            config = nxt[0]  # where an exception in a callback leaves the parser
            for size, reduce in reductions:
                if size:
                    children = values[-size:]
                    del values[-size:]
                else:
                    children = []
                values.append(reduce(children))
            shifted, shifted_kind = m, kind
            if direct is None:
                # Token(kind, value, start) without its two Python-level
                # constructor calls, and with offsets only: lines and
                # columns are found when a place is read (positions.py)
                token = new_str(Token, value)
                token.type = kind
                token.value = value
                token.start_pos = start
                token.end_pos = stop
                values.append(callback(token) if callback is not None else token)
            elif direct is _DROP:
                values.append(None)
            else:
                values.append(direct(value, start, stop))
            _, match, names, keywords, edges = nxt
    finally:
        if not live:
            stack[:] = config
        # lark's line counter, where lark's own lexer goes on
        newlines = text.count("\n", begin, pos)
        if newlines:
            counter.line += newlines
            counter.line_start_pos = text.rfind("\n", begin, pos) + 1
        counter.char_pos = pos
        counter.column = pos - counter.line_start_pos + 1
        if shifted is not None and (token is None or token.start_pos != shifted.start(shifted.lastindex)):
            # the last token shifted had no Token made for it: lark's lexer
            # state holds one all the same
            group = shifted.lastindex
            token = _new_token(new_str, shifted_kind, shifted.group(group), *shifted.span(group))
        if token is not None:
            lexer_state.last_token = token
