"""`recompile experiment`: the RoboEarth paper's experiment (Tenorth et al., IEEE T-ASE 2013, Sec. X) in simulation.

Two different robots in two different hospital rooms each serve a drink to
a patient in bed, using what they find in a shared knowledge base:

1. the store starts with what other robots shared (scenario.py), uploaded
   when it does not hold it yet;
2. robot 1 (PR2-like, room 3001) finds the map by room number and the
   recipe by label, matches them against its self-model (the recognition
   models for the bottle and the bed are missing: the store supplies them),
   downloads, runs the recipe, opening the cabinet compliantly while
   recording the handle, learns the door's joint and uploads it as the
   cabinet model's next version;
3. robot 2 (Amigo-like, room 03.07.011) does the same; it cannot open a
   door whose joint it does not know, so matching finds it infeasible until
   the articulation model is downloaded with the rest; then it opens its own
   cabinet along the modelled arc and serves the drink.

The log mirrors the paper's account and ends with a table (report.py).
turn.py is one robot's turn; this module the whole run.
"""
from __future__ import annotations

import dataclasses
import hashlib
import tempfile
import time
from dataclasses import dataclass
from pathlib import Path

from ..compiler.diagnostics import Abort, Reporter
from ..compiler.frontend.imports import ImportCache
from ..kb import KBError, open_kb
from ..kb.prepare import UploadOptions, prepare
from .report import table
from .scenario import ROBOTS_IN_ROOMS, SHARED
from .turn import ExperimentError, Outcome, take_turn


@dataclass(frozen=True)
class ExperimentOptions:
    kb: str | None = None  # folder or URL; None: a new store in a temporary folder
    record: str | None = None  # folder: a video of each robot's run
    corpus: str | None = None  # the RoboEarth corpus, to seed from; None: the files the package ships
    work: str | None = None  # the robots' own folders (downloads, what they learned); None: temporary
    kb_wait: float = 10.0
    kb_timeout: float = 10.0
    perturbation: object | None = None  # runtime/perturbation.py's Perturbation: every robot's run under it
    learn: bool = False  # a compliant robot learns the door's joint again though its downloaded model holds one


def seed(kb_location: str, corpus: Path | None, log, kb_wait: float, kb_timeout: float) -> dict[str, str]:
    """Upload what other robots shared, each file the store does not hold yet
    (by content hash); which entry holds each shared file (`Shared.what` ->
    identifier). The RoboEarth files are read from `corpus` (a folder laid
    out as the corpus: roboearth/re_ontology/owl/) when it is given, else
    from the copies the package ships. A file the robots look for (the
    recipe, the maps) whose identifier another file holds is stored beside
    it, under the identifier with a suffix -2, -3, ...; any other is then
    taken as it is (the cabinet model: perhaps updated since). Raises
    ExperimentError when a file the store lacks is not there."""
    reporter = Reporter()
    cache = ImportCache()
    holding: dict[str, str] = {}
    with open_kb(kb_location, wait=kb_wait, timeout=kb_timeout) as kb:
        versions = sorted((v for e in kb.list() for v in kb.versions(e.id)), key=lambda v: (v.id, v.version))
        by_hash: dict[str, str] = {}
        by_name: dict[str, str] = {}
        for v in versions:  # the first entry by identifier, for each
            by_hash.setdefault(v.sha256, v.id)
            by_name.setdefault(v.file_name, v.id)
        # Every file the store lacks must be there before anything is uploaded.
        for shared in SHARED:
            path = shared.where(corpus)
            if not path.is_file() and shared.path.name not in by_name:
                hint = ("give the RoboEarth corpus with --corpus DIR (DIR/roboearth/re_ontology/owl/ holds it)"
                        if corpus is not None else "the installation is incomplete: reinstall recompile, "
                        "or give the RoboEarth corpus with --corpus DIR")
                raise ExperimentError(f"the knowledge base does not hold {shared.what} ({shared.path.name}), and "
                                      f"{path} is not there: {hint}")
        for shared in SHARED:
            path = shared.where(corpus)
            if not path.is_file():
                holding[shared.what] = by_name[shared.path.name]
                continue
            digest = hashlib.sha256(path.read_bytes()).hexdigest()
            if digest in by_hash:
                holding[shared.what] = by_hash[digest]
                continue
            new = prepare(str(path), reporter, UploadOptions(uploader="roboearth", search_path=(str(path.parent),)),
                          cache)
            if kb.entry(new.id) is not None:
                if not shared.looked_for:
                    holding[shared.what] = new.id
                    continue
                # A store of the whole corpus: KnowRob's serve_drink.owl is servingfoodordrink.serveadrink
                # too, ias_hospital_room_with_objects.owl semanticenvironmentmap.semanticenvironmentmap7635.
                new = dataclasses.replace(new, id=_free_identifier(kb, new.id))
            kb.upload(new)
            holding[shared.what] = new.id
            log(f"  uploaded {shared.what}: {new.id}@1")
    return holding


def _free_identifier(kb, taken: str) -> str:
    """`taken` with the first suffix -2, -3, ... no entry of `kb` has."""
    n = 2
    while kb.entry(f"{taken}-{n}") is not None:
        n += 1
    return f"{taken}-{n}"


def run_experiment(options: ExperimentOptions, log) -> tuple[int, list[Outcome]]:
    """Run the scenario, telling `log(line)` each phase; (exit status, each robot's outcome)."""
    with tempfile.TemporaryDirectory(prefix="recompile-experiment-") as tmp:
        location = options.kb or str(Path(tmp) / "kb")
        work = Path(options.work) if options.work else Path(tmp) / "robots"
        corpus = Path(options.corpus) if options.corpus else None
        started = time.perf_counter()
        log("The RoboEarth experiment (Tenorth et al. 2013, Sec. X): two robots, two hospital rooms, one recipe")
        log(f"knowledge base: {location}{'' if options.kb else ' (new, temporary)'}")
        try:
            holding = seed(location, corpus, log, options.kb_wait, options.kb_timeout)
            shared = frozenset(holding[s.what] for s in SHARED if s.looked_for)
            outcomes = []
            cache = ImportCache()  # the ontologies every match reads, read once
            for robot in ROBOTS_IN_ROOMS:
                log("")
                log(f"robot {robot.number}: {robot.name} ({robot.self_model.name}) in room {robot.room}")
                outcomes.append(take_turn(robot, location, work / f"robot{robot.number}", log, record=options.record,
                                          kb_wait=options.kb_wait, kb_timeout=options.kb_timeout,
                                          import_cache=cache, shared=shared,
                                          perturbation=options.perturbation, learn=options.learn))
        except KBError as exc:
            raise ExperimentError(f"{exc.where or location}: {exc.message}") from None
        except OSError as exc:  # --work or --record names a place that cannot be written
            where = exc.filename if exc.filename is not None else (options.work or options.record or tmp)
            raise ExperimentError(f"{where}: {exc.strerror or exc}") from None
        except Abort:
            raise ExperimentError("a shared file could not be read (see the diagnostics above)") from None
        log("")
        for line in table(outcomes, time.perf_counter() - started):
            log(line)
        return (0 if all(o.success for o in outcomes) else 1), outcomes


__all__ = ["ExperimentError", "ExperimentOptions", "Outcome", "run_experiment", "seed"]
