"""Shared test fixtures: the corpus beside the project, and the CLI in-process."""
from __future__ import annotations

import contextlib
import io
import os
from dataclasses import dataclass
from pathlib import Path

import pytest
from hypothesis import HealthCheck, settings

ROOT = Path(__file__).resolve().parent.parent
CORPUS = Path(os.environ.get("RECOMPILE_CORPUS", ROOT.parent / "shared" / "corpus"))

# Property tests are derandomised so CI is repeatable; `--hypothesis-profile dev`
# explores new examples.
settings.register_profile("ci", derandomize=True, deadline=None, print_blob=True,
                          suppress_health_check=[HealthCheck.too_slow])
settings.register_profile("dev", deadline=None)
settings.load_profile(os.environ.get("HYPOTHESIS_PROFILE", "ci"))


@pytest.fixture
def corpus() -> Path:
    """../shared/corpus; tests that need it skip with a reason when it is absent."""
    if not CORPUS.is_dir():
        pytest.skip(f"RoboEarth/KnowRob corpus not found at {CORPUS} (it lives in ../shared beside the project)")
    return CORPUS


def corpus_or_skip() -> Path:
    if not CORPUS.is_dir():
        pytest.skip(f"RoboEarth/KnowRob corpus not found at {CORPUS}")
    return CORPUS


@dataclass
class Result:
    status: int
    out: str
    err: str


def run_cli(*argv: str, stdout_bytes: bool = False) -> Result:
    """Run `recompile ARGV...` in-process; returns exit status and both streams."""
    from compiler.cli import main

    out, err = io.StringIO(), io.StringIO()
    buf = io.BytesIO()
    out.buffer = buf  # type: ignore[attr-defined]  # for binary emitters
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        try:
            status = main(list(argv))
        except SystemExit as exc:  # usage errors
            status = int(exc.code or 0)
    text = out.getvalue()
    if buf.getvalue():
        text += buf.getvalue().decode("utf-8", errors="replace")
    return Result(status, text, err.getvalue())


@pytest.fixture
def cli():
    return run_cli
