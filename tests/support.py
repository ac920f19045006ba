"""Helpers shared by the tests (pytest puts this folder on sys.path):
IR builders (`step`, `recipe`, `des`, `serve_a_drink`), the in-process CLI
(`run_cli`), the corpus, golden files and random partial orders; an
articulated cabinet model and a room placing it (Turtle), and one width in
many units, for object models and units."""
from __future__ import annotations

import contextlib
import io
import os
from dataclasses import dataclass
from pathlib import Path

import pytest
from hypothesis import strategies as st

from recompile.compiler.backend import RUNNING, PrimitiveRequest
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


# The corpus's paper era (SOURCES.md's first table: RoboEarth and KnowRob, 2013-2014, all RDF/XML);
# knowrob2/ and soma/ beside it are today's KnowRob, read by their own tests.
PAPER_ERA = ("knowrob", "knowrob@a1773154", "roboearth")


def paper_era_files(corpus: Path) -> list[Path]:
    """The 43 RDF/XML files of the paper era, sorted."""
    return sorted(p for era in PAPER_ERA for p in (corpus / era).rglob("*")
                  if p.is_file() and p.name.endswith((".owl", ".owl.in")))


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



def _matrix_ttl(name: str, relative_to: str, xyz: tuple[str, str, str], rotation=((1, 0, 0), (0, 1, 0), (0, 0, 1)),
                unit: str = "unit:M") -> str:
    """A knowrob RotationMatrix3D in Turtle; its translation typed `unit`."""
    entries = []
    for i in range(3):
        entries += [f"knowrob:m{i}{j} {float(rotation[i][j])!r}" for j in range(3)]
        entries.append(f'knowrob:m{i}3 "{xyz[i]}"^^{unit}')
    entries += [f"knowrob:m3{j} {float(j == 3)!r}" for j in range(4)]
    return f"re:{name} a knowrob:RotationMatrix3D ; knowrob:relativeTo re:{relative_to} ;\n    " + \
        " ;\n    ".join(entries) + " .\n"


def hinged_cabinet_ttl(width: str = '"0.79"^^unit:M', *, handle_relative_to: str = "Door", extra: str = "") -> str:
    """An object model of a cabinet in Turtle, as the experiment's robot would write
    it: the cabinet class has a door (with a handle) and a HingedJoint part,
    hinged to the door and rigidly connected to the cabinet; the door and the
    joint are posed relative to the cabinet, the handle relative to the door.
    Door at (0.2, -0.2, 0.5), joint at (0.2, -0.4, 0.5) (both unrotated),
    handle at (0, -0.15, 0.1) from the door; joint limits 0..90 degrees, turn
    radius 40 cm."""
    return f"""@prefix re: <http://www.roboearth.org/kb/roboearth.owl#> .
@prefix knowrob: <http://knowrob.org/kb/knowrob.owl#> .
@prefix owl: <http://www.w3.org/2002/07/owl#> .
@prefix rdfs: <http://www.w3.org/2000/01/rdf-schema#> .
@prefix xsd: <http://www.w3.org/2001/XMLSchema#> .
@prefix unit: <http://qudt.org/vocab/unit/> .

re:ObjModelTestCabinet a re:RoboEarthObjRecModelPlanar ;
    re:roboearthObjID "cabinet.testcabinet" ;
    re:providesModelFor re:TestCabinet ;
    re:createdByAlgorithm re:ArticulationLearning ;
    re:creationDateTime "2026-12-16T20:00:00+00:00"^^xsd:dateTime ;
    re:linkToRecognitionModel "http://example.org/cabinet.model" .

re:TestCabinet a owl:Class ; rdfs:subClassOf knowrob:Cabinet-PieceOfFurniture ,
    [ a owl:Restriction ; owl:onProperty knowrob:properPhysicalParts ; owl:someValuesFrom re:Door ] ,
    [ a owl:Restriction ; owl:onProperty knowrob:properPhysicalParts ; owl:hasValue re:Hinge ] ,
    [ a owl:Restriction ; owl:onProperty knowrob:widthOfObject ; owl:hasValue {width} ] .
re:Door a owl:Class ; rdfs:subClassOf knowrob:Door ,
    [ a owl:Restriction ; owl:onProperty knowrob:properPhysicalParts ; owl:someValuesFrom re:Handle ] ,
    [ a owl:Restriction ; owl:onProperty knowrob:orientation ; owl:hasValue re:DoorPose ] .
re:Handle a owl:Class ; rdfs:subClassOf knowrob:Handle ,
    [ a owl:Restriction ; owl:onProperty knowrob:orientation ; owl:hasValue re:HandlePose ] .
re:Hinge a knowrob:HingedJoint ;
    knowrob:hingedTo re:Door ; knowrob:connectedTo-Rigidly re:TestCabinet , re:Door ;
    knowrob:turnRadius "40"^^unit:CentiM ;
    knowrob:minJointValue "0"^^unit:DEG ; knowrob:maxJointValue "90"^^unit:DEG ;
    knowrob:orientation re:HingePose .
{_matrix_ttl("DoorPose", "TestCabinet", ("0.2", "-0.2", "0.5"))}
{_matrix_ttl("HandlePose", handle_relative_to, ("0", "-15", "10"), unit="unit:CentiM")}
{_matrix_ttl("HingePose", "TestCabinet", ("0.2", "-0.4", "0.5"))}
{extra}"""


def room_with_cabinet_ttl(cls: str = "TestCabinet", yaw_quarter_turns: int = 1, at=("2", "1", "0")) -> str:
    """A semantic map in Turtle with one cabinet of class `cls`, perceived
    rotated `yaw_quarter_turns` x 90 degrees about z and translated `at`."""
    c, s = [(1, 0), (0, 1), (-1, 0), (0, -1)][yaw_quarter_turns % 4]
    rotation = ((c, -s, 0), (s, c, 0), (0, 0, 1))
    matrix = _matrix_ttl("CabinetPose", "Room", at, rotation).replace("knowrob:relativeTo re:Room ; ", "")
    return f"""@prefix re: <http://www.roboearth.org/kb/roboearth.owl#> .
@prefix knowrob: <http://knowrob.org/kb/knowrob.owl#> .
@prefix unit: <http://qudt.org/vocab/unit/> .
@prefix map: <http://example.org/room.owl#> .

map:cabinet1 a re:{cls} ; knowrob:depthOfObject 0.39 ; knowrob:widthOfObject 0.79 ; knowrob:heightOfObject 1.49 .
map:perception1 a knowrob:SemanticMapPerception ; knowrob:objectActedOn map:cabinet1 ;
    knowrob:eventOccursAt re:CabinetPose .
{matrix}"""


QUDT1 = "http://qudt.org/schema/qudt#"  # the corpus's `&qudt;Meter`
QUDT1_UNIT = "http://qudt.org/vocab/unit#"
QUDT2 = "http://qudt.org/vocab/unit/"
XSD = "http://www.w3.org/2001/XMLSchema#"

# One cabinet width, 0.79 m, as an author may write it.
CABINET_WIDTHS = [("0.79", QUDT1 + "Meter"), ("79", QUDT1_UNIT + "Centimeter"), ("790", QUDT1_UNIT + "Millimeter"),
                  ("0.79", QUDT2 + "M"), ("79", QUDT2 + "CentiM"), ("790", QUDT2 + "MilliM"),
                  (repr(0.79 / 0.3048), QUDT2 + "FT"), (repr(0.79 / 0.0254), QUDT2 + "IN"),
                  (repr(0.79 / 0.3048), QUDT1_UNIT + "Foot"), (repr(0.79 / 0.0254), QUDT1_UNIT + "Inch"),
                  ("0.79", XSD + "float"), ("0.79", XSD + "double"), ("0.79", XSD + "decimal")]
# A length in a unit nobody knows.
UNKNOWN_UNIT = "<http://example.org/units#Furlong>"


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


# Primitives performed on a simulation backend, as run.py does (tests/runtime).
SIM_K = "http://knowrob.org/kb/knowrob.owl#"
SIM_MAP = "http://www.roboearth.org/kb/map_hospital_room.owl#"
SIM_R = "http://example.org/recipe#"


def loc(relation=None, target=None, name="pose"):
    facts = ((SIM_K + relation, SIM_MAP + target),) if relation else ()
    return {"toLocation": (Designator(SIM_K + "toLocation", "individual", SIM_R + name, facts=facts),)}


def thing(iri, role="objectActedOn", kind="individual"):
    return {role: (Designator(SIM_K + role, kind, iri),)}


def perform(backend, name, designators, limit=90.0):
    """Start a primitive and advance the simulation until it ends, as run.py does."""
    activity = backend.start(PrimitiveRequest(name, name, designators))
    end = backend.time + limit
    while activity.poll() == RUNNING and backend.time < end:
        backend.advance()
    return activity


def reach_failures(ik, heights: int, top_down=lambda r, z: True) -> list[tuple]:
    """(target, approach, reason) of every IK failure on the edges of the reach region
    `ik.spec` advertises (which placement relies on): at `heights` heights, both edges of
    the annulus (the hardest), two bearings; a horizontal approach everywhere and a
    top-down one below the shoulder where `top_down(r, z)` allows it."""
    import math

    import numpy as np

    from recompile.runtime.motion.ik import tool_rotation
    from recompile.runtime.motion.placement import horizontal_reach

    spec = ik.spec
    sx, _, sz = spec.shoulder_offset
    failures = []
    for z in np.linspace(spec.reach_z[0], spec.reach_z[1], heights):
        for r in horizontal_reach(spec, z):
            for ang in (-0.35, 0.35):
                target = (sx + r * math.cos(ang), r * math.sin(ang), float(z))
                approaches = [(math.cos(ang), math.sin(ang), 0.0)]
                if z <= sz and top_down(r, z):
                    approaches.append((0.0, 0.0, -1.0))
                for approach in approaches:
                    res = ik.solve((0, 0, 0), target, tool_rotation(approach))
                    if not res.converged:
                        failures.append((target, approach, res.reason))
    return failures
