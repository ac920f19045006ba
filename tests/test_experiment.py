"""`recompile experiment`: the paper's two-robot experiment, end to end (issue 15).

The whole scenario runs twice, each on a fresh knowledge base, at once (two
processes: one core each): both robots serve the drink, robot 2 is
infeasible before the articulation model is downloaded and feasible after,
the learned hinge is within 2 cm and 5 degrees of the simulator's joint, and
the two runs' outcomes are the same. Then, on the first run's store: robot 2
alone on a store without the learned hinge cannot open the door (matching
says why), and with a wrong model (the hinge on the other side) its run fails
and says why.
"""
from __future__ import annotations

import math
import re
import subprocess
import sys
from pathlib import Path

import pytest
from support import ROOT

from recompile.compiler.kb import open_kb
from recompile.experiment import ExperimentOptions, seed
from recompile.experiment.scenario import CABINET, ROBOTS_IN_ROOMS
from recompile.experiment.turn import take_turn

TIME_COLUMNS = ("simulated s", "find s", "match s", "run s", "learn s", "wall s")


def _table(log: str) -> list[dict[str, str]]:
    lines = [line for line in log.splitlines() if line.startswith("| ")]
    head = [c.strip() for c in lines[0].strip("|").split("|")]
    return [dict(zip(head, (c.strip() for c in line.strip("|").split("|")))) for line in lines[1:]]


@pytest.fixture(scope="module")
def two_runs(tmp_path_factory, corpus):
    base = tmp_path_factory.mktemp("experiment")
    procs = []
    for n in (1, 2):
        args = [sys.executable, "-c", "import sys; from recompile.cli import main; sys.exit(main())", "experiment",
                "--kb", str(base / f"kb{n}"), "--work", str(base / f"work{n}"), "--corpus", str(corpus)]
        if n == 2:  # the rerun records its videos and pictures too
            args += ["--record", str(base / "record")]
        procs.append(subprocess.Popen(args, cwd=ROOT, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True))
    runs = []
    for proc in procs:
        out, err = proc.communicate(timeout=600)
        runs.append((proc.returncode, out, err))
    return base, corpus, runs


def test_both_robots_serve_the_drink(two_runs):
    _, _, runs = two_runs
    status, log, err = runs[0]
    assert status == 0, log + err
    assert "2 of 2 robots served the drink" in log
    rows = _table(log)
    assert [(r["robot"], r["room"], r["result"], r["bottle over"]) for r in rows] == [
        ("PR2-like", "3001", "success", "bed1"), ("Amigo-like", "03.07.011", "success", "bed1")]


def test_robot_2_is_infeasible_until_it_downloads_the_articulation_model(two_runs):
    _, _, runs = two_runs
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


def test_the_learned_hinge_is_the_simulated_joint(two_runs):
    _, _, runs = two_runs
    log = runs[0][1]
    found = re.search(r"learned the joint of (\w+) from (\d+) handle positions: (\w+)", log)
    assert found and found.group(3) == "rotational", log
    error = re.search(r"hinge axis ([\d.]+) deg and ([\d.]+) cm from the simulator's joint", log)
    assert error, log
    assert float(error.group(1)) <= 5.0 and float(error.group(2)) <= 2.0
    assert f"uploaded {CABINET}@2" in log


def test_a_rerun_on_a_fresh_knowledge_base_has_the_same_outcome(two_runs):
    _, _, runs = two_runs
    (s1, log1, _), (s2, log2, err2) = runs
    assert s1 == s2 == 0, log2 + err2

    def outcome(log):
        return [{k: v for k, v in row.items() if k not in TIME_COLUMNS} for row in _table(log)]

    assert outcome(log1) == outcome(log2)


def _robot2_alone(kb: str, work: Path):
    lines: list[str] = []
    outcome = take_turn(ROBOTS_IN_ROOMS[1], kb, work, lines.append)
    return outcome, "\n".join(lines)


def test_without_the_learned_model_robot_2_cannot_open_the_door(two_runs, tmp_path):
    _, corpus, _ = two_runs
    kb = str(tmp_path / "kb")
    seed(kb, corpus, lambda line: None, 10.0, 10.0)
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


def test_a_wrong_model_makes_robot_2_fail_and_say_why(two_runs, tmp_path):
    base, _, _ = two_runs
    kb = str(base / "kb1")
    from recompile.compiler.diagnostics import Reporter
    from recompile.compiler.kb.prepare import UploadOptions, prepare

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


def test_an_empty_store_without_the_corpus_says_what_is_missing(tmp_path):
    from support import run_cli

    told = run_cli("experiment", "--kb", str(tmp_path / "kb"), "--corpus", str(tmp_path / "nowhere"))
    assert told.status == 1
    assert "recompile experiment: error: the knowledge base does not hold the map of room 3001 (IAS)" in told.err
    assert "--corpus DIR" in told.err and "Traceback" not in told.err


def test_a_server_that_is_down_is_named(tmp_path):
    import socket

    from support import run_cli

    with socket.socket() as s:  # a port nobody listens on
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    told = run_cli("experiment", "--kb", f"http://127.0.0.1:{port}", "--kb-timeout", "2")
    assert told.status == 1
    assert f"http://127.0.0.1:{port}" in told.err and "Traceback" not in told.err


def test_usage_errors_exit_2():
    from support import run_cli

    assert run_cli("experiment", "--kb-wait", "-1").status == 2
    assert run_cli("experiment", "--no-such-flag").status == 2


def test_record_saves_a_video_and_a_picture_of_each_run(two_runs):
    base, _, runs = two_runs
    assert runs[1][0] == 0, runs[1][1] + runs[1][2]
    made = sorted(p.name for p in (base / "record").iterdir())
    assert made == ["robot1-room3001.mp4", "robot1-room3001.png", "robot2-room03.07.011.mp4",
                    "robot2-room03.07.011.png"]
    for name in made:
        data = (base / "record" / name).read_bytes()
        assert data[:8] == b"\x89PNG\r\n\x1a\n" if name.endswith(".png") else data[4:8] == b"ftyp", name
