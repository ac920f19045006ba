"""Places in a Manchester file: offsets while parsing, lines and columns when read.

As in rustc (a `Span` is two byte positions; the `SourceMap` turns them into
lines and columns for a message), the lexer and the RDF mapping carry a place
as two character offsets packed into one int (`pack`), and only a place that
someone reads (a diagnostic, a step's span in the IR) becomes a `Span` with
lines and columns, by counting newlines (a block's count, made once, and a
few characters more). A 10 MB file has some 740,000 tokens and 390,000
places; few are ever read, and an int costs nothing to make, to keep or to
send to another process.

Lines and columns are lark's: lines end at "\\n" only, columns count
characters from 1, and an end column is the column just past the place.
"""
from __future__ import annotations

from collections.abc import Iterator, Mapping
from itertools import accumulate, repeat

from ..diagnostics import Span

SHIFT = 32
LOW = (1 << SHIFT) - 1  # a file is far below 4 G characters

_new = object.__new__


def pack(lo: int, hi: int) -> int:
    """The place from offset `lo` to `hi` (exclusive), as one int."""
    return lo << SHIFT | hi


def make_span(path: str, line: int, col: int, end_line: int, end_col: int) -> Span:
    """`Span(...)` without the frozen dataclass's per-field `object.__setattr__`:
    same value, same type."""
    span = _new(Span)
    span.__dict__.update(path=path, line=line, col=col, end_line=end_line, end_col=end_col)
    return span


BLOCK = 8  # newlines are counted per 256 characters once; a place's line is then one short count away


class LineTable:
    """Offsets of one text to lines and columns. The newlines are counted
    per block of 256 characters on first use (some 10 ms for 10 MB; a text
    that is never asked about costs nothing); a place's line is then its
    block's count plus the newlines between the block's start and the place,
    its column the distance from the newline before it."""

    __slots__ = ("path", "text", "_blocks")

    def __init__(self, path: str, text: str):
        self.path = path
        self.text = text
        self._blocks: list[int] | None = None

    def _newlines_before_blocks(self) -> list[int]:
        text, size = self.text, 1 << BLOCK
        blocks = [0]
        blocks += accumulate(map(text.count, repeat("\n"), range(0, len(text), size),
                                 range(size, len(text) + size, size)))
        self._blocks = blocks
        return blocks

    def position(self, offset: int) -> tuple[int, int]:
        """(line, column) of `offset`."""
        text = self.text
        blocks = self._blocks or self._newlines_before_blocks()
        b = offset >> BLOCK
        line = blocks[b] + text.count("\n", b << BLOCK, offset) + 1
        return line, offset - text.rfind("\n", 0, offset)

    def span(self, lo: int, hi: int) -> Span:
        text = self.text
        blocks = self._blocks or self._newlines_before_blocks()
        b = lo >> BLOCK
        line = blocks[b] + text.count("\n", b << BLOCK, lo) + 1
        col = lo - text.rfind("\n", 0, lo)
        last = text.rfind("\n", lo, hi)
        if last < 0:  # on one line
            return make_span(self.path, line, col, line, col + hi - lo)
        return make_span(self.path, line, col, line + text.count("\n", lo, hi), hi - last)

    def unpack(self, place: int) -> Span:
        return self.span(place >> SHIFT, place & LOW)


class PlacedSpan(Span):
    """A `Span` known by its place: its fields are found when first read.
    Equal to (and hashed and ordered as) the `Span` with the same fields;
    copied and pickled as that `Span`. Extraction gives one to every step
    and ordering of a recipe (54,000 for 10,000 steps), and most are never
    read."""

    __slots__ = ("_at",)  # (line table, place) until read, then the Span

    def _real(self) -> Span:
        at = self._at
        if at.__class__ is tuple:
            at = at[0].unpack(at[1])
            _set_at(self, at)
        return at

    path = property(lambda self: self._real().path)
    line = property(lambda self: self._real().line)
    col = property(lambda self: self._real().col)
    end_line = property(lambda self: self._real().end_line)
    end_col = property(lambda self: self._real().end_col)

    def key(self) -> tuple[str, int, int, int, int]:
        return self._real().key()

    def __repr__(self) -> str:
        return repr(self._real())

    def __reduce__(self):
        return self._real().__reduce__()


_set_at = PlacedSpan._at.__set__  # the slot itself, past the frozen dataclass's __setattr__


def _keys(tables: list) -> Iterator:
    """The keys of chained tables, each once, where it first occurs."""
    if len(tables) == 1:
        yield from tables[0]
        return
    seen: set = set()
    for table in tables:
        for key in table:
            if key not in seen:
                seen.add(key)
                yield key


class FileSpans(Mapping):
    """Node or axiom triple -> `Span`, for one file whose places are kept
    packed and made into spans when read.

    `nodes`: dicts node -> place, the first that has a node wins (one dict;
    the two-core load chains its parts' instead of merging them). `axioms`
    and `places`: the main triple of each axiom in mapping order and its
    place; a triple written twice is at its first place. They are turned
    into a dict only when a triple is first looked up (few ever are; a
    10,000-step recipe has 260,000 axioms)."""

    __slots__ = ("lines", "nodes", "axioms", "places", "_by_triple")

    def __init__(self, lines: LineTable, nodes, axioms: list = (), places: list = ()):
        self.lines = lines
        self.nodes: list[dict] = [nodes] if isinstance(nodes, dict) else [n for n in nodes if n]
        self.axioms, self.places = axioms, places
        self._by_triple: dict | None = None

    def _triples(self) -> dict:
        if self._by_triple is None:
            # first occurrences in order (C-level: fromkeys keeps the first
            # position, the reversed update leaves the first place)
            table = dict.fromkeys(self.axioms)
            table.update(zip(reversed(self.axioms), reversed(self.places)))
            self._by_triple = table
        return self._by_triple

    def __getitem__(self, key) -> Span:
        span = self.get(key)
        if span is None:
            raise KeyError(key)
        return span

    def get(self, key, default=None):
        # asked of every step and ordering of a recipe: kept to one call
        if key.__class__ is tuple:
            place = self._triples().get(key)
            if place is None:
                return default
        else:
            for nodes in self.nodes:
                place = nodes.get(key)
                if place is not None:
                    break
            else:
                return default
        span = _new(PlacedSpan)
        _set_at(span, (self.lines, place))
        return span

    def __contains__(self, key) -> bool:
        return self.get(key) is not None

    def __iter__(self) -> Iterator:
        yield from _keys(self.nodes)
        yield from self._triples()

    def __len__(self) -> int:
        nodes = len(self.nodes[0]) if len(self.nodes) == 1 else len(set().union(*self.nodes))
        return nodes + len(self._triples())

    def __bool__(self) -> bool:  # without counting (which makes the triples' dict)
        return any(self.nodes) or bool(self.axioms)

    def __repr__(self) -> str:
        return f"FileSpans({self.lines.path!r}, {len(self)} places)"


class Spans(Mapping):
    """The spans of several files, in load order: a node's span is the one
    of the first file that has one (as when the files' dicts were merged
    with the earlier ones winning), without copying the big ones: files of
    fewer than `SMALL` spans in a row are merged into one dict, the others
    are chained."""

    SMALL = 20_000

    __slots__ = ("layers", "_gets")

    def __init__(self, layers=()):
        self.layers: list[Mapping] = []
        self._gets: list = []  # each layer's bound `get`
        for layer in layers:
            self.add(layer)

    def add(self, layer: Mapping) -> None:
        """Spans of the next file loaded (known nodes keep theirs)."""
        if not layer:
            return
        # (a file's size by its nodes: counting its axioms would make their dict)
        size = sum(map(len, layer.nodes)) + len(layer.axioms) if isinstance(layer, FileSpans) else len(layer)
        if size < self.SMALL:
            last = self.layers[-1] if self.layers else None
            if type(last) is not dict or len(last) >= self.SMALL:
                last = {}
                self.layers.append(last)
                self._gets.append(last.get)
            for key, span in layer.items():
                last.setdefault(key, span)
            return
        self.layers.append(layer)
        self._gets.append(layer.get)

    def __getitem__(self, key) -> Span:
        span = self.get(key)
        if span is None:
            raise KeyError(key)
        return span

    def get(self, key, default=None):
        for get in self._gets:
            span = get(key)
            if span is not None:
                return span
        return default

    def __contains__(self, key) -> bool:
        return any(key in layer for layer in self.layers)

    def __iter__(self) -> Iterator:
        return _keys(self.layers)

    def __len__(self) -> int:
        if len(self.layers) == 1:
            return len(self.layers[0])
        return sum(1 for _ in self)
