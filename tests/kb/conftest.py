"""Fixtures of the knowledge base tests (tests/kb/...), for every store kind.

- `oxigraph_server(name)`: a real `oxigraph serve --location TMP --bind
  127.0.0.1:PORT` on a free port, started once per test session and name,
  waited for until it answers, stopped at the end of the session.
- `kb`: an empty store, parametrised over the embedded store (a folder in
  tmp_path) and the server (its dataset dropped before each test).
- `corpus_kb`: a store (session-scoped, each kind) holding every file of
  ../shared/corpus and of the bundled recipes/, runtime/robots, runtime/worlds
  and ontology/ that the front end reads, each file read once for both
  stores; `.uploads` says what became of each file.
"""
from __future__ import annotations

import dataclasses
import subprocess
from pathlib import Path

import pytest

from kb_support import start_server
from support import CORPUS, ROOT

from recompile.compiler.diagnostics import Abort, Reporter
from recompile.compiler.frontend.imports import SUFFIXES, ImportCache
from recompile.kb import open_kb
from recompile.kb.prepare import UploadOptions, prepare

BUNDLED = ("recipes", "runtime/robots", "runtime/worlds", "ontology")
UPLOADED_AT = "2026-01-02T03:04:05Z"  # every fixture upload's time: no test depends on the clock


@pytest.fixture(scope="session")
def oxigraph_server(tmp_path_factory):
    """`oxigraph_server(name)` -> the URL of a running server, one per name."""
    running: dict[str, tuple[subprocess.Popen, str]] = {}

    def get(name: str = "scratch") -> str:
        if name not in running:
            try:
                running[name] = start_server(tmp_path_factory.mktemp(f"oxigraph-{name}"))
            except FileNotFoundError as exc:  # the test extra installs it: its absence is a failure
                pytest.fail(str(exc))
        return running[name][1]

    yield get
    for proc, _url in running.values():
        proc.terminate()
        try:
            proc.wait(timeout=10)
        except subprocess.TimeoutExpired:
            proc.kill()
            proc.wait()


# The server's runs are the slow tier: the quick tier tests the store's logic on the embedded
# store; the whole suite runs everything against a real `oxigraph serve` too.
STORES = ("embedded", pytest.param("server", marks=pytest.mark.slow))


@pytest.fixture(params=STORES)
def kb_location(request, tmp_path, oxigraph_server):
    """An empty store's location: a new folder, or the scratch server emptied."""
    if request.param == "embedded":
        return str(tmp_path / "kb")
    url = oxigraph_server("scratch")
    with open_kb(url) as kb:
        kb.apply("DROP ALL")
    return url


@pytest.fixture
def kb(kb_location):
    with open_kb(kb_location) as store:
        yield store


def bundled_and_corpus_files() -> list[Path]:
    files = [p for d in BUNDLED for p in sorted((ROOT / d).iterdir()) if p.name.endswith(SUFFIXES)]
    if CORPUS.is_dir():
        files += sorted(p for p in CORPUS.rglob("*") if p.is_file() and p.name.endswith(SUFFIXES))
    return files


@dataclasses.dataclass
class Upload:
    """What became of one file: its entry (kind, identifier) or the front end's diagnostics."""

    path: Path
    new: object | None  # the NewVersion stored
    diagnostics: str
    derived: str = ""  # the identifier prepare gave it (the stored one may have a -N suffix)


@pytest.fixture(scope="session")
def corpus_versions(corpus) -> list[Upload]:
    """Every file read once (the import cache shared); identifiers made
    unique by a `-N` suffix where several files name one entry (the corpus
    has three serve_drink.owl)."""
    cache, taken, out = ImportCache(), set(), []
    for path in bundled_and_corpus_files():
        reporter = Reporter()
        try:
            new = prepare(str(path), reporter, UploadOptions(uploader="tests"), cache, now=UPLOADED_AT)
        except Abort:
            out.append(Upload(path, None, reporter.render()))
            continue
        n, identifier = 1, new.id
        while identifier in taken:
            n += 1
            identifier = f"{new.id}-{n}"
        taken.add(identifier)
        out.append(Upload(path, dataclasses.replace(new, id=identifier), reporter.render(), new.id))
    return out


class CorpusKB:
    def __init__(self, store, uploads: list[Upload], location: str):
        self.store, self.uploads, self.location = store, uploads, location

    def by_name(self, relative: str) -> Upload:
        return next(u for u in self.uploads if str(u.path).endswith(relative))


@pytest.fixture(scope="session", params=STORES)
def corpus_kb(request, corpus_versions, tmp_path_factory, oxigraph_server):
    """A store holding the corpus and the bundled files (see the module docstring)."""
    if request.param == "embedded":
        location = str(tmp_path_factory.mktemp("corpus-kb") / "kb")
    else:
        location = oxigraph_server("corpus")
    store = open_kb(location)
    for u in corpus_versions:
        if u.new is not None:
            store.upload(u.new)
    yield CorpusKB(store, corpus_versions, location)
    store.close()

