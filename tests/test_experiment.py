"""`recompile experiment`: the paper's two-robot experiment, end to end.

The whole scenario runs twice, each on a fresh knowledge base, at once (two
processes: one core each), as a plain install runs it: the first from a
folder that is not the project's, with no corpus anywhere it could look
(`$RECOMPILE_CORPUS` names nothing, no `--corpus`), so the RoboEarth files
can only come from the package. Both robots serve the drink, robot 2 is
infeasible before the articulation model is downloaded and feasible after,
the learned hinge is within 2 cm and 5 degrees of the simulator's joint, and
the two runs' outcomes are the same. Then, on the first run's store: robot 2
alone on a store without the learned hinge cannot open the door (matching
says why), and with a wrong model (the hinge on the other side) its run fails
and says why. With the corpus: the shipped files are the corpus's, byte for
byte, and a store holding every file of the corpus's paper-era folders serves
both robots, the semantic maps chosen among the rooms' other maps.
"""
from __future__ import annotations

import dataclasses
import hashlib
import math
import os
import re
import subprocess
import sys
from pathlib import Path

import pytest
from support import ROOT

from recompile.kb import open_kb
from recompile.experiment import seed
from recompile.experiment.scenario import CABINET, ROBOTS_IN_ROOMS, SHARED, SHIPPED
from recompile.experiment.turn import take_turn

TIME_COLUMNS = ("simulated s", "find s", "match s", "run s", "learn s", "wall s")
HANG_GUARD = 600  # seconds: a hang guard, no timing


def _table(log: str) -> list[dict[str, str]]:
    lines = [line for line in log.splitlines() if line.startswith("| ")]
    head = [c.strip() for c in lines[0].strip("|").split("|")]
    return [dict(zip(head, (c.strip() for c in line.strip("|").split("|")))) for line in lines[1:]]


def _recompile() -> list[str]:
    """The installed command line: the `recompile` script beside the interpreter, as a user runs it."""
    script = Path(sys.executable).with_name("recompile")
    return [str(script)] if script.is_file() else [sys.executable, "-c", "import sys; from recompile.cli import main; "
                                                                    "sys.exit(main())"]


def _experiment(*args: str, cwd: Path, env: dict | None = None) -> subprocess.Popen:
    return subprocess.Popen([*_recompile(), "experiment", *args], cwd=cwd, env=env, stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True)


@pytest.fixture(scope="module")
def two_runs(tmp_path_factory):
    base = tmp_path_factory.mktemp("experiment")
    elsewhere = base / "elsewhere"  # not the project's folder: ../shared is not beside it
    elsewhere.mkdir()
    env = {**os.environ, "RECOMPILE_CORPUS": str(base / "no-corpus")}
    procs = [_experiment("--kb", str(base / "kb1"), "--work", str(base / "work1"), cwd=elsewhere, env=env),
             # the rerun records its videos and pictures too
             _experiment("--kb", str(base / "kb2"), "--work", str(base / "work2"), "--record", str(base / "record"),
                         cwd=ROOT)]
    runs = []
    for proc in procs:
        out, err = proc.communicate(timeout=HANG_GUARD)
        runs.append((proc.returncode, out, err))
    return base, runs


@pytest.mark.slow
def test_a_plain_install_runs_it_from_any_folder_without_the_corpus(two_runs):
    base, runs = two_runs
    status, log, err = runs[0]
    assert status == 0, log + err
    assert "2 of 2 robots served the drink" in log and "Traceback" not in err
    uploaded = [line for line in log.splitlines() if line.startswith("  uploaded ")]
    assert [line.split(":")[0] for line in uploaded[:len(SHARED)]] == [f"  uploaded {s.what}" for s in SHARED]
    assert not (base / "elsewhere" / "kb").exists()  # the default store is temporary


@pytest.mark.slow
def test_both_robots_serve_the_drink(two_runs):
    _, runs = two_runs
    status, log, err = runs[0]
    assert status == 0, log + err
    assert "2 of 2 robots served the drink" in log
    rows = _table(log)
    assert [(r["robot"], r["room"], r["result"], r["bottle over"]) for r in rows] == [
        ("PR2-like", "3001", "success", "bed1"), ("Amigo-like", "03.07.011", "success", "bed1")]


@pytest.mark.slow
def test_robot_2_is_infeasible_until_it_downloads_the_articulation_model(two_runs):
    _, runs = two_runs
    log = runs[0][1]
    pr2, amigo = _table(log)
    assert pr2["feasible before"] == "no" and pr2["after download"] == "yes"
    assert "bottle.drinkingbottle" in pr2["downloaded"] and "bed.bed" in pr2["downloaded"]
    assert f"{CABINET}@1" in pr2["downloaded"]  # it recognises the cabinet, and opens its door compliantly
    assert amigo["feasible before"] == "no" and amigo["after download"] == "yes"
    assert f"{CABINET}@2" in amigo["downloaded"]  # with the hinge robot 1 learned
    robot2 = log[log.index("robot 2:"):]
    assert "OpeningADoorCapability" in robot2[:robot2.index("match after download")]
    assert pr2["door"] == "compliant" and amigo["door"] == "model"


@pytest.mark.slow
def test_the_learned_hinge_is_the_simulated_joint(two_runs):
    _, runs = two_runs
    log = runs[0][1]
    found = re.search(r"learned the joint of (\w+) from (\d+) handle positions: (\w+)", log)
    assert found and found.group(3) == "rotational", log
    error = re.search(r"hinge axis ([\d.]+) deg and ([\d.]+) cm from the simulator's joint", log)
    assert error, log
    assert float(error.group(1)) <= 5.0 and float(error.group(2)) <= 2.0
    assert f"uploaded {CABINET}@2" in log


@pytest.mark.slow
def test_a_rerun_on_a_fresh_knowledge_base_has_the_same_outcome(two_runs):
    _, runs = two_runs
    (s1, log1, _), (s2, log2, err2) = runs
    assert s1 == s2 == 0, log2 + err2

    def outcome(log):
        return [{k: v for k, v in row.items() if k not in TIME_COLUMNS} for row in _table(log)]

    assert outcome(log1) == outcome(log2)


def _robot2_alone(kb: str, work: Path):
    lines: list[str] = []
    outcome = take_turn(ROBOTS_IN_ROOMS[1], kb, work, lines.append)
    return outcome, "\n".join(lines)


@pytest.mark.slow
def test_without_the_learned_model_robot_2_cannot_open_the_door(tmp_path):
    kb = str(tmp_path / "kb")
    seed(kb, None, lambda line: None, 10.0, 10.0)  # the shipped files
    outcome, log = _robot2_alone(kb, tmp_path / "robot2")
    assert not outcome.feasible_before and not outcome.feasible_after, log
    assert outcome.result == "infeasible"
    assert "OpenCabinetDoor" in log and "OpeningADoorCapability" in log
    assert f"{CABINET}@1" in outcome.downloaded  # for recognition: version 1 has no joint


def _mirrored(text: str) -> str:
    """The learned hinge moved to the door's other edge: its frame mirrored through the handle."""
    from rdflib import Graph, Literal, Namespace
    from rdflib.namespace import XSD

    k = Namespace("http://knowrob.org/kb/knowrob.owl#")
    g = Graph().parse(data=text, format="turtle")
    (pose,) = [s for s, _, o in g.triples((None, None, k.RotationMatrix3D)) if "LearnedHinge" in str(s)]
    m = [[float(g.value(pose, k[f"m{i}{j}"])) for j in range(4)] for i in range(4)]
    radius = float(next(g.objects(None, k.turnRadius)))
    for i in range(3):  # origin + 2 r x (the handle's side), and x and z turned round (a right-handed frame)
        m[i][3] += 2 * radius * m[i][0]
        m[i][0], m[i][2] = -m[i][0], -m[i][2]
    for i in range(4):
        for j in range(4):
            g.set((pose, k[f"m{i}{j}"], Literal(repr(m[i][j]), datatype=XSD.double)))
    return g.serialize(format="turtle")


@pytest.mark.slow
def test_a_wrong_model_makes_robot_2_fail_and_say_why(two_runs, tmp_path):
    base, _ = two_runs
    kb = str(base / "kb1")
    from recompile.compiler.diagnostics import Reporter
    from recompile.kb.prepare import UploadOptions, prepare

    with open_kb(kb) as store:
        learned = store.get(CABINET).source.decode("utf-8")
    wrong = tmp_path / "cabinet_model.ttl"
    wrong.write_text(_mirrored(learned), encoding="utf-8")
    new = prepare(str(wrong), Reporter(), UploadOptions(identifier=CABINET, uploader="test"))
    with open_kb(kb) as store:
        assert store.update(CABINET, new) == 3
    outcome, log = _robot2_alone(kb, tmp_path / "robot2")
    assert outcome.feasible_after, log  # the model is there: matching cannot tell it is wrong
    assert f"{CABINET}@3" in outcome.downloaded
    assert outcome.result.startswith("failure"), log
    assert "OpenCabinetDoor" in outcome.result and "the model's hinge is" in outcome.result
    assert not math.isnan(outcome.simulated)


@pytest.fixture(scope="module")
def one_store_twice(tmp_path_factory):
    """The experiment run twice on one store: (store, first log, second log)."""
    base = tmp_path_factory.mktemp("rerun")
    logs = []
    for n in (1, 2):
        proc = _experiment("--kb", str(base / "kb"), "--work", str(base / f"work{n}"), cwd=ROOT)
        out, err = proc.communicate(timeout=HANG_GUARD)
        assert proc.returncode == 0, out + err
        logs.append(out)
    return str(base / "kb"), logs[0], logs[1]


def _robot_1(log: str) -> str:
    return log[log.index("robot 1:"):log.index("robot 2:")]


def _hinges(text: str) -> int:
    return text.count("knowrob:HingedJoint")


@pytest.mark.slow
def test_a_rerun_on_the_same_store_opens_along_the_downloaded_model_and_uploads_nothing(one_store_twice):
    kb, first, second = one_store_twice
    assert [r["door"] for r in _table(first)] == ["compliant", "model"]
    pr2, amigo = _table(second)
    assert f"{CABINET}@2" in pr2["downloaded"] and pr2["door"] == "model" and pr2["result"] == "success"
    assert amigo["door"] == "model" and amigo["result"] == "success"
    robot1 = _robot_1(second)
    assert "learned the joint" not in robot1 and "  uploaded " not in robot1
    assert (f"opened the door along the downloaded articulation model of {CABINET}@2: nothing learned, "
            "nothing uploaded (--learn to learn it again)") in robot1
    with open_kb(kb) as store:
        assert store.version(CABINET).version == 2
        assert _hinges(store.get(CABINET).source.decode("utf-8")) == 1


@pytest.mark.slow
def test_learning_again_replaces_the_hinge_and_an_identical_one_makes_no_version(one_store_twice, tmp_path):
    kb, _, _ = one_store_twice
    with open_kb(kb) as store:
        assert store.version(CABINET).version == 2, "the store is not as the rerun left it"
        learned = store.get(CABINET).source.decode("utf-8")
    # Learned again as it was: the model is the current version's, so no new version.
    proc = _experiment("--kb", kb, "--work", str(tmp_path / "same"), "--learn", cwd=ROOT)
    out, err = proc.communicate(timeout=HANG_GUARD)
    assert proc.returncode == 0, out + err
    robot1 = _robot_1(out)
    assert _table(out)[0]["door"] == "compliant" and "learned the joint of door1" in robot1
    assert f"{CABINET}@2 holds this hinge already: no new version" in robot1
    with open_kb(kb) as store:
        assert store.version(CABINET).version == 2
    # A different hinge in the store (the radius off by 10 cm): learning again replaces it, once.
    other = tmp_path / "cabinet_model.ttl"
    other.write_text(re.sub(r'(knowrob:turnRadius ")([\d.]+)', lambda m: m.group(1) + repr(float(m.group(2)) + 0.1),
                            learned), encoding="utf-8")
    assert other.read_text(encoding="utf-8") != learned
    from recompile.compiler.diagnostics import Reporter
    from recompile.kb.prepare import UploadOptions, prepare

    with open_kb(kb) as store:
        assert store.update(CABINET, prepare(str(other), Reporter(), UploadOptions(identifier=CABINET))) == 3
    proc = _experiment("--kb", kb, "--work", str(tmp_path / "again"), "--learn", cwd=ROOT)
    out, err = proc.communicate(timeout=HANG_GUARD)
    assert proc.returncode == 0, out + err
    assert "replacing the hinge IkeaExpedit2x4LearnedHinge" in _robot_1(out) and f"uploaded {CABINET}@4" in out
    with open_kb(kb) as store:
        relearned = store.get(CABINET).source.decode("utf-8")
    assert _hinges(relearned) == 1 and relearned.count("LearnedHingePose> a ") == 1
    assert len(relearned.splitlines()) == len(learned.splitlines())


def test_a_corpus_folder_without_the_files_says_what_is_missing(tmp_path):
    from support import run_cli

    told = run_cli("experiment", "--kb", str(tmp_path / "kb"), "--corpus", str(tmp_path / "nowhere"))
    assert told.status == 1
    assert "recompile experiment: error: the knowledge base does not hold the map of room 3001 (IAS)" in told.err
    assert str(tmp_path / "nowhere" / "roboearth" / "re_ontology" / "owl" / "ias_hospital_room.owl") in told.err
    assert "--corpus DIR" in told.err and "Traceback" not in told.err
    assert len(told.err.strip().splitlines()) == 1
    with open_kb(str(tmp_path / "kb")) as kb:
        assert kb.list() == []  # nothing uploaded before the missing file was found


def test_a_work_folder_that_cannot_be_made_is_named(tmp_path):
    from support import run_cli

    blocked = tmp_path / "a-file"
    blocked.write_text("not a folder\n", encoding="utf-8")
    told = run_cli("experiment", "--kb", str(tmp_path / "kb"), "--work", str(blocked))
    assert told.status == 1
    assert told.err.startswith(f"recompile experiment: error: {blocked / 'robot1'}: ")  # and the system's reason
    assert told.err.count("\n") == 1 and "internal error" not in told.err


def test_the_shipped_files_are_listed_with_their_origin_and_hash():
    sources = (SHIPPED / "SOURCES.md").read_text(encoding="utf-8")
    assert "652a8caf6d245d7f00f8bb596a36758a51312fda" in sources and "github.com/vitalijs/roboearth" in sources
    assert "BSD" in sources
    for shared in (s for s in SHARED if s.in_corpus):
        data = (SHIPPED / shared.path.name).read_bytes()
        row = next(line for line in sources.splitlines() if line.startswith(f"| `{shared.path.name}` |"))
        assert f"`re_ontology/owl/{shared.path.name}`" in row
        assert f"| {len(data)} |" in row and hashlib.sha256(data).hexdigest() in row, row


def test_the_shipped_files_are_the_corpus_files_byte_for_byte(corpus):
    for shared in (s for s in SHARED if s.in_corpus):
        assert shared.where(None) == SHIPPED / shared.path.name
        assert shared.where(None).read_bytes() == shared.where(corpus).read_bytes(), shared.path


def test_a_store_seeded_from_the_corpus_gets_nothing_twice_from_the_package(tmp_path, corpus):
    kb = str(tmp_path / "kb")
    first: list[str] = []
    holding = seed(kb, corpus, first.append, 10.0, 10.0)
    assert len(first) == len(SHARED) and set(holding) == {s.what for s in SHARED}
    again: list[str] = []
    assert seed(kb, None, again.append, 10.0, 10.0) == holding
    assert again == []  # the shipped copies have the corpus files' content hashes


# The corpus's folders of the paper's time (SOURCES.md): every file of them goes into one store.
PAPER_ERA = ("knowrob", "knowrob@a1773154", "roboearth")


def _store_of_the_whole_corpus(corpus: Path, location: str) -> dict[str, str]:
    """Every file of the paper-era folders uploaded, by path, each under the
    identifier it derives, with a -N suffix where another file took it (the
    corpus has four serve-a-drink recipes); corpus path -> identifier."""
    from recompile.compiler.diagnostics import Abort, Reporter
    from recompile.compiler.frontend.imports import SUFFIXES, ImportCache
    from recompile.kb.prepare import UploadOptions, prepare

    files = sorted(p for d in PAPER_ERA for p in (corpus / d).rglob("*") if p.is_file() and p.name.endswith(SUFFIXES))
    cache, stored = ImportCache(), {}
    search = tuple(str(corpus / d) for d in PAPER_ERA)
    with open_kb(location) as kb:
        for path in files:
            try:
                new = prepare(str(path), Reporter(), UploadOptions(uploader="corpus", search_path=search), cache)
            except Abort:
                continue
            identifier, n = new.id, 1
            while kb.entry(identifier) is not None:
                n += 1
                identifier = f"{new.id}-{n}"
            kb.upload(dataclasses.replace(new, id=identifier))
            stored[str(path.relative_to(corpus))] = identifier
    return stored


OWL = "roboearth/re_ontology/owl/"


@pytest.mark.corpus
@pytest.mark.slow
def test_a_store_of_the_whole_corpus_serves_both(tmp_path, corpus):
    """Room 3001 has an occupancy grid map, an OctoMap and three semantic maps
    in the corpus (ias_hospital_room.owl, its copy with 23 objects under the
    same map individual, map_hospital_room.owl); room 03.07.011 a vSLAM map
    too; KnowRob's serve_drink.owl takes the recipe's identifier."""
    location = str(tmp_path / "kb")
    stored = _store_of_the_whole_corpus(corpus, location)
    assert stored[OWL + "ias_hospital_room_2D_occupancy_map.owl"] == "occupancygridmap.occupancygridmap7634"
    proc = _experiment("--kb", location, "--work", str(tmp_path / "work"), cwd=tmp_path)
    log, err = proc.communicate(timeout=HANG_GUARD)
    assert proc.returncode == 0, log + err
    assert "2 of 2 robots served the drink" in log
    ias = stored[OWL + "ias_hospital_room.owl"]
    assert f"find --room 3001: {ias}\n" in log
    assert f"find --room 03.07.011: {stored[OWL + 'fmi_hospital_room.owl']}\n" in log
    passed = "\n".join(line for line in log.splitlines() if line.startswith("    passed over"))
    assert "occupancygridmap.occupancygridmap7634 (an OccupancyGridMap, not a semantic environment map)" in passed
    assert "octomap.octomap3343 (an OctoMap, not a semantic environment map)" in passed
    assert f"{stored[OWL + 'map_hospital_room.owl']} (a semantic environment map too; {ias} is the one shared " \
           "for the experiment)" in passed
    recipe = re.search(r'find --label "serve a drink": (\S+)', log).group(1)
    assert recipe not in stored.values()  # the project's recipe, stored beside KnowRob's
    assert f"{stored['knowrob/knowrob_actions/owl/serve_drink.owl']}" in passed


def test_a_map_whose_identifier_another_file_holds_is_stored_beside_it_and_taken(tmp_path, corpus):
    """ias_hospital_room_with_objects.owl, in the store before the IAS map,
    has its identifier (its map individual has that name); its door is no
    IkeaExpedit2x4's, so robot 1 could not learn the hinge in it."""
    from recompile.compiler.diagnostics import Reporter
    from recompile.kb.prepare import UploadOptions, prepare
    from recompile.experiment.turn import _map_of_room

    location = str(tmp_path / "kb")
    other = prepare(str(corpus / OWL / "ias_hospital_room_with_objects.owl"), Reporter(),
                    UploadOptions(uploader="corpus", search_path=(str(corpus / OWL),)))
    with open_kb(location) as kb:
        kb.upload(other)
    assert other.id == "semanticenvironmentmap.semanticenvironmentmap7635"
    lines: list[str] = []
    holding = seed(location, None, lines.append, 10.0, 10.0)
    ias = holding["the map of room 3001 (IAS)"]
    assert ias == "semanticenvironmentmap.semanticenvironmentmap7635-2"
    assert f"  uploaded the map of room 3001 (IAS): {ias}@1" in lines
    shared = frozenset(holding[s.what] for s in SHARED if s.looked_for)
    told: list[str] = []
    with open_kb(location) as kb:
        assert _map_of_room(kb, "3001", told.append, shared) == ias
        assert kb.version(ias).sha256 == hashlib.sha256((SHIPPED / "ias_hospital_room.owl").read_bytes()).hexdigest()
    assert told[0] == f"  find --room 3001: {ias}"
    assert ("semanticenvironmentmap.semanticenvironmentmap7635 (a semantic environment map too; "
            f"{ias} is the one shared for the experiment)") in told[1]
