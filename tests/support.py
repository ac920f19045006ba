"""Helpers shared by the tests (pytest puts this folder on sys.path):
IR builders (`step`, `recipe`, `des`, `serve_a_drink`), the in-process CLI
(`run_cli`), the corpus, golden files and random partial orders."""
from __future__ import annotations

import contextlib
import io
import os
from dataclasses import dataclass
from pathlib import Path

import pytest
from hypothesis import strategies as st

from recompile.compiler.diagnostics import Reporter
from recompile.compiler.emit.bt import tree_of
from recompile.compiler.frontend.imports import ImportCache
from recompile.compiler.ir import Designator, Ordering, Recipe, Step
from recompile.compiler.plan import plan_recipe
from recompile.compiler.primitives import Registry
from recompile.runtime.dryrun import DryRunBackend
from recompile.runtime.run import run_tree

ROOT = Path(__file__).resolve().parent.parent
CORPUS = Path(os.environ.get("RECOMPILE_CORPUS", ROOT.parent / "shared" / "corpus"))

# Every recipe file of the corpus (ChocolateCakeBaking does not compile with the full knowrob.owl).
CORPUS_RECIPES = ("knowrob/knowrob_actions/owl/serve_drink.owl", "roboearth/re_ontology/owl/serve_drink.owl",
                  "knowrob@a1773154/knowrob_actions/owl/pancake-making.owl",
                  "roboearth/re_ontology/owl/set_a_table.owl", "roboearth/re_ontology/owl/joystick_drive.owl",
                  "knowrob/mod_srdl/owl/ChocolateCakeBaking.owl.in", "knowrob/mod_srdl/owl/TableSetting.owl.in",
                  "roboearth/re_ontology/owl/serve_drink_new.owl")


def corpus_search_path(corpus: Path) -> list[str]:
    """The `-I` options the corpus recipes need."""
    return ["-I", str(corpus / "knowrob@a1773154"), "-I", str(corpus / "roboearth")]


def corpus_or_skip() -> Path:
    if not CORPUS.is_dir():
        pytest.skip(f"RoboEarth/KnowRob corpus not found at {CORPUS}")
    return CORPUS


@dataclass
class Result:
    status: int
    out: str
    err: str


# One import cache for the whole test session: the corpus's vocabularies are
# parsed once, not once per command (the cache checks each file's size and mtime).
_IMPORT_CACHE = ImportCache()


def run_cli(*argv: str, stdout_bytes: bool = False) -> Result:
    """Run `recompile ARGV...` in-process; returns exit status and both streams."""
    from recompile.cli import main

    out, err = io.StringIO(), io.StringIO()
    buf = io.BytesIO()
    out.buffer = buf  # type: ignore[attr-defined]  # for binary emitters
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        try:
            status = main(list(argv), cache=_IMPORT_CACHE)
        except SystemExit as exc:  # usage errors
            status = int(exc.code or 0)
    text = out.getvalue()
    if buf.getvalue():
        text += buf.getvalue().decode("utf-8", errors="replace")
    return Result(status, text, err.getvalue())



K = "http://knowrob.org/kb/knowrob.owl#"
R = "http://www.roboearth.org/kb/roboearth.owl#"
T = "http://example.org/test.owl#"

# Action classes with their ancestor chains (nearest first), as extraction gives them.
CLASSES = {
    "move": (R + "Translation-LocationChange", K + "Translation-LocationChange", K + "Translocation"),
    "reach": (R + "Reaching", K + "Reaching", K + "VoluntaryBodyMovement"),
    "open_gripper": (R + "OpeningAGripper", K + "OpeningAGripper", K + "OpeningSomething"),
    "close_gripper": (R + "ClosingAGripper", K + "ClosingAGripper", K + "ClosingSomething"),
    "open": (K + "OpeningSomething", K + "ActionOnObject"),
    "wait": (K + "Waiting", K + "Action"),
    "bake": (K + "Baking", K + "PreparingFoodOrDrink"),
    "serve": (R + "ServingFoodOrDrink", K + "ServingFoodOrDrink", K + "Action"),
    "unknown": (T + "Juggling", K + "Action"),
}


def des(role: str, value: str, kind: str = "individual", types=(), facts=()) -> Designator:
    if kind != "literal" and "#" not in value:
        value = T + value
    return Designator(K + role, kind, value, "value" if kind == "literal" else "some", tuple(types), tuple(facts))


def step(name: str, cls: str = "wait", params=(), recipe: Recipe | None = None, hints=()) -> Step:
    anc = CLASSES[cls]
    return Step(T + name, name, None, anc[:1], anc, tuple(params), (), tuple(hints), recipe)


def recipe(name: str, steps, order=(), params=(), cls: str = "serve") -> Recipe:
    steps = tuple(sorted(steps, key=lambda s: s.iri))
    orderings = tuple(sorted((Ordering(T + a, T + b, T + f"{name}Order{i}") for i, (a, b) in enumerate(order)),
                             key=lambda o: (o.before, o.after, o.constraint)))
    anc = CLASSES[cls]
    return Recipe(T + name, name, None, anc[:1], anc, steps, orderings, (), tuple(params))


def chain(*names):
    return list(zip(names, names[1:]))


def serve_a_drink() -> Recipe:
    """The paper's ServeADrink (knowrob_actions/owl/serve_drink.owl), by hand."""
    right = des("deviceUsed", "robotRightGripper", types=(K + "HolderGripper",))
    grasp = recipe("GraspBottle", [
        step("ReachToApproachPose", "reach", [des("toLocation", "handPose-approachObject")]),
        step("OpenGripperForGrasping", "open_gripper", [right]),
        step("ReachForObjectPose", "reach", [des("toLocation", "handPose-graspObject")]),
        step("CloseGripperForGrasping", "close_gripper", [right]),
        step("LiftObjectToApproachPose", "reach", [des("toLocation", "handPose-approachObject")]),
        step("ReachToParkingPose", "reach", [des("toLocation", "parkingpose")]),
    ], chain("ReachToApproachPose", "OpenGripperForGrasping", "ReachForObjectPose", "CloseGripperForGrasping",
             "LiftObjectToApproachPose", "ReachToParkingPose"),
        params=[des("objectActedOn", K + "DrinkingBottle", kind="class")])
    return recipe("ServeADrink", [
        step("MoveBaseToGraspPose", "move", [des("toLocation", "robotPose-grasping1",
                                                 facts=((K + "inReachOf", T + "bottle1"),))]),
        step("GraspBottle", "serve", recipe=grasp),
        step("MoveBaseToHandoverPose", "move", [des("toLocation", "robotPose-handover1",
                                                    facts=((K + "inReachOf", T + "bed1"),))]),
        step("HandoverObject", "reach", [des("toLocation", "handPose-handover1",
                                             facts=((K + "aboveOf", T + "bed1"),))]),
        step("OpenGripperForHandover", "open_gripper", [right]),
    ], chain("MoveBaseToGraspPose", "GraspBottle", "MoveBaseToHandoverPose", "HandoverObject",
             "OpenGripperForHandover"))


def run(tree, **backend_args) -> tuple[int, DryRunBackend, str]:
    """Run a compiled tree on a fresh dry-run backend: (status, backend, output)."""
    import io

    backend = DryRunBackend(**backend_args)
    out = io.StringIO()
    status = run_tree(tree, backend, Reporter(), out=out)
    return status, backend, out.getvalue()


def plan_(r: Recipe, registry: Registry | None = None):
    """The Plan of `r` and the reporter that heard about it."""
    reporter = Reporter()
    return plan_recipe(r, reporter, registry), reporter


def compile_(r: Recipe, registry: Registry | None = None):
    """The py_trees tree of `r` (from its Plan) and the reporter."""
    plan, reporter = plan_(r, registry)
    return tree_of(plan), reporter


def codes(reporter: Reporter) -> list[str]:
    return [d.code for d in reporter.diagnostics]


# Step kinds with their resources: none, base, arm, right/left gripper, any gripper.
KINDS = [("wait", []), ("move", [des("toLocation", "x")]), ("reach", [des("toLocation", "y")]),
         ("open_gripper", [des("deviceUsed", "rightGripper")]), ("open_gripper", [des("deviceUsed", "leftGripper")]),
         ("open_gripper", [])]


@st.composite
def partial_orders(draw, resources: bool):
    n = draw(st.integers(2, 7))
    names = draw(st.permutations([f"s{i}" for i in range(n)]))  # names sort unlike the order
    pairs = [(i, j) for i in range(n) for j in range(i + 1, n)]
    edges = [p for p in pairs if draw(st.booleans()) and draw(st.booleans())]
    kinds = [draw(st.sampled_from(KINDS)) if resources else KINDS[0] for _ in range(n)]
    steps = [step(names[i], k, params) for i, (k, params) in enumerate(kinds)]
    order = [(names[a], names[b]) for a, b in edges]
    durations = {names[i]: draw(st.integers(1, 4)) for i in range(n)}
    return recipe("Random", steps, order), durations



ROOT = Path(__file__).resolve().parent.parent
GOLDEN = ROOT / "tests" / "emit" / "golden"
BUNDLED = ROOT / "recipes" / "serve_a_drink.owl"


def check_golden(name: str, text: str) -> None:
    """Compare with tests/emit/golden/NAME; RECOMPILE_UPDATE_GOLDEN=1 rewrites it."""
    import os

    path = GOLDEN / name
    if os.environ.get("RECOMPILE_UPDATE_GOLDEN"):
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(text, encoding="utf-8")
    assert path.exists(), f"missing golden file {path} (run with RECOMPILE_UPDATE_GOLDEN=1)"
    assert text == path.read_text(encoding="utf-8"), f"{name} differs from the golden file"


def bundled_output(cli, fmt: str) -> str:
    res = cli(str(BUNDLED), "--emit", fmt)
    assert res.status == 0, res.err
    return res.out



def bundled_variant(folder: Path, old: str, new: str, name: str = "variant.owl",
                    source: Path = BUNDLED) -> Path:
    """A copy of a bundled file (the serve-a-drink recipe) in `folder` with `old` replaced by `new` once."""
    text = source.read_text(encoding="utf-8")
    assert old in text, f"{old!r} is not in {source}"
    path = folder / name
    path.write_text(text.replace(old, new, 1), encoding="utf-8")
    return path


# The bundled recipe's grasp step, whose device and object the physical-sanity tests change.
CLOSE_GRIPPER = """Class: :CloseGripperForGrasping
    SubClassOf:
        knowrob:ClosingAGripper,
        knowrob:deviceUsed value :robotRightGripper,
        knowrob:objectActedOn value map:bottle1"""


def ran(result: Result) -> bool:
    """Did a `--run` start the robot (a progress line, or the summary)?"""
    return " started" in result.out or "success:" in result.out or "failure:" in result.out
