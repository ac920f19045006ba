"""The paper's experiment under small seeded errors (runtime/perturbation.py): the same table, times aside.

The whole scenario runs in this process on a fresh store, unperturbed and
under one seed (each robot's start pose up to 2 cm and 2 degrees off, the
downloaded hinge up to 1 cm and 2 degrees off, 1 mm of noise on every
handle observation): who was feasible when, what was downloaded, how each
opened the door, the steps, the result and where the bottle ended are the
same; the learned hinge stays within 2 cm and 5 degrees of the simulator's
joint, and its fit's residual is reported.
"""
from __future__ import annotations

import re

import pytest

from recompile.experiment import ExperimentOptions, run_experiment
from recompile.runtime.perturbation import Perturbation

TIME_COLUMNS = ("simulated s", "find s", "match s", "run s", "learn s", "wall s")


def _run(tmp_path, name: str, perturbation):
    lines: list[str] = []
    status, _ = run_experiment(ExperimentOptions(kb=str(tmp_path / name / "kb"), work=str(tmp_path / name / "work"),
                                                 perturbation=perturbation), lines.append)
    log = "\n".join(lines)
    rows = [line for line in lines if line.startswith("| ")]
    head = [c.strip() for c in rows[0].strip("|").split("|")]
    table = [{k: c.strip() for k, c in zip(head, row.strip("|").split("|")) if k not in TIME_COLUMNS}
             for row in rows[1:]]
    return status, table, log


@pytest.mark.slow
def test_the_experiment_has_the_same_table_under_perturbation(tmp_path):
    status, plain, log = _run(tmp_path, "plain", None)
    assert status == 0, log
    for seed in (2,):  # one whose base offset once made the Amigo-like's park sweep the door shut
        status, table, log = _run(tmp_path, f"seed{seed}", Perturbation(seed))
        assert status == 0, log
        assert table == plain, log
        found = re.search(r"hinge axis ([\d.]+) deg and ([\d.]+) cm from the simulator's joint; .*"
                          r"fit residual ([\d.]+) mm RMS", log)
        assert found, log
        assert float(found.group(1)) <= 5.0 and float(found.group(2)) <= 2.0
        assert float(found.group(3)) < 3.0  # the observation noise, 1 mm a coordinate, not a wrong circle
