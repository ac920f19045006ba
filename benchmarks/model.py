"""Benchmark of reading object models; prints markdown tables.

    python3 benchmarks/model.py            # full run
    python3 benchmarks/model.py --quick    # fewer repetitions, no 10,000-part model

1. The corpus's cabinet_model.owl: reading the object model out of the
   graph (parts, frames, units) against parsing the file, in one run, as a
   ratio. Reading should cost a fraction of parsing.
2. Scaling: synthetic articulated models (Turtle) of 100, 1,000 and 10,000
   parts, each part a door-like class with an `orientation` matrix relative
   to its whole (a chain of wholes ten deep), lengths in centimetres:
   parsing, reading the model, and every part's global pose for one placed
   instance. Growth should be linear (time per part roughly constant).
"""
from __future__ import annotations

import os
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent

from recompile.compiler.diagnostics import Reporter  # noqa: E402
from recompile.compiler.frontend import load  # noqa: E402
from recompile.compiler.object_model import global_poses  # noqa: E402
from recompile.compiler.object_reader import read_models  # noqa: E402
from recompile.compiler.poses import IDENTITY  # noqa: E402
from recompile.compiler.world import MapObject  # noqa: E402
from timing import median_ms  # noqa: E402  (benchmarks/timing.py)

CORPUS = Path(os.environ.get("RECOMPILE_CORPUS", ROOT.parent / "shared" / "corpus"))
CABINET = CORPUS / "roboearth/re_ontology/owl/cabinet_model.owl"
QUICK = "--quick" in sys.argv
RE = "http://www.roboearth.org/kb/roboearth.owl#"


def corpus_table() -> list[str]:
    n = 20 if QUICK else 100
    t_parse = median_ms(lambda: load(str(CABINET), [], Reporter()), n)
    onto = load(str(CABINET), [], Reporter())
    t_read = median_ms(lambda: read_models(onto, Reporter()), n)
    (model,) = read_models(onto, Reporter())
    return ["| cabinet_model.owl | median | ratio to parsing |", "|---|---:|---:|",
            f"| parse (front end) | {t_parse:.2f} ms | 1.00 |",
            f"| read the object model ({len(model.parts)} parts, {len(model.frames)} frames) | {t_read:.2f} ms | "
            f"{t_read / t_parse:.2f} |"]


def synthetic(parts: int) -> str:
    """A model of `parts` parts: chains of ten under the object, each part posed relative to its whole."""
    out = ["@prefix re: <http://www.roboearth.org/kb/roboearth.owl#> .",
           "@prefix knowrob: <http://knowrob.org/kb/knowrob.owl#> .",
           "@prefix owl: <http://www.w3.org/2002/07/owl#> .", "@prefix rdfs: <http://www.w3.org/2000/01/rdf-schema#> .",
           "@prefix unit: <http://qudt.org/vocab/unit/> .",
           "re:Model a re:RoboEarthObjRecModelPlanar ; re:roboearthObjID \"bench.model\" ; re:providesModelFor re:P0 ."]
    for i in range(parts):
        whole = None if i == 0 else (0 if i % 10 == 1 else i - 1)  # chains 1..10, 11..20, ... under P0
        out.append(f"re:P{i} a owl:Class ; rdfs:subClassOf knowrob:Door ."
                   + (f" re:P{whole} rdfs:subClassOf [ a owl:Restriction ; owl:onProperty knowrob:properPhysicalParts ;"
                      f" owl:someValuesFrom re:P{i} ] ." if whole is not None else ""))
        if whole is not None:
            entries = " ; ".join([f"knowrob:m{r}{c} {float(r == c)!r}" for r in range(4) for c in range(4)
                                  if c != 3 or r == 3] + [f'knowrob:m{r}3 "{r + 1}"^^unit:CentiM' for r in range(3)])
            out.append(f"re:P{i} rdfs:subClassOf [ a owl:Restriction ; owl:onProperty knowrob:orientation ;"
                       f" owl:hasValue re:M{i} ] . re:M{i} a knowrob:RotationMatrix3D ; knowrob:relativeTo re:P{whole}"
                       f" ; {entries} .")
    return "\n".join(out) + "\n"


def scaling_table() -> list[str]:
    rows = ["| parts | parse | read model | global poses | read + poses per part |", "|---:|---:|---:|---:|---:|"]
    instance = MapObject("http://example.org/map#cabinet1", (RE + "P0",), (0.4, 0.8, 0.8), IDENTITY)
    with tempfile.TemporaryDirectory() as tmp:
        for parts in (100, 1000) if QUICK else (100, 1000, 10000):
            path = Path(tmp) / f"model{parts}.ttl"
            path.write_text(synthetic(parts))
            t = time.perf_counter()
            onto = load(str(path), [], Reporter())
            t_parse = time.perf_counter() - t
            t = time.perf_counter()
            (model,) = read_models(onto, Reporter())
            t_read = time.perf_counter() - t
            t = time.perf_counter()
            poses = global_poses(model, instance)
            t_poses = time.perf_counter() - t
            assert len(model.parts) == parts and len(poses) == parts - 1
            rows.append(f"| {parts:,} | {t_parse * 1000:.0f} ms | {t_read * 1000:.0f} ms | {t_poses * 1000:.0f} ms | "
                        f"{(t_read + t_poses) / parts * 1e6:.0f} µs |")
    return rows


if __name__ == "__main__":
    print("\n".join(corpus_table()))
    print()
    print("\n".join(scaling_table()))
