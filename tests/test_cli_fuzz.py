"""Fuzzing the command line: mutated corpus and bundled files never reach an
internal error.

Each case takes a real input (the corpus beside the project, the bundled
recipe, world, robot and vocabularies), mutates it with a fixed seed
(truncation, byte insertion, keyword swaps, deep nesting, entity tricks),
runs `recompile` in-process on it, and checks what a user would see: an exit
status of 0, 1 or 2, no traceback, no E0000, every error located
(`PATH:LINE:COL: error:`, or `PATH: error:` for the whole file), and no run
that hangs (over a minute). Each test runs a fixed number of cases from a fixed
seed: the same cases on every machine, however fast.
"""
from __future__ import annotations

import random
import re
import time
from pathlib import Path

import pytest

from support import ROOT, run_cli

SEED = 20261216
CORPUS_CASES = 200  # a fixed count from the fixed seed: what the suite's time allows, whatever the machine
HANG = 60.0  # seconds: one run over this is a hang (a guard, not a measure of speed)
SMALL = 80_000  # bytes: larger corpus files would spend the cases on parsing

BUNDLED = [ROOT / "recipes" / "serve_a_drink.owl", ROOT / "ontology" / "knowrob-base.omn",
           ROOT / "ontology" / "srdl-base.omn", ROOT / "runtime" / "worlds" / "hospital_room.owl",
           ROOT / "runtime" / "robots" / "recompile_mm.owl", ROOT / "runtime" / "robots" / "recompile_mm.urdf",
           ROOT / "tests" / "srdl" / "fig6.omn"]

SWAPS = [(b"SubClassOf:", b"EquivalentTo:"), (b" some ", b" only "), (b" value ", b" some "),
         (b"Individual:", b"Class:"), (b"Class:", b"ObjectProperty:"), (b"Facts:", b"Types:"),
         (b"rdf:resource", b"rdf:about"), (b"rdf:about", b"rdf:ID"), (b"owl:Restriction", b"owl:Class"),
         (b"owl:someValuesFrom", b"owl:hasValue"), (b"owl:onProperty", b"owl:onClass"),
         (b"rdf:parseType=\"Collection\"", b"rdf:parseType=\"Literal\""), (b"<joint", b"<link"),
         (b"type=\"revolute\"", b"type=\"wobbly\""), (b"occursBeforeInOrdering", b"occursAfterInOrdering"),
         (b"subAction", b"orderingConstraints"), (b"Prefix:", b"Import:"), (b"@prefix", b"@base")]
NOISE = [b"<", b">", b"&", b";", b"\"", b"'", b"(", b")", b"{", b"}", b",", b":", b"\x00", b"\xff\xfe",
         b"\n", b"#", b"]]>", b"<!--", b"\\", b"\xc3", b"^^", b"@", b"_:b0", b"\t"]


def truncate(data: bytes, rng: random.Random) -> bytes:
    return data[:rng.randrange(len(data))]


def insert(data: bytes, rng: random.Random) -> bytes:
    for _ in range(rng.randint(1, 4)):
        at = rng.randrange(len(data) + 1)
        data = data[:at] + rng.choice(NOISE) + data[at:]
    return data


def swap(data: bytes, rng: random.Random) -> bytes:
    present = [(a, b) for a, b in SWAPS if a in data] or [(a, b) for b, a in SWAPS if b in data]
    if not present:
        return insert(data, rng)
    a, b = rng.choice(present)
    hits = [m.start() for m in re.finditer(re.escape(a), data)]
    at = rng.choice(hits)
    return data[:at] + b + data[at + len(a):]


def nest(data: bytes, rng: random.Random) -> bytes:
    depth = rng.choice((200, 3000, 20000))
    text = data.lstrip()
    if text.startswith(b"<"):  # XML: deep elements inside the root
        close = data.rfind(b"</")
        inner = b"<x:a xmlns:x=\"http://e.org/x#\">" * depth + b"</x:a>" * depth
        return data[:close] + inner + data[close:] if close > 0 else inner
    if b"@prefix" in data or b"PREFIX" in data:  # Turtle: nested blank nodes
        return data + b"\n<http://e.org/s> <http://e.org/p> " + b"[ <http://e.org/p> " * depth + b"1" + \
            b" ]" * depth + b" .\n"
    at = data.find(b"SubClassOf:")
    nested = b"(" * depth + b"knowrob:Action" + b")" * depth
    if at < 0:
        return data + b"\nClass: Deep\n    SubClassOf: " + nested + b"\n"
    at += len(b"SubClassOf:")
    return data[:at] + b" " + nested + b" and" + data[at:]


def entities(data: bytes, rng: random.Random) -> bytes:
    tricks = [
        b'<!DOCTYPE rdf:RDF [<!ENTITY a "aaaaaaaaaa"><!ENTITY b "&a;&a;&a;&a;&a;&a;&a;&a;&a;&a;">'
        b'<!ENTITY c "&b;&b;&b;&b;&b;&b;&b;&b;&b;&b;"><!ENTITY d "&c;&c;&c;&c;&c;&c;&c;&c;&c;&c;">'
        b'<!ENTITY e "&d;&d;&d;&d;&d;&d;&d;&d;&d;&d;"><!ENTITY f "&e;&e;&e;&e;&e;&e;&e;&e;&e;&e;">]>',
        b'<!DOCTYPE rdf:RDF [<!ENTITY x SYSTEM "file:///etc/passwd">]>',
        b'<!DOCTYPE rdf:RDF [<!ENTITY % p SYSTEM "http://example.invalid/x.dtd"> %p;]>',
        b'<!DOCTYPE rdf:RDF [<!ENTITY loop "&loop;">]>',
    ]
    trick = rng.choice(tricks)
    start = data.find(b"<rdf:RDF")
    if start < 0:
        start = data.find(b"<robot")
    if start < 0:  # not XML: an undefined entity and a stray DOCTYPE
        return trick + data.replace(b":", b":&undefined;", 1)
    head = re.sub(rb"<!DOCTYPE.*?\]>", b"", data[:start], flags=re.S)
    body = data[start:]
    use = rng.choice([b"&f;", b"&x;", b"&loop;", b"&nope;"])
    gt = body.find(b">")
    body = body[:gt + 1] + b"<rdfs:comment xmlns:rdfs=\"http://www.w3.org/2000/01/rdf-schema#\">" + use + \
        b"</rdfs:comment>" + body[gt + 1:]
    return head + trick + body


MUTATIONS = [truncate, insert, swap, nest, entities]
LOCATED = re.compile(r"^(?P<path>.+?)(:\d+:\d+)?: error: ")


def _check(argv: list[str], seconds: float) -> list[str]:
    problems = []
    started = time.perf_counter()
    result = run_cli(*argv)
    took = time.perf_counter() - started
    if result.status not in (0, 1, 2):
        problems.append(f"exit status {result.status}")
    if "Traceback" in result.err or "Traceback" in result.out:
        problems.append("a traceback")
    if "E0000" in result.err:
        problems.append("an internal error: " + next(line for line in result.err.splitlines() if "E0000" in line))
    for line in result.err.splitlines():
        if ": error: " in line:
            m = LOCATED.match(line)
            if m is None or m.group("path") == "recompile":
                problems.append(f"an error without a place: {line}")
    if took > seconds:
        problems.append(f"took {took:.1f} s")
    return problems


def _fuzz(sources: list[Path], count: int, search: Path | None, tmp_path: Path) -> None:
    """`count` cases from the fixed seed: every mutation on every source, round-robin
    in a seeded order, as many rounds as `count` needs."""
    rng = random.Random(SEED)
    cases = [(src, mutate) for mutate in MUTATIONS for src in sources]
    rng.shuffle(cases)
    failures: list[str] = []
    for i in range(count):
        src, mutate = cases[i % len(cases)]
        data = mutate(src.read_bytes(), rng)
        path = tmp_path / f"case{i}{''.join(src.suffixes)}"
        path.write_bytes(data)
        emit = rng.choice(("tree", "turtle", "json", "xml", "robot"))
        argv = [str(path), "--emit", emit]
        if search is not None and rng.random() < 0.3:
            argv += ["-I", str(search)]
        for problem in _check(argv, HANG):
            failures.append(f"{mutate.__name__} of {src.name} ({' '.join(argv[1:])}): {problem}")
        path.unlink()
    assert not failures, "\n".join(failures)


@pytest.mark.slow
def test_mutated_bundled_files_give_located_diagnostics_never_internal_errors(tmp_path):
    _fuzz(BUNDLED, 2 * len(BUNDLED) * len(MUTATIONS), None, tmp_path)


@pytest.mark.slow
def test_mutated_corpus_files_give_located_diagnostics_never_internal_errors(corpus, tmp_path):
    sources = sorted(p for p in corpus.rglob("*") if p.is_file() and p.suffix != ".md" and p.stat().st_size < SMALL)
    _fuzz(sources, CORPUS_CASES, corpus, tmp_path)


def test_the_mutations_change_their_input():
    rng = random.Random(SEED)
    data = (ROOT / "recipes" / "serve_a_drink.owl").read_bytes()
    for mutate in MUTATIONS:
        assert mutate(data, rng) != data, mutate.__name__
