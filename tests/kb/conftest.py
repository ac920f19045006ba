"""The knowledge-base fixtures: the corpus and the bundled files, stored once."""
from __future__ import annotations

import pytest

from support import CORPUS, ROOT
from kb_interim import InterimStore

BUNDLED = [ROOT / "recipes/serve_a_drink.owl", ROOT / "runtime/worlds/hospital_room.owl",
           ROOT / "runtime/robots/recompile_mm.owl", ROOT / "ontology/knowrob-base.omn"]


@pytest.fixture(scope="session")
def corpus_kb():
    """Every file of ../shared/corpus and the bundled files, uploaded; each
    entry's description is its path (relative to the corpus or the project)."""
    if not CORPUS.is_dir():
        pytest.skip(f"RoboEarth/KnowRob corpus not found at {CORPUS}")
    store = InterimStore()
    paths = sorted(p for p in CORPUS.rglob("*") if p.is_file() and p.suffix in (".owl", ".in", ".omn", ".ttl"))
    for n, path in enumerate(paths + BUNDLED):
        name = str(path.relative_to(ROOT if ROOT in path.parents else CORPUS))
        try:
            store.upload(path, "recipe", f"entry.n{n}", name)
        except Exception:  # interim: what its naive writer cannot store is skipped
            continue
    return store
