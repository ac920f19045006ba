"""Every output of the compiler, recorded and compared: the check that a
restructuring changes no byte a user sees.

    python3 tests/outputs.py record DIR      # before the change
    python3 tests/outputs.py compare DIR     # after it: lists every case that differs

A case is one `recompile ...` command run in-process; what is recorded is its
exit status, its standard output and its diagnostics. The cases: every emit
format of the bundled recipe, the bundled robots, world and vocabularies;
the corpus's recipes, robots, maps and models (when ../shared/corpus or
$RECOMPILE_CORPUS is there); and a generated set of recipes (a fixed seed:
random partial orders, sub-recipes, cycles, unknown steps), each in every
recipe format. The checkout's folder and the generated files' are replaced
by placeholders, so a record compares from any checkout.
"""
from __future__ import annotations

import argparse
import json
import os
import random
import re
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "tests"))

from support import CORPUS, corpus_search_path, run_cli  # noqa: E402

RECIPE_FORMATS = ("tree", "xml", "cpl", "json", "dot", "turtle", "manchester", "rdfxml")
GRAPH_FORMATS = ("turtle", "manchester", "rdfxml")
SEED = 22
GENERATED = 24

STEP_CLASSES = ("Reaching", "OpeningAGripper", "ClosingAGripper", "Translation-LocationChange",
                "PickingUpAnObject", "PuttingSomethingSomewhere", "LookingAtLocation", "Thinking")

HEAD = """Prefix: : <http://example.org/generated#>
Prefix: knowrob: <http://knowrob.org/kb/knowrob.owl#>
Prefix: owl: <http://www.w3.org/2002/07/owl#>
Prefix: rdfs: <http://www.w3.org/2000/01/rdf-schema#>

Ontology: <http://example.org/generated>
    Import: <http://knowrob.org/kb/knowrob.owl>

Individual: :thing1
    Types: knowrob:DrinkingBottle

Individual: :place1
    Types: knowrob:Point3D
    Facts: knowrob:inReachOf :thing1
"""


def generated_recipe(rng: random.Random, n: int) -> str:
    """A recipe of random steps and a random strict order over them (now and then a
    cycle or a sub-recipe): the compiler's every path, from one seed."""
    count = rng.randint(2, 8)
    steps = [f"Step{i}" for i in range(count)]
    rng.shuffle(steps)  # names sort unlike the order
    text = [HEAD]
    for s in steps:
        cls = rng.choice(STEP_CLASSES)
        params = ""
        if rng.random() < 0.5:
            params = ",\n        knowrob:objectActedOn value :thing1"
        if rng.random() < 0.3:
            params += ",\n        knowrob:toLocation value :place1"
        text.append(f"Class: :{s}\n    SubClassOf:\n        knowrob:{cls}{params}\n")
    pairs = [(a, b) for i, a in enumerate(steps) for b in steps[i + 1:] if rng.random() < 0.35]
    if rng.random() < 0.15 and pairs:
        a, b = pairs[0]
        pairs.append((b, a))  # a cycle: the error path
    sub = ""
    if rng.random() < 0.3 and count > 2:
        sub = steps[0]
        text.append(f"Class: :{sub}Inner\n    SubClassOf:\n        knowrob:Reaching\n")
        text.append(f"Class: :{sub}\n    SubClassOf:\n        knowrob:subAction some :{sub}Inner\n")
    body = [f"        knowrob:subAction some :{s}" for s in steps]
    body += [f"        knowrob:orderingConstraints value :Order{i}" for i in range(len(pairs))]
    text.append(f"Class: :Generated{n}\n    SubClassOf:\n        knowrob:Action,\n" + ",\n".join(body) + "\n")
    for i, (a, b) in enumerate(pairs):
        text.append(f"Individual: :Order{i}\n    Types: knowrob:PartialOrdering-Strict\n"
                    f"    Facts: knowrob:occursBeforeInOrdering :{a},\n"
                    f"           knowrob:occursAfterInOrdering :{b}\n")
    return "\n".join(text)


def cases(scratch: Path) -> list[list[str]]:
    """The command lines, in a fixed order."""
    recipe = str(ROOT / "recipes" / "serve_a_drink.owl")
    robots = ROOT / "runtime" / "robots"
    out = [[recipe, "--emit", f] for f in RECIPE_FORMATS]
    out += [[recipe, "-v"], [recipe, "--emit", "tree", "-v"], [recipe, "--run", "--dry-run"]]
    for robot in sorted(robots.glob("*.owl")) + sorted(robots.glob("*.urdf")):
        out += [[str(robot), "--emit", "robot"], [str(robot), "--emit", "robot", "--format", "json"],
                [recipe, "--robot", str(robot), "--emit", "requirements"],
                [recipe, "--robot", str(robot), "--emit", "requirements", "--format", "json"]]
    for graph in sorted((ROOT / "ontology").glob("*.omn")) + sorted((ROOT / "runtime" / "worlds").glob("*.owl")):
        out += [[str(graph), "--emit", f] for f in GRAPH_FORMATS]
    for model in sorted((ROOT / "recipes" / "models").glob("*.owl")) + sorted((ROOT / "recipes" / "corpus").glob("*.owl")):
        out += [[str(model), "--emit", "model"], [str(model), "--emit", "model", "--format", "json"],
                [str(model), "--emit", "turtle"]]
    if CORPUS.is_dir():
        search = corpus_search_path(CORPUS)
        for rel in ("knowrob/knowrob_actions/owl/serve_drink.owl", "roboearth/re_ontology/owl/serve_drink.owl",
                    "knowrob@a1773154/knowrob_actions/owl/pancake-making.owl",
                    "roboearth/re_ontology/owl/set_a_table.owl", "roboearth/re_ontology/owl/joystick_drive.owl",
                    "knowrob/mod_srdl/owl/TableSetting.owl.in", "roboearth/re_ontology/owl/serve_drink_new.owl",
                    "knowrob/mod_srdl/owl/ChocolateCakeBaking.owl.in"):
            out += [[str(CORPUS / rel), *search, "--emit", f, "-v"] for f in RECIPE_FORMATS]
        for rel in ("knowrob/mod_srdl/owl/PR2.owl.in", "knowrob@a1773154/knowrob_srdl/owl/PR2.owl",
                    "knowrob@a1773154/knowrob_srdl/owl/amigo.owl", "roboearth/re_ontology/owl/amigo.owl"):
            out += [[str(CORPUS / rel), "-I", str(CORPUS), "--emit", "robot"],
                    [recipe, "-I", str(CORPUS), "--robot", str(CORPUS / rel), "--emit", "requirements"]]
        for rel in ("roboearth/re_ontology/owl/cabinet_model.owl", "roboearth/re_ontology/owl/object_model.owl"):
            out += [[str(CORPUS / rel), "-I", str(CORPUS), "--emit", "model", "--format", "json"]]
    rng = random.Random(SEED)
    for n in range(GENERATED):
        path = scratch / f"generated{n}.omn"
        path.write_text(generated_recipe(rng, n), encoding="utf-8")
        out += [[str(path), "--emit", f] for f in RECIPE_FORMATS]
    return out


WALL = re.compile(r"[\d.]+ s wall \(real-time factor [\d.]+\)")  # the one line that depends on the machine


def _portable(text: str, scratch: Path) -> str:
    """The text with the scratch folder and the checkout named by placeholders: a
    record compares from any checkout (a worktree, a fresh clone)."""
    text = text.replace(str(scratch), "$GEN").replace(str(CORPUS), "$CORPUS")
    # Diagnostics name a file relative to the working folder when it lies below it.
    return text.replace(os.path.relpath(CORPUS), "$CORPUS").replace(str(ROOT), "$ROOT")


def outputs(scratch: Path) -> dict[str, dict]:
    recorded = {}
    for argv in cases(scratch):
        key = " ".join(_portable(a, scratch) for a in argv)
        res = run_cli(*argv)
        recorded[key] = {"status": res.status, "out": WALL.sub("WALL", _portable(res.out, scratch)),
                         "err": _portable(res.err, scratch)}
    return recorded


def main() -> int:
    parser = argparse.ArgumentParser(description="record or compare every output of the compiler")
    parser.add_argument("action", choices=("record", "compare"))
    parser.add_argument("folder")
    args = parser.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        got = outputs(Path(tmp))
    record = Path(args.folder) / "outputs.json"
    if args.action == "record":
        record.parent.mkdir(parents=True, exist_ok=True)
        record.write_text(json.dumps(got, indent=1, sort_keys=True), encoding="utf-8")
        print(f"recorded {len(got)} cases in {record}")
        return 0
    want = json.loads(record.read_text(encoding="utf-8"))
    differ = [k for k in sorted(set(want) | set(got)) if want.get(k) != got.get(k)]
    for key in differ:
        print(f"differs: {key}")
        for part in ("status", "out", "err"):
            if (want.get(key) or {}).get(part) != (got.get(key) or {}).get(part):
                print(f"  in its {part}")
    print(f"{len(got)} cases, {len(differ)} differ")
    return 1 if differ else 0


if __name__ == "__main__":
    sys.exit(main())
