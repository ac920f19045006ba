"""The libraries are used through their public APIs, read from the source:
no module reaches into lark's parser tables or lexer state, or calls rdflib's
underscored methods, and only the command line redirects file descriptors.
The one documented exception, rdflib's parsers subclassed for source
positions, is compiler/frontend/sourcemap.py alone."""
from __future__ import annotations

import re
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
SOURCES = ("compiler", "runtime", "src/recompile")

# What each pattern would mean: a library's internals, or a process-wide effect.
PRIVATE = {
    r"\blark\.lexer\b|\blalr_analysis\b|\blalr_parser_state\b": "lark's lexer state or parse tables",
    r"\.state_stack\b|\.value_stack\b|\.parse_conf\b|\bLexerState\b|\bLineCounter\b": "lark's parser internals",
    r"\._literal_n3\b|\._quote_encode\b": "rdflib's private literal writer",
    r"\bos\.dup2\b": "redirecting a file descriptor",
}
# Where a pattern is allowed, and why: the command line owns the process.
ALLOWED = {("src/recompile/cli.py", r"\bos\.dup2\b")}


def _sources():
    for top in SOURCES:
        yield from sorted((ROOT / top).rglob("*.py"))


def test_no_module_uses_a_librarys_private_interface():
    found = []
    for path in _sources():
        rel = path.relative_to(ROOT).as_posix()
        text = path.read_text(encoding="utf-8")
        for pattern, what in PRIVATE.items():
            if (rel, pattern) in ALLOWED:
                continue
            for m in re.finditer(pattern, text):
                line = text.count("\n", 0, m.start()) + 1
                found.append(f"{rel}:{line}: {m.group(0)} ({what})")
    assert found == []


def test_only_sourcemap_subclasses_rdflibs_parsers():
    # (catching rdflib's exceptions, notation3.BadSyntax, is public use)
    users = [path.relative_to(ROOT).as_posix() for path in _sources()
             if re.search(r"^class \w+\((rdfxml|notation3)\.", path.read_text(encoding="utf-8"), re.M)]
    assert users == ["compiler/frontend/sourcemap.py"]
