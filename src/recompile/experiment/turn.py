"""One robot's turn in the experiment, as the paper tells it.

The robot finds the map of its room by room number (the semantic
environment map among the entries that describe the room: kb/maps.py)
and the recipe by its label in the knowledge base, and downloads both;
matches the recipe against its self-model (what it lacks, and what the store
would supply); downloads
that and matches again; compiles and runs the recipe in its room; and, when
it opened a door whose joint it did not know, fits the joint to the handle's
recorded positions and uploads it, relative to the cabinet, as a new version
of the cabinet's object model. Every phase goes through the public pieces a
user has: the store (kb), a Session (matching, downloads), the
runner (the simulation).
"""
from __future__ import annotations

import hashlib
import math
import time
from dataclasses import dataclass, field
from pathlib import Path

from rdflib import Graph
from rdflib.compare import isomorphic

from ..compiler.diagnostics import Abort, Reporter
from ..compiler.emit.articulation import articulation_ttl, learned_hinge, remove_hinge
from ..compiler.emit.rdf import write_turtle
from ..compiler.frontend import load
from ..compiler.ir import local_name
from ..kb import open_kb
from ..kb.find import Criteria, find
from ..kb.maps import choose_map
from ..kb.prepare import UploadOptions, prepare
from ..output import write_entry
from ..runner import COMPLIANT, run_session
from ..session import Options, Session
from .scenario import CABINET, RECIPE, RECIPE_LABEL, Robot


class ExperimentError(Exception):
    """Something the scenario needs is not there (the message says what)."""


@dataclass(frozen=True)
class Learned:
    """What the robot learned while opening a door compliantly."""

    door: str
    kind: str  # the selected model: "rotational", "prismatic" or "rigid"
    positions: int
    radius: float | None
    opened_deg: float | None
    axis_error_deg: float | None  # against the simulator's joint, read after learning (the evaluation)
    centre_error_m: float | None
    uploaded: str | None  # "cabinet.ikeaexpedit2x4@2", or None
    residual_m: float | None = None  # the fit's root-mean-square distance of the positions to the circle


@dataclass
class Outcome:
    """A robot's turn, for the final table."""

    robot: Robot
    map_id: str = ""
    recipe_id: str = ""
    feasible_before: bool = False
    gaps_before: tuple[str, ...] = ()
    feasible_after: bool = False
    downloaded: tuple[str, ...] = ()
    door: str = ""  # how it opened the door
    bottle_on: str = ""  # what the bottle ends over: the bed when the drink is served
    steps: int = 0
    result: str = ""
    simulated: float = 0.0
    learned: Learned | None = None
    times: dict[str, float] = field(default_factory=dict)  # phase -> wall seconds

    @property
    def success(self) -> bool:
        """The run succeeded and the bottle was let go over the bed, within the patient's reach."""
        return self.result.startswith("success") and "bed" in self.bottle_on.lower()


class _StepLines:
    """The run's progress lines, indented into the log; counts the steps that succeeded."""

    def __init__(self, log):
        self.log, self.steps, self.last = log, 0, ""

    def write(self, text: str) -> None:
        for line in text.splitlines():
            if line.endswith("  success"):
                self.steps += 1
            self.last = line
            self.log(f"    {line}")

    def flush(self) -> None:
        pass


def _fetch(kb, identifier: str, folder: Path) -> Path:
    path = write_entry(str(folder), kb.get(identifier))
    if path is None:
        raise ExperimentError(f"{identifier} names a file that would leave {folder}: not downloaded")
    return Path(path)


def _map_of_room(kb, room: str, log, shared: frozenset[str]) -> str:
    """The semantic environment map among the entries `find --room ROOM`
    answers with (kb/maps.py: the same rule as `--download`), one
    of `shared` (the entries holding what was shared for the experiment)
    first; the others are named in the log with why they were passed over."""
    found = [f.id for f in find(kb, Criteria(room=room))]
    choice = choose_map(kb, found, prefer=shared, preferred_because="the one shared for the experiment")
    if choice.chosen is None:
        raise ExperimentError(f"the knowledge base has no semantic environment map of room {room}"
                              + (f" ({choice.note()})" if choice.passed_over else ""))
    log(f"  find --room {room}: {choice.chosen}")
    if choice.passed_over:
        log(f"    {choice.note()}")
    return choice.chosen


def _recipe(kb, log, shared: frozenset[str]) -> str:
    """The recipe `find --label` answers with: of several so labelled (a store
    of the whole corpus holds KnowRob's serve-a-drink recipes too), one of
    `shared` (the entries holding what was shared for the experiment), else
    the one whose current version is the scenario's file (by content hash),
    else the first by identifier; the others are named in the log."""
    found = sorted(f.id for f in find(kb, Criteria(label=RECIPE_LABEL)) if f.kind == "recipe")
    if not found:
        raise ExperimentError(f'the knowledge base has no recipe labelled "{RECIPE_LABEL}"')
    ours = hashlib.sha256(RECIPE.read_bytes()).hexdigest()
    theirs = [i for i in found if i in shared] or [i for i in found if kb.version(i).sha256 == ours]
    chosen = (theirs or found)[0]
    log(f'  find --label "{RECIPE_LABEL}": {chosen}')
    others = [i for i in found if i != chosen]
    if others:
        why = "is the one shared for the experiment" if theirs else "comes first by identifier"
        log(f"    passed over {', '.join(others)} (recipes of that label too; {chosen} {why})")
    return chosen


def take_turn(robot: Robot, kb_location: str, work: Path, log, *, record: str | None = None,
              kb_wait: float = 10.0, kb_timeout: float = 10.0, import_cache=None,
              shared: frozenset[str] = frozenset(), perturbation=None, learn: bool = False) -> Outcome:
    """Robot `robot` does the scenario in its room; `work` is its own folder
    (its downloads and what it learned); `log(line)` is told every phase;
    `record` a folder for a video of the run and a picture of its end;
    `shared` the entries holding the recipe and the maps shared for the
    experiment (seed()), taken before others that answer the same search;
    `perturbation` (runtime/perturbation.py) the small seeded errors its run has;
    `learn` makes a compliant robot learn the door's joint again even when the
    object model it downloaded holds one (it is replaced, not added to)."""
    out = Outcome(robot)
    clock = time.perf_counter()

    def phase(name: str, started: float) -> None:
        out.times[name] = out.times.get(name, 0.0) + time.perf_counter() - started

    t = time.perf_counter()
    with open_kb(kb_location, wait=kb_wait, timeout=kb_timeout) as kb:
        out.map_id = _map_of_room(kb, robot.room, log, shared)
        map_path = _fetch(kb, out.map_id, work / "kb")
        out.recipe_id = _recipe(kb, log, shared)
        recipe_path = _fetch(kb, out.recipe_id, work / "kb")
    phase("find", t)

    def session(**extra) -> Session:
        options = Options.of(str(recipe_path), robot=str(robot.self_model), world=str(map_path), kb=kb_location,
                             kb_wait=kb_wait, kb_timeout=kb_timeout, download_dir=str(work / "downloads"), **extra)
        return Session(options, Reporter(), import_cache=import_cache)

    t = time.perf_counter()
    before = session()
    try:
        before.feasibility
        out.feasible_before = True
        log("  match: feasible")
    except Abort:
        out.gaps_before = tuple(d.message for d in before.reporter.diagnostics if d.severity == "error")
        log("  match: infeasible")
        for gap in out.gaps_before:
            log(f"    {gap}")
        offered = sorted({s.id for supplies in before.downloads.elsewhere.values() for s in supplies})
        if offered:
            log(f"    the knowledge base would supply: {', '.join(offered)}")
    phase("match", t)

    t = time.perf_counter()
    pictures = {}
    if record:  # a video of the run, and a picture of the room at its end (the drink handed over)
        Path(record).mkdir(parents=True, exist_ok=True)
        stem = str(Path(record) / f"robot{robot.number}-room{robot.room}")
        pictures = {"record": stem + ".mp4", "snapshot": stem + ".png"}
    running = session(download=True, run=True, perturbation=perturbation, learn=learn, **pictures)
    try:
        running.feasibility
        out.feasible_after = True
    except Abort:
        out.feasible_after = False
    fetched = work / "downloads"  # ID@N folders, as `recompile kb get ID -o` writes them
    out.downloaded = tuple(sorted(p.name for p in fetched.iterdir() if p.name.split("@")[0] in running.downloads.downloaded)
                           if fetched.is_dir() else ())
    if out.downloaded:
        log(f"  downloaded: {', '.join(out.downloaded)}")
    log(f"  match after download: {'feasible' if out.feasible_after else 'infeasible'}")
    if not out.feasible_after:
        for d in running.reporter.diagnostics:
            if d.severity == "error":
                log(f"    {d.message}")
    phase("match", t)
    if not out.feasible_after:
        out.result = "infeasible"
        out.times["total"] = time.perf_counter() - clock
        return out

    t = time.perf_counter()

    lines = _StepLines(log)
    seen: dict = {}
    try:
        status = run_session(running, lines, after=lambda backend: seen.update(_observe(backend)))
    except Abort:
        status = 1
    errors = [d.message for d in running.reporter.diagnostics if d.severity == "error"]
    out.steps = lines.steps
    out.door = seen.get("door", "")
    out.simulated = seen.get("time", 0.0)
    if seen.get("bottle"):
        bottle, under, height = seen["bottle"]
        out.bottle_on = under
        log(f"  {bottle} ends on {under}" if height < 0.02 else
            f"  {bottle} ends over {under}, {height * 100:.0f} cm above it")
    out.result = "success" if status == 0 else (lines.last if lines.last.startswith("failure") else
                                                  "failure: " + (errors[0] if errors else "the run failed"))
    phase("run", t)

    if out.door == "model" and not seen.get("learned"):
        held = [d for d in out.downloaded if d.split("@")[0] == CABINET]
        again = " (--learn to learn it again)" if COMPLIANT in running.robot.capabilities else ""
        log(f"  opened the door along the downloaded articulation model{' of ' + held[0] if held else ''}: "
            f"nothing learned, nothing uploaded{again}")
    if status == 0 and seen.get("learned"):
        t = time.perf_counter()
        out.learned = _learn_and_share(robot, seen["learned"], kb_location, work, log, kb_wait, kb_timeout)
        phase("learn", t)
    out.times["total"] = time.perf_counter() - clock
    return out


def _observe(backend) -> dict:
    """What the run leaves for the log, read from the backend before it closes:
    the simulated time, how the door was opened, what was learned and the
    simulator's own joint for each learned door (to say how far off it is)."""
    seen = {"time": float(backend.time), "door": getattr(getattr(backend, "door_opening", None), "strategy", "")}
    learned = []
    world = backend.world
    for record in getattr(backend, "learned", ()):
        point, axis = world.joint_axis(record.door)  # the simulator's joint: for the evaluation only
        classes = (_most_specific(record.carrier_classes, world.map.ancestry),
                   _most_specific(world.bodies[record.door].types, world.map.ancestry))
        learned.append((record, classes, (tuple(float(v) for v in point), tuple(float(v) for v in axis))))
    seen["learned"] = learned
    seen["bottle"] = _bottle_over(backend.world)
    return seen


def _bottle_over(world) -> tuple[str, str, float] | None:
    """(bottle, the furniture under it, metres above that furniture's top) at the end of
    the run: served when that is the bed."""
    for iri in sorted(world.bodies):
        body = world.bodies[iri]
        if body.kind != "object" or not any("Bottle" in local_name(t) for t in body.types):
            continue
        lo, hi = world.aabb(iri)
        under = world.furniture_under(((lo[0] + hi[0]) / 2, (lo[1] + hi[1]) / 2, lo[2] + 0.02))
        top = world.top(under) if under else 0.0
        return (local_name(iri), local_name(under) if under else "the floor", float(lo[2]) - top)
    return None


def _learn_and_share(robot: Robot, learned, kb_location: str, work: Path, log, kb_wait, kb_timeout) -> Learned:
    """The joint fitted to the handle's positions; a hinge is written into the
    cabinet's object model (relative to the cabinet), replacing one learned
    before under the same name, and uploaded as its next version, unless the
    model is then the current version's (same bytes or same graph): the
    Learned says which version holds the hinge (`uploaded`)."""
    record, (carrier_class, door_class), truth = learned[0]
    selection = record.selection
    model = selection.model
    door = local_name(record.door)
    log(f"  learned the joint of {door} from {len(record.positions)} handle positions: {selection.kind} "
        f"(BIC {', '.join(f'{type(c).__name__.lower()} {c.bic:.0f}' for c in selection.candidates)})")
    if selection.kind != "rotational":
        log(f"  {door} does not turn on a hinge: nothing to share")
        return Learned(record.door, selection.kind, len(record.positions), None, None, None, None, None)
    hinge = learned_hinge(model, record.positions[0])
    point, direction = truth  # the evaluation: the simulator's joint, read only after learning
    cos = abs(sum(a * b for a, b in zip(model.axis, direction)))
    axis_err = math.degrees(math.acos(min(1.0, cos)))
    d = [c - p for c, p in zip(model.centre, point)]
    along = sum(a * b for a, b in zip(d, direction))
    centre_err = math.sqrt(max(0.0, sum(x * x for x in d) - along * along))
    log(f"    hinge axis {axis_err:.2f} deg and {centre_err * 100:.2f} cm from the simulator's joint; "
        f"radius {model.radius:.3f} m; opened {math.degrees(model.maximum - model.minimum):.0f} deg; "
        f"fit residual {model.rms * 1000:.1f} mm RMS")
    with open_kb(kb_location, wait=kb_wait, timeout=kb_timeout) as kb:
        current = _fetch(kb, CABINET, work / "kb")
    reporter = Reporter()
    old = load(str(current), [], reporter)
    base = carrier_class.rsplit("#", 1)[0] + "#"
    name = f"{local_name(carrier_class)}LearnedHinge"
    own = Graph()  # a copy: the loaded graph is the current version's
    for prefix, namespace in old.own.namespaces():
        own.bind(prefix, namespace, override=True)
    for triple in old.own:
        own.add(triple)
    # A hinge learned before is replaced: appending would leave two hinges of one door.
    if remove_hinge(own, base + name):
        log(f"    replacing the hinge {name} the downloaded model held")
    text = (write_turtle(own) + "\n# The hinge " + robot.name + " learned opening " + door + "\n" +
            articulation_ttl(hinge, record.carrier_pose, carrier_class, door_class, base, name=name))
    learned_dir = work / "learned"
    learned_dir.mkdir(parents=True, exist_ok=True)
    path = learned_dir / "cabinet_model.ttl"
    path.write_text(text, encoding="utf-8")
    new = prepare(str(path), reporter, UploadOptions(identifier=CABINET, uploader=robot.name,
                                                     description="the IKEA Expedit 2x4 cabinet, with the hinge "
                                                                 f"of its door learned by {robot.name}"))
    with open_kb(kb_location, wait=kb_wait, timeout=kb_timeout) as kb:
        held = kb.version(CABINET)
        if new.sha256 == held.sha256 or isomorphic(Graph().parse(data=text, format="turtle"), old.own):
            uploaded = f"{CABINET}@{held.version}"
            log(f"  {uploaded} holds this hinge already: no new version")
        else:
            uploaded = f"{CABINET}@{kb.update(CABINET, new)}"
            log(f"  uploaded {uploaded}: the cabinet's object model with the articulation model of its door")
    return Learned(record.door, "rotational", len(record.positions), model.radius,
                   math.degrees(model.maximum - model.minimum), axis_err, centre_err, uploaded, model.rms)


def _most_specific(types, ancestry) -> str:
    """The class of `types` no other of them specialises (the first by IRI when several):
    what an object model of the thing is about."""
    ranked = sorted(types)
    return next(t for t in ranked if not any(t != u and t in ancestry(u) for u in ranked))


__all__ = ["ExperimentError", "Learned", "Outcome", "take_turn"]
