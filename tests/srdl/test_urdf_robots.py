"""The experiment's two robots as SRDL self-models generated from their URDFs
(compiler/srdl/urdf.py): the wrist force-torque sensor, the compliant
controller and capability that come with it, the recorded URDF."""
from __future__ import annotations

from pathlib import Path

import pytest
import rdflib

from recompile.compiler.srdl import load_self_model
from recompile.compiler.srdl import urdf as srdl_urdf

ROBOTS = Path(__file__).resolve().parents[2] / "runtime" / "robots"
SIM = srdl_urdf.PREFIXES["sim"]
COMPLIANT = SIM + "CompliantDoorOpeningCapability"


def types_of(model) -> dict[str, list[str]]:
    out: dict[str, list[str]] = {}
    for c in model.components:
        for t in c.types:
            out.setdefault(t, []).append(c.iri)
    return out


@pytest.mark.parametrize("name", ["pr2_like", "amigo_like"])
def test_committed_self_models_are_what_the_generator_writes(name):
    committed = ROBOTS / f"{name}.owl"
    assert committed.read_text(encoding="utf-8") == srdl_urdf.self_model_rdfxml(ROBOTS / f"{name}.urdf"), \
        f"run python3 -m recompile.compiler.srdl.urdf runtime/robots/{name}.urdf"


def test_pr2_like_has_the_wrist_sensor_the_compliant_controller_and_capability():
    model = load_self_model(str(ROBOTS / "pr2_like.owl"))
    types = types_of(model)
    (sensor,) = types[SIM + "ForceTorqueSensor"]
    assert len(types[SIM + "CompliantArmController"]) == 1
    assert COMPLIANT in model.capabilities
    graph = rdflib.Graph().parse(str(ROBOTS / "pr2_like.owl"))
    arm = rdflib.URIRef(model.iri.replace("pr2_like_robot1", "ArmComposition"))
    assert (arm, rdflib.URIRef(srdl_urdf.PREFIXES["comp"] + "subComponent"), rdflib.URIRef(sensor)) in graph


def test_amigo_like_has_none_of_them():
    model = load_self_model(str(ROBOTS / "amigo_like.owl"))
    types = types_of(model)
    assert SIM + "ForceTorqueSensor" not in types and SIM + "CompliantArmController" not in types
    assert COMPLIANT not in model.capabilities
    assert SIM + "IKArmController" in types  # it still moves its arm


def _variant(tmp_path: Path, old: str, new: str) -> Path:
    text = (ROBOTS / "pr2_like.urdf").read_text()
    assert old in text
    path = tmp_path / "variant.urdf"
    path.write_text(text.replace(old, new))
    return path


def test_the_sensor_is_found_by_its_declaration_not_its_name(tmp_path):
    path = _variant(tmp_path, "ft_sensor_joint", "wrist_j")
    text = srdl_urdf.self_model_rdfxml(path)
    assert "ForceTorqueSensor" in text and "CompliantArmController" in text and "CompliantDoorOpening" in text
    # declared on the base instead: a sensor, but no arm to comply with it
    text = srdl_urdf.self_model_rdfxml(_variant(tmp_path, '<gazebo reference="ft_sensor_joint">',
                                                '<gazebo reference="base_link">'))
    assert "ForceTorqueSensor_1" in text and "CompliantArmController" not in text and "CompliantDoorOpening" not in text
    # a camera is no force-torque sensor
    text = srdl_urdf.self_model_rdfxml(_variant(tmp_path, 'type="force_torque"', 'type="camera"'))
    assert "ForceTorqueSensor" not in text


def test_a_sensor_on_nothing_is_an_error(tmp_path):
    path = _variant(tmp_path, '<gazebo reference="ft_sensor_joint">', '<gazebo reference="nowhere">')
    with pytest.raises(srdl_urdf.UrdfError, match="names no link or joint"):
        srdl_urdf.read_urdf(path)


def test_the_self_model_records_its_urdf_relative_to_where_it_is_written(tmp_path):
    out = tmp_path / "models" / "pr2.owl"
    out.parent.mkdir()
    assert srdl_urdf.main([str(ROBOTS / "pr2_like.urdf"), str(out)]) == 0
    model = load_self_model(str(out))
    found, where = srdl_urdf.recorded_urdf(str(out), model.iri)
    assert Path(found).resolve() == (ROBOTS / "pr2_like.urdf").resolve()
    assert out.read_text().splitlines()[where.line - 1].strip().startswith("<sim:urdfFile>")
