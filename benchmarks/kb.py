"""The knowledge base: 1,000 recipe uploads, embedded and against a server.

    python3 benchmarks/kb.py [--count 1000]
    python3 benchmarks/kb.py --find [--entries 10000] [--store DIR]   # find: benchmarks/kb_find.py

Each upload is what `recompile kb upload` does for one file: the front end
reads a small generated recipe (tests/kb_support.py, Turtle, 16 triples,
each one distinct), its kind and identifier are found, and one SPARQL
UPDATE stores it. Rows: the embedded store (a folder), a real `oxigraph
serve` on 127.0.0.1 (started here, stopped after), and the command line
uploading all the files in one process to the embedded store. `read` is
the front end and the description, `store` the writes; the target is all
1,000 under 60 s.
"""
from __future__ import annotations

import argparse
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "tests"))

from kb_support import recipe_text, start_server  # noqa: E402

from recompile.compiler.diagnostics import Reporter  # noqa: E402
from recompile.compiler.frontend.imports import ImportCache  # noqa: E402
from recompile.kb import open_kb  # noqa: E402
from recompile.kb.prepare import UploadOptions, prepare  # noqa: E402


def write_recipes(folder: Path, count: int) -> list[Path]:
    paths = []
    for n in range(count):
        path = folder / f"recipe{n:05d}.ttl"
        path.write_text(recipe_text(f"b{n}"), encoding="utf-8")
        paths.append(path)
    return paths


def upload_all(location: str, paths: list[Path]) -> tuple[float, float, int]:
    """(seconds reading, seconds storing, entries listed after)."""
    cache, read, stored = ImportCache(), 0.0, 0.0
    with open_kb(location) as kb:
        for path in paths:
            t0 = time.perf_counter()
            new = prepare(str(path), Reporter(), UploadOptions(uploader="bench"), cache)
            t1 = time.perf_counter()
            kb.upload(new)
            t2 = time.perf_counter()
            read, stored = read + t1 - t0, stored + t2 - t1
        return read, stored, len(kb.list())


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--count", type=int, default=1000)
    ap.add_argument("--find", action="store_true", help="benchmark find instead (benchmarks/kb_find.py)")
    ap.add_argument("--entries", type=int, default=10_000, help="--find: entries in the store")
    ap.add_argument("--store", help="--find: a folder to build the store in, or reuse (default: a temporary one)")
    ap.add_argument("--repeat", type=int, default=11, help="--find: runs of each question (the median counts)")
    args = ap.parse_args()
    if args.find:
        import kb_find

        with tempfile.TemporaryDirectory() as tmp:
            kb_find.run(args.entries, args.store, args.repeat, Path(tmp))
        return
    with tempfile.TemporaryDirectory() as tmp:
        work = Path(tmp)
        paths = write_recipes(work, args.count)
        print(f"{args.count:,} recipe uploads (each: front end + one SPARQL UPDATE)")
        print(f"{'store':<34}{'total s':>9}{'read s':>9}{'store s':>9}{'ms/upload':>11}{'listed':>8}")
        read, stored, listed = upload_all(str(work / "embedded"), paths)
        print(f"{'embedded (pyoxigraph, a folder)':<34}{read + stored:>9.1f}{read:>9.1f}{stored:>9.1f}"
              f"{1000 * (read + stored) / args.count:>11.1f}{listed:>8}")
        proc, url = start_server(work / "server")
        try:
            read, stored, listed = upload_all(url, paths)
        finally:
            proc.terminate()
            proc.wait()
        print(f"{'oxigraph serve (127.0.0.1)':<34}{read + stored:>9.1f}{read:>9.1f}{stored:>9.1f}"
              f"{1000 * (read + stored) / args.count:>11.1f}{listed:>8}")
        t0 = time.perf_counter()
        run = subprocess.run([sys.executable, "-m", "recompile.cli", "kb", "upload", *map(str, paths),
                              "--kb", str(work / "cli")], capture_output=True, text=True)
        total = time.perf_counter() - t0
        listed = len(run.stdout.split()) if run.returncode == 0 else f"exit {run.returncode}"
        print(f"{'recompile kb upload FILE x N':<34}{total:>9.1f}{'':>9}{'':>9}{1000 * total / args.count:>11.1f}"
              f"{listed:>8}")


if __name__ == "__main__":
    main()
