"""The placement geometry of the scene (runtime/sim/placement.py) over plain values: no physics client."""
from __future__ import annotations

import ast
from pathlib import Path

import numpy as np
import pytest

from recompile.runtime.sim import placement
from recompile.runtime.sim.placement import Furniture, compartment_floor, container_at, footprint, place

EYE = np.eye(3)
BOTTLE = (0.07, 0.07, 0.25)


def table(iri="T", lo=(0.0, 0.0, 0.0), hi=(1.0, 1.0, 0.7)) -> Furniture:
    return Furniture(iri, np.array(lo, float), np.array(hi, float))


def cabinet(iri="C") -> Furniture:
    """A cabinet 1 m wide and deep, 1 m high, its front at x = 1 facing +x; a bottom
    panel at 0.02 m and one door's compartment floor at 0.5 m over y in [0, 0.5]."""
    floors = ((0.02, (0.02, 0.02), (0.98, 0.98)), (0.5, (0.02, 0.02), (0.98, 0.5)))
    return Furniture(iri, np.zeros(3), np.ones(3), inner=(np.full(3, 0.02), np.full(3, 0.98)), floors=floors,
                     front=np.array([1.0, 0.0, 0.0]), front_point=np.array([1.0, 0.5, 0.5]))


def test_the_module_needs_no_physics_client():
    for path in (Path(placement.__file__), Path(__file__)):
        tree = ast.parse(path.read_text())
        imported = {a.name.split(".")[0] for n in ast.walk(tree) if isinstance(n, ast.Import) for a in n.names}
        imported |= {(n.module or "").split(".")[0] for n in ast.walk(tree) if isinstance(n, ast.ImportFrom)}
        assert "pybullet" not in imported, path


def test_footprint_of_a_turned_box():
    c, s = np.cos(np.pi / 2), np.sin(np.pi / 2)
    rz = np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]])
    lo, hi = footprint([0, 0, 0], rz, (0.4, 0.2, 0.1))
    assert np.allclose(hi - lo, (0.2, 0.4, 0.1))


def test_on_the_floor_when_nothing_is_under_it():
    where = place([5.0, 5.0, 0.3], EYE, BOTTLE, True, [table()])
    assert where.support is None and where.bounds is None
    assert where.position[2] == pytest.approx(0.125 + 0.0005)
    assert where.position[:2].tolist() == [5.0, 5.0]
    assert where.shift == pytest.approx(0.3 - 0.1255)


def test_on_the_highest_top_below_its_middle():
    low, high = table("A", hi=(1.0, 1.0, 0.4)), table("B", hi=(1.0, 1.0, 0.7))
    where = place([0.5, 0.5, 0.9], EYE, BOTTLE, True, [low, high])
    assert where.support == "B" and where.position[2] == pytest.approx(0.7 + 0.125 + 0.0005)
    # A top above the object's middle is no support below it; a box around it puts it on that top.
    where = place([0.5, 0.5, 0.55], EYE, BOTTLE, True, [low, high])
    assert where.support == "B" and where.inside_solid == ("B",)
    where = place([0.5, 0.5, 0.55], EYE, BOTTLE, True, [low, table("B", lo=(0.6, 0.0, 0.0))])
    assert where.support == "A" and where.inside_solid == ()


def test_kept_inside_the_top_by_its_radius_and_a_centimetre():
    where = place([1.015, 0.5, 0.9], EYE, BOTTLE, True, [table()])  # half over the edge, within the 2 cm reach
    assert where.support == "T"
    assert where.position[0] == pytest.approx(1.0 - 0.035 - 0.01)


def test_a_box_is_kept_in_by_half_its_longer_side():
    where = place([0.99, 0.5, 0.9], EYE, (0.2, 0.1, 0.1), False, [table()])
    assert where.position[0] == pytest.approx(1.0 - 0.1 - 0.01)


def test_inside_a_solid_box_it_goes_on_top():
    where = place([0.5, 0.5, 0.3], EYE, BOTTLE, True, [table()])
    assert where.support == "T" and where.inside_solid == ("T",)
    assert where.position[2] == pytest.approx(0.7 + 0.1255)


def test_in_a_cabinet_over_a_compartment_it_stands_on_its_floor_near_the_front():
    where = place([0.5, 0.25, 0.7], EYE, BOTTLE, True, [cabinet()])
    assert where.support == "C" and not where.elsewhere
    assert where.bounds[1].tolist() == [0.98, 0.5]
    assert where.position[2] == pytest.approx(0.5 + 0.1255)
    # No deeper than IN_COMPARTMENT behind the front (x = 1).
    assert where.position[0] == pytest.approx(1.0 - placement.IN_COMPARTMENT)


def test_in_a_cabinet_over_no_compartment_it_is_put_into_the_nearest():
    where = place([0.5, 0.8, 0.2], EYE, BOTTLE, True, [cabinet()])
    assert where.support == "C" and where.elsewhere
    assert where.position[2] == pytest.approx(0.5 + 0.1255)
    # Across the middle of that compartment's width (y in [0.02, 0.5]).
    assert where.position[1] == pytest.approx(0.26)


def test_compartment_floor_of_a_cabinet_without_floors():
    bare = Furniture("C", np.zeros(3), np.ones(3), inner=(np.full(3, 0.02), np.full(3, 0.98)))
    assert compartment_floor(bare, np.array([0.5, 0.5, 0.5]), 0.1) == (0.0, None, False)


def test_container_at_is_strict_and_ignores_solid_furniture():
    assert container_at([table(), cabinet()], np.array([0.5, 0.5, 0.5])).iri == "C"
    assert container_at([table(), cabinet()], np.array([0.5, 0.5, 0.99])) is None
