"""Several writers at once, and a writer killed (kb/store.py's one
request per write; embedded.py's lock): nothing lost, nothing half-written,
through the server and through the embedded store."""
from __future__ import annotations

import signal
import subprocess
import sys
import threading
import time
from pathlib import Path

import pytest
from kb_support import recipe_identifier, recipe_text
from rdflib import Graph

from recompile.kb import open_kb

WRITER = Path(__file__).with_name("writer.py")
WRITERS, EACH = 8, 100


def start_writer(location: str, writer: int, count: int, batch: int, folder: Path) -> subprocess.Popen:
    folder.mkdir(exist_ok=True)
    return subprocess.Popen([sys.executable, str(WRITER), location, str(writer), str(count), str(batch),
                             str(folder)], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)


def assert_intact(kb, tag: str) -> None:
    identifier = recipe_identifier(tag)
    stored = kb.get(identifier)
    assert stored.source.decode("utf-8") == recipe_text(tag)
    graph = Graph().parse(data=kb.graph(identifier), format="nt")
    assert len(graph) == len(Graph().parse(data=recipe_text(tag), format="turtle"))


@pytest.mark.slow
def test_eight_writers_store_all_800_entries_intact(kb_location, tmp_path):
    # An embedded store is held for a batch of 25 uploads, then let go: the
    # writers take turns at its lock (waiting for it); a server takes them all at once.
    procs = [start_writer(kb_location, w, EACH, 25, tmp_path / f"w{w}") for w in range(WRITERS)]
    outputs = [p.communicate(timeout=300) for p in procs]
    for p, (out, err) in zip(procs, outputs):
        assert p.returncode == 0, err[-2000:]
        assert len(out.split()) == EACH
    with open_kb(kb_location) as kb:
        ids = [e.id for e in kb.list()]
        assert len(ids) == WRITERS * EACH
        assert set(ids) == {recipe_identifier(f"w{w}n{n}") for w in range(WRITERS) for n in range(EACH)}
        for w in range(WRITERS):  # every entry of one writer in full, a sample of the others
            for n in range(0, EACH, 1 if w == 0 else 25):
                assert_intact(kb, f"w{w}n{n}")


def test_a_writer_killed_mid_upload_leaves_exactly_the_completed_uploads(kb_location, tmp_path):
    proc = start_writer(kb_location, 9, 10_000, 10_000, tmp_path / "w9")
    done = []
    deadline = time.monotonic() + 60
    while len(done) < 15 and time.monotonic() < deadline:
        line = proc.stdout.readline()
        if not line:
            break
        done.append(line.strip())
    time.sleep(0.013)  # somewhere inside an upload
    proc.send_signal(signal.SIGKILL)
    rest, _err = proc.communicate()
    assert len(done) == 15, "the writer did not get going"
    done += rest.split()  # what it printed before it was killed
    with open_kb(kb_location, wait=10) as kb:
        ids = sorted(e.id for e in kb.list())
        printed = sorted(done)
        # Stored but killed before printing it: the one in flight may be there, whole.
        assert ids == printed or (len(ids) == len(printed) + 1 and set(printed) < set(ids))
        for identifier in ids:
            tag = identifier.rsplit(".serve", 1)[1]
            assert_intact(kb, tag)
        # the entries' graphs, the metadata and the class hierarchy (layout.CLASSES)
        assert kb.select("SELECT (COUNT(DISTINCT ?g) AS ?n) WHERE { GRAPH ?g { ?s ?p ?o } }")[0]["n"] == len(ids) + 2


@pytest.mark.timeout(120)
def test_a_second_process_waits_for_the_embedded_store_then_fails_naming_it(tmp_path):
    from recompile.kb import KBError

    folder = str(tmp_path / "kb")
    open_kb(folder).close()
    # The holder keeps the store until it is told to let go (a line on its standard input).
    holder = subprocess.Popen([sys.executable, "-c", "import sys\nfrom recompile.kb import open_kb\n"
                               f"kb = open_kb({folder!r})\nprint('held', flush=True)\nsys.stdin.readline()\n"
                               "kb.close()"], stdin=subprocess.PIPE, stdout=subprocess.PIPE, text=True)
    try:
        assert holder.stdout.readline().strip() == "held"
        started = time.monotonic()
        with pytest.raises(KBError) as exc:
            open_kb(folder, wait=0.5)
        assert time.monotonic() - started >= 0.5  # it waited its bound ...
        assert holder.poll() is None  # ... and gave up while the holder still held the store
        assert exc.value.code == "E0801" and folder in exc.value.message and "--kb-wait" in exc.value.message
        opened: list = []
        waiting = threading.Thread(target=lambda: opened.append(open_kb(folder, wait=60)))
        waiting.start()  # waits for the holder ...
        holder.stdin.write("let go\n")
        holder.stdin.flush()
        waiting.join()
        assert len(opened) == 1  # ... and opens the store once it lets go
        with opened[0] as kb:
            assert kb.list() == []
    finally:
        holder.kill()
        holder.wait()
        holder.stdin.close()
        holder.stdout.close()
