"""Shared test fixtures: the corpus beside the project, and the CLI in-process
(the helpers themselves are in support.py)."""
from __future__ import annotations

import os
from pathlib import Path

import pytest
from hypothesis import HealthCheck, settings

from support import CORPUS, run_cli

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


@pytest.fixture
def cli():
    return run_cli
