"""Bounded on any input: mutants of real files and the classic attack shapes
end, in a bounded memory, with located diagnostics.

Every run is a fresh `recompile` process (its peak resident memory from
wait4); a run still going after a minute is a hang and fails. How long each
shape takes as it grows is measured by benchmarks/hostile.py, not here: a
test never measures the machine's speed."""
from __future__ import annotations

import os
import random
import re
import signal
import subprocess
import sys
import tempfile
from pathlib import Path

import pytest
from support import ROOT

sys.path.insert(0, str(ROOT / "benchmarks"))
import hostile  # noqa: E402  (the shapes are the benchmark's own)

pytestmark = pytest.mark.slow  # every run a fresh process

HEADER = re.compile(r"^(?P<where>\S.*?)(?::(?P<line>-?\d+):(?P<col>-?\d+))?: (?P<sev>error|warning|note): ", re.M)
HANG, MEGABYTES = 60.0, 500.0  # a run past HANG seconds is killed: a guard, not a measure of speed
BUNDLED_MUTANTS, CORPUS_MUTANTS = 20, 40  # fixed counts from a fixed seed, whatever the machine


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


def bounded(path: Path, *args: str) -> tuple[int | str, float, str]:
    """(exit status or 'killed', peak RSS MB of the run, stderr) of `recompile PATH ARGS`."""
    with tempfile.TemporaryDirectory() as tmp:
        rss_file, err_file = Path(tmp) / "rss", Path(tmp) / "err"
        with open(err_file, "wb") as err:  # a file, not a pipe: a full pipe would stall the run
            proc = subprocess.Popen([sys.executable, "-c", LAUNCHER, str(rss_file), str(path), *args], cwd=ROOT,
                                    stdout=subprocess.DEVNULL, stderr=err, start_new_session=True)
            try:
                status: int | str = proc.wait(timeout=HANG)
            except subprocess.TimeoutExpired:
                os.killpg(proc.pid, signal.SIGKILL)
                proc.wait()
                status = "killed"
        rss = int(rss_file.read_text()) / 1024 if rss_file.exists() else 0.0
        return status, rss, err_file.read_text(encoding="utf-8", errors="replace")


def assert_sane(status, rss: float, err: str, what: str) -> None:
    assert status in (0, 1), (what, status, err[-2000:])
    assert "Traceback" not in err and "[E0000]" not in err, (what, err[-2000:])
    assert rss < MEGABYTES, (what, rss)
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


BUNDLED_INPUTS = [ROOT / "recipes" / "serve_a_drink.owl", ROOT / "ontology" / "knowrob-base.omn",
                  ROOT / "ontology" / "srdl-base.omn"]
FORMATS = (["--emit", "json"], ["--emit", "turtle"], ["--emit", "manchester"], ["--emit", "rdfxml"], [])


def mutants_end_bounded_and_located(sources: list[Path], count: int, tmp_path: Path) -> None:
    """`count` mutants of `sources` from a fixed seed, each run in its own process."""
    rng = random.Random(16)
    for run in range(count):
        source = rng.choice(sources)
        mutant = tmp_path / f"m{run}{''.join(source.suffixes[-2:]) or '.owl'}"
        mutant.write_bytes(mutate(source.read_bytes(), rng))
        args = rng.choice(FORMATS)
        status, rss, err = bounded(mutant, *args)
        assert_sane(status, rss, err, f"{source.name} -> {mutant.name} {' '.join(args)}")
        mutant.unlink()


def test_mutants_of_the_bundled_files_end_bounded_and_located(tmp_path):
    mutants_end_bounded_and_located(BUNDLED_INPUTS, BUNDLED_MUTANTS, tmp_path)


def test_mutants_of_every_corpus_syntax_end_bounded_and_located(corpus, tmp_path):
    sources = sorted(p for p in corpus.rglob("*") if p.is_file() and p.suffix in (".owl", ".in", ".ttl", ".omn")
                     and p.stat().st_size < 40_000)
    mutants_end_bounded_and_located(sources, CORPUS_MUTANTS, tmp_path)


# ------------------------------------------------------------------ one regression per item

def write(tmp_path: Path, shape, size: int) -> tuple[Path, list[str]]:
    name, text, args = shape(size)
    path = tmp_path / name
    path.write_text(text, encoding="utf-8")
    return path, [a for a in args if a != "--recipe-beside"]


def test_entity_expansion_in_element_text_is_stopped_at_its_declaration(tmp_path):
    path, args = write(tmp_path, hostile.laughs, 7)
    status, rss, err = bounded(path, *args)
    assert_sane(status, rss, err, "laughs")
    assert status == 1 and "[E0005]" in err and "--max-expansion" in err
    assert re.search(r"laughs\.owl:\d+:\d+: error: entity &l\d+; expands to more than 1,000,000 characters", err)


def test_look_alike_anonymous_nodes_print_in_linear_time(tmp_path):
    path, args = write(tmp_path, hostile.look_alike, 1000)  # over 20 s with rdflib.compare
    status, rss, err = bounded(path, *args)
    assert_sane(status, rss, err, "look-alike")
    assert status == 0


@pytest.mark.parametrize("shape", [hostile.rdf_nesting, hostile.some_chain, hostile.turtle_nesting])
def test_nesting_past_the_limit_is_one_located_error_in_every_syntax(tmp_path, shape):
    path, args = write(tmp_path, shape, 120)
    status, rss, err = bounded(path, *args)
    assert_sane(status, rss, err, shape.__name__)
    assert status == 1 and "deeper than 100 levels" in err and "--max-depth N" in err
    assert len([m for m in HEADER.finditer(err) if m.group("sev") == "error"]) == 1
    status, _, err = bounded(path, *args, "--max-depth", "200")  # the limit is the user's to raise
    assert "deeper than" not in err, err


def test_twenty_thousand_parentheses_stay_small(tmp_path):
    path, args = write(tmp_path, hostile.parentheses, 20000)
    status, rss, err = bounded(path, *args)
    assert_sane(status, rss, err, "parentheses")
    assert rss < 200


def test_a_long_line_beside_a_recipe_is_no_obstacle(tmp_path):
    (tmp_path / "sibling.ttl").write_text("@prefix : <http://e.org/h#> .\n:" + "a" * 60000 + " :b :c .\n")
    recipe = tmp_path / "recipe.owl"
    recipe.write_text((ROOT / "recipes" / "serve_a_drink.owl").read_text())
    status, rss, err = bounded(recipe, "--emit", "json")
    assert_sane(status, rss, err, "long line")
    assert status == 0


def test_a_long_turtle_list_is_linear(tmp_path):
    path, args = write(tmp_path, hostile.turtle_list, 30000)
    status, rss, err = bounded(path, *args)
    assert_sane(status, rss, err, "list")
