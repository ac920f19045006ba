"""The find part of benchmarks/kb.py: find against the raw query, embedded and served.

    python3 benchmarks/kb.py --find [--entries 10000] [--store DIR] [--repeat 11]

A knowledge base of N entries (benchmarks/kb_data.py: copies of real corpus
recipes, maps and models, each with its own classes, labels, rooms and
identifier; knowrob.owl and roboearth.owl stored once) is built through the
store's own upload, or reused from --store DIR. Each question is timed as
`find` answers it (query text built, sent, rows read into Found values,
sorted) and as the same SPARQL run raw: pyoxigraph's `Store.query` on the
folder (read-only, beside the open store), and one HTTP request of the
SPARQL 1.1 Protocol with its JSON parsed, against `oxigraph serve` on a copy
of the folder. Median of --repeat runs, milliseconds. Targets (label, room,
action): every find under 50 ms at 10,000 entries, within 1.5x of the raw
query. The paper's way (its queries in docs/knowledge-base.md: every stored
graph scanned, no index) is shown beside as information, up to 20,000
entries: at 100,000 its room query grew past 23 GB and was killed.
"""
from __future__ import annotations

import json
import shutil
import statistics
import time
import urllib.request
from pathlib import Path

import pyoxigraph

import kb_data
from kb_support import start_server
from recompile.kb import open_kb
from recompile.kb.find import Criteria, find, find_query
from recompile.kb.sparql import literal


def questions(n: int) -> list[tuple[str, Criteria, bool]]:
    """(what, criteria, has a target) for a store of n copies."""
    k = (n // 2) // 10 * 10  # a copy of serve_drink_new.owl (label, recipe) halfway in
    family = (k // 10) % kb_data.FAMILIES // 10 * 10 or 10
    return [(f'--label "serve a drink {k}"', Criteria(label=f"serve a drink {k}"), True),
            (f"--room {k + 5}", Criteria(room=str(k + 5)), True),
            (f"--action ServingFoodOrDrinkFamily{family} --object DrinkingBottle",
             Criteria(action=f"ServingFoodOrDrinkFamily{family}", object="DrinkingBottle"), True),
            (f"--street 'Karlstrasse {k + 5}' --floor 3 --room {k + 5}",
             Criteria(street=f"Karlstrasse {k + 5}", floor="3", room=str(k + 5)), False),
            ("--action ServingFoodOrDrink --object DrinkingBottle (every serving copy)",
             Criteria(action="ServingFoodOrDrink", object="DrinkingBottle"), False),
            ("--model-for IkeaExpedit2x4 (every cabinet copy)", Criteria(model_for="IkeaExpedit2x4"), False),
            (f"serve-drink-new.copy{k // 100} (identifier prefix)", Criteria(prefix=f"serve-drink-new.copy{k // 100}"),
             False)]


SCANS_UP_TO = 20_000  # entries: beyond, the paper's way (no index) outgrows this machine's memory


def scans(n: int) -> list[tuple[str, str]]:
    """The paper's queries (no index: every current graph looked into)."""
    k = (n // 2) // 10 * 10
    head = ("PREFIX knowrob: <http://knowrob.org/kb/knowrob.owl#> PREFIX kb: <urn:recompile:kb:vocab#> "
            "PREFIX rdfs: <http://www.w3.org/2000/01/rdf-schema#> SELECT DISTINCT ?id WHERE { "
            "GRAPH <urn:recompile:kb:meta> { ?entry kb:current ?source ; kb:id ?id } GRAPH ?source { ")
    return [(f'paper: rdfs:label "serve a drink {k}"', head + f"?recipe rdfs:label {literal(f'serve a drink {k}')} }} }}"),
            (f'paper: roomNumber "{k + 5}"', head + f"?room knowrob:roomNumber {literal(str(k + 5))} ; "
             "knowrob:describedInMap ?map } } ORDER BY ?id")]


def median_ms(fn, repeat: int) -> tuple[float, int]:
    times, size = [], 0
    for _ in range(repeat):
        t = time.perf_counter()
        size = fn()
        times.append(time.perf_counter() - t)
    return statistics.median(times) * 1000, size


def raw_embedded(store: pyoxigraph.Store, q: str) -> int:
    return len([[t.value if t is not None else None for t in s] for s in store.query(q)])


def raw_http(url: str, q: str) -> int:
    request = urllib.request.Request(f"{url}/query", data=q.encode("utf-8"), method="POST", headers={
        "Content-Type": "application/sparql-query", "Accept": "application/sparql-results+json"})
    with urllib.request.urlopen(request, timeout=600) as response:
        return len(json.loads(response.read())["results"]["bindings"])


def table(kb, raw, n: int, repeat: int) -> None:
    print(f"| question | answers | find ms | raw ms | find/raw | target |\n|---|---:|---:|---:|---:|---|")
    for what, c, target in questions(n):
        q = find_query(c)
        f_ms, size = median_ms(lambda: len(find(kb, c)), repeat)
        r_ms, _ = median_ms(lambda: raw(q), repeat)
        verdict = ("met" if f_ms < 50 and f_ms <= 1.5 * r_ms else "missed") if target else "information"
        print(f"| `{what}` | {size:,} | {f_ms:.1f} | {r_ms:.1f} | {f_ms / r_ms:.2f} | {verdict} |")
    if n > SCANS_UP_TO:  # the paper's roomNumber scan took 23 GB at 100,000 entries (killed: out of memory)
        print(f"| the paper's queries (every graph scanned) | | | | | not run above {SCANS_UP_TO:,} entries |")
        return
    for what, q in scans(n):
        r_ms, size = median_ms(lambda: raw(q), max(3, repeat // 4))
        print(f"| {what} | {size:,} | | {r_ms:.1f} | | information (no index) |")


def run(entries: int, store: str | None, repeat: int, work: Path) -> None:
    folder = Path(store) if store else work / "kb"
    with open_kb(str(folder)) as kb:
        have = len(kb.list())
        if have < entries + len(kb_data.ONTOLOGIES):
            t = time.perf_counter()
            kb_data.write(kb, entries, max(0, have - len(kb_data.ONTOLOGIES)))
            print(f"built {entries:,} entries through the store's upload in {time.perf_counter() - t:.0f} s\n")
        raw = pyoxigraph.Store.read_only(str(folder))
        print(f"### {entries:,} entries, embedded (pyoxigraph in a folder)\n")
        table(kb, lambda q: raw_embedded(raw, q), entries, repeat)
        del raw
    served = work / "served"
    shutil.copytree(folder, served)
    proc, url = start_server(served, patience=1800)  # 100,000 entries take minutes to open
    try:
        with open_kb(url, timeout=600) as kb:
            print(f"\n### {entries:,} entries, `oxigraph serve` on 127.0.0.1 (HTTP, SPARQL 1.1 Protocol)\n")
            table(kb, lambda q: raw_http(url, q), entries, repeat)
    finally:
        proc.terminate()
        proc.wait()
