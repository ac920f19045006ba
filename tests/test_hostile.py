"""Bounded on any input (issue 16): mutants of real files and the classic
attack shapes end, in seconds and a bounded memory, with located diagnostics.

Every run is a fresh `recompile` process, measured as benchmarks/hostile.py
does (wall time; peak resident memory from wait4)."""
from __future__ import annotations

import os
import random
import re
import signal
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import pytest
from support import CORPUS, ROOT

sys.path.insert(0, str(ROOT / "benchmarks"))
import hostile  # noqa: E402  (the shapes are the benchmark's own)

HEADER = re.compile(r"^(?P<where>\S.*?)(?::(?P<line>-?\d+):(?P<col>-?\d+))?: (?P<sev>error|warning|note): ", re.M)
SECONDS, MEGABYTES = 10.0, 500.0
FUZZ_BUDGET = 25.0  # seconds for the whole fuzz test on a 2-core machine (the suite keeps under 8 minutes)


# The run is started by a small launcher that forks and execs it: a child forked
# straight from pytest would count pytest's own pages in its peak memory.
LAUNCHER = """import os, sys
pid = os.fork()
if pid == 0:
    os.execv(sys.executable, [sys.executable, "-m", "recompile.cli", *sys.argv[2:]])
_, status, usage = os.wait4(pid, 0)
with open(sys.argv[1], "w") as f:
    f.write(str(usage.ru_maxrss))
sys.exit(os.waitstatus_to_exitcode(status))
"""


def bounded(path: Path, *args: str) -> tuple[int | str, float, float, str]:
    """(exit status or 'killed', wall s, peak RSS MB of the run, stderr) of `recompile PATH ARGS`."""
    with tempfile.TemporaryDirectory() as tmp:
        rss_file, err_file = Path(tmp) / "rss", Path(tmp) / "err"
        with open(err_file, "wb") as err:  # a file, not a pipe: a full pipe would stall the run
            start = time.perf_counter()
            proc = subprocess.Popen([sys.executable, "-c", LAUNCHER, str(rss_file), str(path), *args], cwd=ROOT,
                                    stdout=subprocess.DEVNULL, stderr=err, start_new_session=True)
            try:
                status: int | str = proc.wait(timeout=SECONDS)
            except subprocess.TimeoutExpired:
                os.killpg(proc.pid, signal.SIGKILL)
                proc.wait()
                status = "killed"
            wall = time.perf_counter() - start
        rss = int(rss_file.read_text()) / 1024 if rss_file.exists() else 0.0
        return status, wall, rss, err_file.read_text(encoding="utf-8", errors="replace")


def assert_sane(status, wall: float, rss: float, err: str, what: str) -> None:
    assert status in (0, 1), (what, status, err[-2000:])
    assert "Traceback" not in err and "[E0000]" not in err, (what, err[-2000:])
    assert wall < SECONDS and rss < MEGABYTES, (what, wall, rss)
    for m in HEADER.finditer(err):
        if m.group("sev") == "error":
            assert m.group("line") is not None, (what, m.group(0))
            assert int(m.group("line")) >= 1 and int(m.group("col")) >= 1, (what, m.group(0))
    for line in err.splitlines():
        assert not line.startswith("recompile: error"), (what, line)  # every error names its file


# ------------------------------------------------------------------ the fuzz test

TOKENS = ["(", ")", "[", "]", "<", ">", "&", ";", '"', "'", "\n", "\\", "^^", "@", "#", ":", "some ", "and ",
          "<!ENTITY x \"&x;&x;\">", "&amp;", "Class: ", "SubClassOf: ", "@prefix : <", "rdf:parseType=\"Collection\"",
          "\x00", "\ufffd", "1e999", "NaN", "-0", "((((((((((", "[ [ [ [ [ ", "<owl:Class>" * 20]


def mutate(data: bytes, rng: random.Random) -> bytes:
    text = data.decode("utf-8", errors="replace")
    for _ in range(rng.randint(1, 4)):
        i = rng.randrange(len(text) + 1)
        op = rng.randrange(5)
        if op == 0:
            text = text[:i] + rng.choice(TOKENS) + text[i:]
        elif op == 1:
            text = text[:i] + text[i + rng.randint(1, 200):]
        elif op == 2:
            j = min(len(text), i + rng.randint(1, 300))
            text = text[:i] + text[i:j] * rng.randint(2, 5) + text[i:]
        elif op == 3:
            text = text[:i]
        else:
            lines = text.split("\n")
            rng.shuffle(lines)
            text = "\n".join(lines)
    return text.encode("utf-8", errors="replace")


def fuzz_inputs() -> list[Path]:
    """Small files of every input syntax: the bundled recipe and vocabulary, and the corpus's."""
    files = [ROOT / "recipes" / "serve_a_drink.owl", ROOT / "ontology" / "knowrob-base.omn",
             ROOT / "ontology" / "srdl-base.omn"]
    if CORPUS.is_dir():
        files += sorted(p for p in CORPUS.rglob("*") if p.is_file() and p.suffix in (".owl", ".in", ".ttl", ".omn")
                        and p.stat().st_size < 40_000)
    return files


def test_mutants_of_every_syntax_end_bounded_and_located(tmp_path):
    rng = random.Random(16)
    sources = fuzz_inputs()
    formats = (["--emit", "json"], ["--emit", "turtle"], ["--emit", "manchester"], ["--emit", "rdfxml"], [])
    started, runs = time.perf_counter(), 0
    while time.perf_counter() - started < FUZZ_BUDGET and runs < 130:
        source = rng.choice(sources)
        mutant = tmp_path / f"m{runs}{''.join(source.suffixes[-2:]) or '.owl'}"
        mutant.write_bytes(mutate(source.read_bytes(), rng))
        args = rng.choice(formats)
        status, wall, rss, err = bounded(mutant, *args)
        assert_sane(status, wall, rss, err, f"{source.name} -> {mutant.name} {' '.join(args)}")
        runs += 1
        mutant.unlink()
    assert runs >= 20  # the budget allowed a real sample


# ------------------------------------------------------------------ one regression per item

def write(tmp_path: Path, shape, size: int) -> tuple[Path, list[str]]:
    name, text, args = shape(size)
    path = tmp_path / name
    path.write_text(text, encoding="utf-8")
    return path, [a for a in args if a != "--recipe-beside"]


def test_entity_expansion_in_element_text_is_stopped_at_its_declaration(tmp_path):
    path, args = write(tmp_path, hostile.laughs, 7)
    status, wall, rss, err = bounded(path, *args)
    assert_sane(status, wall, rss, err, "laughs")
    assert status == 1 and "[E0005]" in err and "--max-expansion" in err
    assert re.search(r"laughs\.owl:\d+:\d+: error: entity &l\d+; expands to more than 1,000,000 characters", err)


def test_look_alike_anonymous_nodes_print_in_linear_time(tmp_path):
    path, args = write(tmp_path, hostile.look_alike, 1000)  # over 20 s with rdflib.compare
    status, wall, rss, err = bounded(path, *args)
    assert_sane(status, wall, rss, err, "look-alike")
    assert status == 0


@pytest.mark.parametrize("shape", [hostile.rdf_nesting, hostile.some_chain, hostile.turtle_nesting])
def test_nesting_past_the_limit_is_one_located_error_in_every_syntax(tmp_path, shape):
    path, args = write(tmp_path, shape, 120)
    status, wall, rss, err = bounded(path, *args)
    assert_sane(status, wall, rss, err, shape.__name__)
    assert status == 1 and "deeper than 100 levels" in err and "--max-depth N" in err
    assert len([m for m in HEADER.finditer(err) if m.group("sev") == "error"]) == 1
    status, _, _, err = bounded(path, *args, "--max-depth", "200")  # the limit is the user's to raise
    assert "deeper than" not in err, err


def test_twenty_thousand_parentheses_stay_small(tmp_path):
    path, args = write(tmp_path, hostile.parentheses, 20000)
    status, wall, rss, err = bounded(path, *args)
    assert_sane(status, wall, rss, err, "parentheses")
    assert rss < 200


def test_a_long_line_beside_a_recipe_costs_nothing(tmp_path):
    (tmp_path / "sibling.ttl").write_text("@prefix : <http://e.org/h#> .\n:" + "a" * 60000 + " :b :c .\n")
    recipe = tmp_path / "recipe.owl"
    recipe.write_text((ROOT / "recipes" / "serve_a_drink.owl").read_text())
    status, wall, rss, err = bounded(recipe, "--emit", "json")
    assert_sane(status, wall, rss, err, "long line")
    assert status == 0 and wall < 5


def test_a_long_turtle_list_is_linear(tmp_path):
    path, args = write(tmp_path, hostile.turtle_list, 30000)
    status, wall, rss, err = bounded(path, *args)
    assert_sane(status, wall, rss, err, "list")
