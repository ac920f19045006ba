"""The embedded knowledge base: a pyoxigraph `Store` (RocksDB) in a folder.

One process at a time: RocksDB locks the folder (its `LOCK` file) for as
long as the store is open, and a second process is refused at once. But
RocksDB tidies the folder (its old LOG files) before it takes that lock, so
two processes opening at once can trip over each other; so `EmbeddedKB`
first takes a lock of its own, `flock` on `recompile.lock` in the folder,
held as long as the store is open, and opens the store only then. A second
process tries again until `wait` seconds have passed, then fails with
E0801 naming the folder. Nothing is lost either way: the waiting process
has written nothing, the holder goes on. Several robots sharing one store
go through a server (remote.py).

Each SPARQL UPDATE is one pyoxigraph `update`, which its documentation
calls transactional ("either the full operation succeeds, or nothing is
written"): a process killed mid-upload leaves the store as it was before.
"""
from __future__ import annotations

import os
import time

import pyoxigraph

try:
    import fcntl
except ImportError:  # not POSIX: RocksDB's own lock alone
    fcntl = None

from .store import KBError, KnowledgeBase
from .terms import python_value

POLL = 0.05  # seconds between tries at a locked store
LOCK_NAME = "recompile.lock"


class EmbeddedKB(KnowledgeBase):
    def __init__(self, folder: str, wait: float = 10.0, create: bool = True):
        self.location = folder
        self._store = None
        if not create and not os.path.isdir(folder):
            raise KBError("E0801", f"no knowledge base at {folder} (`recompile kb upload` creates one)", folder)
        try:
            os.makedirs(folder, exist_ok=True)
            self._lock = open(os.path.join(folder, LOCK_NAME), "a+b")  # noqa: SIM115 (held while open)
        except OSError as exc:
            raise KBError("E0801", f"cannot open the knowledge base {folder}: {exc.strerror or exc}", folder) from None
        deadline = time.monotonic() + max(wait, 0.0)
        while True:
            try:
                if fcntl is not None:
                    fcntl.flock(self._lock.fileno(), fcntl.LOCK_EX | fcntl.LOCK_NB)
                self._store = pyoxigraph.Store(folder)
                return
            except OSError as exc:
                locked = isinstance(exc, BlockingIOError) or "lock" in str(exc).lower()
                if not locked:
                    self.close()
                    raise KBError("E0801", f"cannot open the knowledge base {folder}: {exc}", folder) from None
                if time.monotonic() >= deadline:
                    self.close()
                    raise KBError("E0801", f"the knowledge base {folder} is in use by another process (waited "
                                  f"{wait:g} s; --kb-wait SECONDS waits longer, a server shares one store "
                                  "between processes)", folder) from None
                time.sleep(POLL)

    def close(self) -> None:
        # pyoxigraph has no close(): the store (and RocksDB's lock) goes with its last reference.
        self._store = None
        lock, self._lock = getattr(self, "_lock", None), None
        if lock is not None:
            lock.close()  # and with the file, our lock

    def _open(self) -> pyoxigraph.Store:
        if self._store is None:
            raise KBError("E0801", f"the knowledge base {self.location} is closed", self.location)
        return self._store

    def _query(self, query: str):
        try:
            return self._open().query(query)
        except SyntaxError as exc:
            raise KBError("E0814", f"malformed SPARQL: {exc}", self.location) from None

    def select(self, query: str) -> list[dict]:
        solutions = self._query(query)
        if isinstance(solutions, pyoxigraph.QueryBoolean):
            return [{"result": bool(solutions)}]
        names = [v.value for v in solutions.variables]
        rows = []
        for solution in solutions:
            row = {}
            for name in names:
                value = solution[name]
                if value is not None:
                    row[name] = python_value(value)
            rows.append(row)
        return rows

    def construct(self, query: str) -> str:
        triples = self._query(query)
        return pyoxigraph.serialize(triples, format=pyoxigraph.RdfFormat.N_TRIPLES).decode("utf-8")

    def results(self, query: str):
        try:
            return self._open().query(query)
        except SyntaxError as exc:
            raise KBError("E0814", f"malformed SPARQL: {exc}", self.location) from None
        except (OSError, RuntimeError, ValueError) as exc:  # a query that fails as it runs
            raise KBError("E0814", f"the query failed: {exc}", self.location) from None

    def apply(self, update: str) -> None:
        try:
            self._open().update(update)
        except SyntaxError as exc:
            raise KBError("E0814", f"malformed SPARQL update: {exc}", self.location) from None
