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



NO_CORPUS = (f"the RoboEarth/KnowRob corpus is not at {CORPUS} (it lives in ../shared beside the project, "
             "or give its folder in $RECOMPILE_CORPUS)")


def pytest_collection_modifyitems(config, items):
    """A test reads the corpus through the `corpus` fixture (or one built on it),
    or carries `@pytest.mark.corpus` where it names corpus files at collection
    (parametrised lists): either way it is marked `corpus` and skips, with the
    reason, when the corpus is absent, so a clone without ../shared passes."""
    present = CORPUS.is_dir()
    for item in items:
        if "corpus" in getattr(item, "fixturenames", ()):
            item.add_marker(pytest.mark.corpus)
        if not present and item.get_closest_marker("corpus") is not None:
            item.add_marker(pytest.mark.skip(reason=NO_CORPUS))


@pytest.fixture(scope="session")
def corpus() -> Path:
    """../shared/corpus (or $RECOMPILE_CORPUS); a test using it is marked `corpus`."""
    if not CORPUS.is_dir():  # only reached by a fixture's own use outside a marked test
        pytest.skip(NO_CORPUS)
    return CORPUS


@pytest.fixture
def cli():
    return run_cli
