"""Benchmark of capability matching; prints markdown tables.

    python3 benchmarks/match.py            # full run
    python3 benchmarks/match.py --quick    # fewer repetitions, no 10,000-component file

1. serve_drink.owl against PR2.owl.in, models already loaded: the matching
   itself (requirement tree + match), median of many runs. Target: under
   10 ms (the RoboEarth paper reports 1.41 s for search plus matching).
2. The whole process, `recompile serve_drink.owl -I corpus --robot PR2.owl.in`
   (default output, and `--emit requirements`, which matches), wall and CPU
   time of a fresh Python. Target: under 1 s wall. On a shared machine wall
   time includes waiting for a core; the CPU column is what the process used.
3. Scaling: synthetic robots of 100, 1,000 and 10,000 components (an arm-like
   link/joint chain with compositions, sensors and controllers): reading the
   self-model from RDF/XML, and matching serve_drink against it.
   Growth should be linear (time per component roughly constant).
"""
from __future__ import annotations

import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent

from recompile.compiler.diagnostics import Reporter  # noqa: E402
from recompile.session import Options, Session  # noqa: E402
from recompile.compiler.srdl import load_self_model  # noqa: E402
from recompile.matching import match_knowledge  # noqa: E402
from recompile.compiler.srdl.match import match  # noqa: E402
from recompile.compiler.srdl.requirements import collect  # noqa: E402
from timing import median_ms  # noqa: E402  (benchmarks/timing.py)

CORPUS = Path(os.environ.get("RECOMPILE_CORPUS", ROOT.parent / "shared" / "corpus"))
SERVE = CORPUS / "knowrob/knowrob_actions/owl/serve_drink.owl"
PR2 = CORPUS / "knowrob/mod_srdl/owl/PR2.owl.in"
QUICK = "--quick" in sys.argv


def serve_session(robot: str | None = str(PR2)) -> Session:
    s = Session(Options.of(str(SERVE), search_path=[str(CORPUS)], robot=robot), Reporter())
    from recompile.compiler.extract import extract_recipe

    s.__dict__["recipe"] = extract_recipe(s.ontology, s.reporter)
    return s


def matching_table() -> list[str]:
    s = serve_session()
    robot = s.robot
    knowledge = match_knowledge(s, robot)
    recipe = s.recipe
    m = match(collect(recipe, knowledge), robot, knowledge)
    n = 50 if QUICK else 300
    t_match = median_ms(lambda: match(collect(recipe, knowledge), robot, knowledge), n)
    t_merge = median_ms(lambda: match_knowledge(s, robot), 10 if QUICK else 30)
    return ["| serve_drink on PR2.owl.in (models loaded) | median | target |", "|---|---:|---:|",
            f"| requirement tree + match ({len(m.results)} needs, {'feasible' if m.feasible else 'infeasible'}) "
            f"| {t_match:.2f} ms | < 10 ms |",
            f"| merging the recipe's knowledge into the robot's (files cached) | {t_merge:.1f} ms | - |"]


def process_table() -> list[str]:
    import resource

    rows = ["| whole process (fresh python) | wall, best of 3 | CPU (user+sys), best of 3 | target |",
            "|---|---:|---:|---:|"]
    for label, extra in (("`recompile serve_drink.owl -I corpus --robot PR2.owl.in`", []),
                         ("... `--emit requirements`", ["--emit", "requirements"])):
        best, cpu, status = None, None, None
        for _ in range(3):
            before = resource.getrusage(resource.RUSAGE_CHILDREN)
            t = time.perf_counter()
            proc = subprocess.run([sys.executable, "-m", "recompile.cli", str(SERVE), "-I", str(CORPUS),
                                   "--robot", str(PR2), *extra], cwd=ROOT, capture_output=True)
            wall = time.perf_counter() - t
            after = resource.getrusage(resource.RUSAGE_CHILDREN)
            used = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
            best = wall if best is None else min(best, wall)
            cpu = used if cpu is None else min(cpu, used)
            status = proc.returncode
        rows.append(f"| {label} (exit {status}) | {best:.2f} s | {cpu:.2f} s | < 1 s wall |")
    return rows


def synthetic_rdfxml(n: int) -> str:
    """A robot of about `n` components: a base, then arms of 20 links/joints
    (compositions with controllers and a camera each) until n is reached."""
    C = "http://knowrob.org/kb/srdl2-comp.owl#"
    R = "http://example.org/synthetic.owl#"
    out = ['<?xml version="1.0"?>', '<rdf:RDF xmlns:rdf="http://www.w3.org/1999/02/22-rdf-syntax-ns#" '
           f'xmlns:comp="{C}" xmlns:knowrob="http://knowrob.org/kb/knowrob.owl#">']

    def ind(name, types, props=()):
        out.append(f'<rdf:Description rdf:about="{R}{name}">' + "".join(f'<rdf:type rdf:resource="{t}"/>' for t in types)
                   + "".join(f'<comp:{p} rdf:resource="{R}{o}"/>' for p, o in props) + "</rdf:Description>")

    ind("robot", ["http://knowrob.org/kb/knowrob.owl#Robot"], [("succeedingLink", "base_link"),
                                                                ("subComponent", "base")])
    ind("base", [C + "ComponentComposition", C + "WheeledBase"], [("baseLinkOfComposition", "base_link"),
                                                                  ("endLinkOfComposition", "base_link")])
    count, arm = 2, 0
    while count < n:
        prev, first = "base_link", None
        for i in range(10):
            j, link = f"a{arm}_j{i}", f"a{arm}_l{i}"
            out.append(f'<rdf:Description rdf:about="{R}{prev}"><comp:succeedingJoint rdf:resource="{R}{j}"/>'
                       "</rdf:Description>")
            ind(j, [C + "RevoluteUrdfJoint"], [("succeedingLink", link)])
            ind(link, [C + "UrdfLink"] + ([C + "Camera"] if i == 9 else []))
            first = first or link
            prev = link
            count += 2
        ind(f"arm{arm}", [C + "ComponentComposition", C + "ArmComponent"],
            [("baseLinkOfComposition", first), ("endLinkOfComposition", prev)])
        ind(f"ctl{arm}", [C + "ArmMotionController"])
        out.append(f'<rdf:Description rdf:about="{R}robot"><comp:subComponent rdf:resource="{R}arm{arm}"/>'
                   f'<comp:subComponent rdf:resource="{R}ctl{arm}"/></rdf:Description>')
        count += 2
        arm += 1
    ind("base_link", [C + "UrdfLink"])
    out.append("</rdf:RDF>")
    return "\n".join(out) + "\n"


def scaling_table() -> list[str]:
    s = serve_session(robot=None)
    recipe = s.recipe
    rows = ["| synthetic robot | components | read self-model | per component | match serve_drink | per component |",
            "|---|---:|---:|---:|---:|---:|"]
    sizes = (100, 1000) if QUICK else (100, 1000, 10000)
    with tempfile.TemporaryDirectory() as tmp:
        for n in sizes:
            path = Path(tmp) / f"robot{n}.owl"
            path.write_text(synthetic_rdfxml(n), encoding="utf-8")
            t = time.perf_counter()
            robot = load_self_model(str(path), [], Reporter())
            t_load = time.perf_counter() - t
            from recompile.compiler.srdl.sources import gather

            knowledge = robot.knowledge.merged(gather([s.ontology], [str(CORPUS)], Reporter(), near=str(SERVE)))
            tree = collect(recipe, knowledge)
            reps = 5 if n >= 10000 else 20
            t_match = median_ms(lambda: match(tree, robot, knowledge), reps)
            k = len(robot.components)
            rows.append(f"| {n:,} | {k:,} | {t_load * 1000:.0f} ms | {t_load / k * 1e6:.0f} us | "
                        f"{t_match:.1f} ms | {t_match / k * 1000:.2f} us |")
    return rows


def main() -> int:
    if not CORPUS.is_dir():
        print(f"corpus not found at {CORPUS}", file=sys.stderr)
        return 1
    for table in (matching_table(), process_table(), scaling_table()):
        print("\n".join(table))
        print()
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
