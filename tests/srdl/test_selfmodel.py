"""Self-models: components along the kinematic structure, bad models, the simulated robot."""
from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest
import rdflib

from recompile.compiler.diagnostics import Reporter
from recompile.compiler.srdl import load_self_model, selfmodel_for_sim
from recompile.compiler.srdl import urdf as srdl_urdf
from recompile.compiler.srdl.model import KNOWROB

ROOT = Path(__file__).resolve().parents[2]
HERE = Path(__file__).resolve().parent

ROBOTS = {
    "knowrob/mod_srdl/owl/PR2.owl.in": ("PR2Robot1", 158),
    "roboearth/re_ontology/owl/amigo.owl": ("AmigoRobot1", 164),
    "knowrob@a1773154/knowrob_srdl/owl/PR2.owl": ("PR2Robot1", 198),
    "knowrob@a1773154/knowrob_srdl/owl/amigo.owl": ("amigo_robot1", 230),
}


def _independent_count(path: Path, robot_local: str) -> int:
    """A SPARQL property path over the raw file (old and new namespaces), not our code."""
    g = rdflib.Graph().parse(str(path), format="xml")
    edges = ["subComponent", "succeedingLink", "succeedingJoint", "baseLinkOfComposition", "endLinkOfComposition"]
    alts = "|".join(f"<{base}srdl2-comp.owl#{e}>" for base in ("http://ias.cs.tum.edu/kb/", "http://knowrob.org/kb/")
                    for e in edges)
    robot = next(s for s in set(g.subjects()) if str(s).endswith("#" + robot_local))
    q = f"SELECT (COUNT(DISTINCT ?c) AS ?n) WHERE {{ <{robot}> ({alts})+ ?c . FILTER(?c != <{robot}>) }}"
    return int(next(iter(g.query(q)))[0])


@pytest.mark.parametrize("rel", sorted(ROBOTS))
def test_corpus_component_counts(corpus, rel):
    name, count = ROBOTS[rel]
    reporter = Reporter()
    model = load_self_model(str(corpus / rel), [str(corpus)], reporter)
    assert not reporter.has_errors, reporter.render()
    assert model.name == name
    assert len(model.components) == count
    assert _independent_count(corpus / rel, name) == count
    assert model.iri not in {c.iri for c in model.components}


def test_pr2_structure(corpus):
    model = load_self_model(str(corpus / "knowrob/mod_srdl/owl/PR2.owl.in"), [str(corpus)], Reporter())
    kinds = {}
    for c in model.components:
        for t in c.types:
            kinds[t.rsplit("#", 1)[1]] = kinds.get(t.rsplit("#", 1)[1], 0) + 1
    # The file's own statement: 76 links, 75 joints, 5 compositions, 2 controllers.
    assert kinds["UrdfLink"] == 76
    assert sum(kinds[k] for k in kinds if k.endswith("UrdfJoint")) == 75
    assert kinds["ComponentComposition"] == 5 and kinds["ArmMotionController"] == 2
    # The projector nobody attached to the robot is not one of its components.
    assert not any(c.iri.endswith("PR2_LedTextureProjector1") for c in model.components)
    comps = {c.iri.rsplit("#", 1)[1]: c for c in model.compositions}
    assert sorted(comps) == ["PR2_BaseComposition", "PR2_l_ArmComposition", "PR2_l_GripperComposition",
                             "PR2_r_ArmComposition", "PR2_r_GripperComposition"]
    base = comps["PR2_BaseComposition"]
    assert len(base.ends) == 8
    members = {m.rsplit("#", 1)[1] for m in base.members}
    assert "PR2_base_link" in members and "PR2_fl_caster_l_wheel_link" in members
    assert "PR2_torso_lift_link" not in members  # above the base link, not between it and a wheel
    # hasCapability restrictions on the robot class are knowledge, not components.
    assert model.types == (KNOWROB + "PR2",)
    assert model.knowledge.capabilities_of_class(KNOWROB + "PR2")


def _write(tmp_path, name, text):
    p = tmp_path / name
    p.write_text(text, encoding="utf-8")
    return str(p)


OMN = """Prefix: comp: <http://knowrob.org/kb/srdl2-comp.owl#>
Prefix: knowrob: <http://knowrob.org/kb/knowrob.owl#>
Prefix: : <http://example.org/r#>
Ontology: <http://example.org/r>
ObjectProperty: comp:subComponent
ObjectProperty: comp:succeedingLink
ObjectProperty: comp:succeedingJoint
"""


def _ind(name, types=(), **facts):
    out = f"Individual: :{name}\n"
    if types:
        out += "    Types: " + ", ".join(types) + "\n"
    if facts:
        out += "    Facts: " + ", ".join(f"comp:{p} :{o}" for p, os in facts.items() for o in os) + "\n"
    return out


def test_no_robot_is_a_diagnostic(tmp_path, cli):
    path = _write(tmp_path, "empty.omn", OMN + _ind("lonely", ["comp:UrdfLink"]))
    result = cli(path, "--emit", "robot")
    assert result.status == 1
    assert "[E0601]" in result.err and "Traceback" not in result.err
    assert result.err.startswith(path + ":1:1: error: no robot")


def test_component_cycle_is_a_diagnostic(tmp_path):
    path = _write(tmp_path, "cycle.omn", OMN + _ind("r", ["knowrob:Robot"], subComponent=["a"])
                  + _ind("a", ["comp:UrdfLink"], succeedingJoint=["j"])
                  + _ind("j", ["comp:FixedUrdfJoint"], succeedingLink=["b"])
                  + _ind("b", ["comp:UrdfLink"], succeedingJoint=["a"]))
    reporter = Reporter()
    model = load_self_model(path, [], reporter)
    errors = [d for d in reporter.diagnostics if d.code == "E0602"]
    assert len(errors) == 1
    assert errors[0].message == "component cycle: a -> j -> b -> a"
    assert errors[0].span.path == path
    assert len(model.components) == 3  # still counted once each


def test_several_robots_and_unknown_classes(tmp_path, cli):
    path = _write(tmp_path, "two.omn", OMN + _ind("r1", ["knowrob:Robot"], subComponent=["a"])
                  + _ind("r2", ["knowrob:Robot"], subComponent=["b"])
                  + _ind("a", ["comp:UrdfLink"]) + _ind("b", ["comp:UrdfLink"]))
    result = cli(path, "--emit", "robot")
    assert result.status == 1 and "[E0604]" in result.err and "2 robots (r1, r2)" in result.err
    path = _write(tmp_path, "odd.omn", OMN + _ind("r", ["knowrob:Robot"], subComponent=["w"])
                  + _ind("w", [":Wheelbarrow"]))
    result = cli(path, "--emit", "robot")
    assert result.status == 0
    assert "[W0603]" in result.err and "Wheelbarrow" in result.err
    assert "\n1 components\n" in result.out


def test_root_without_robot_class_is_found_structurally(tmp_path):
    # Without knowrob.owl nobody says the robot is a Robot: the one tree root is.
    path = _write(tmp_path, "plain.omn", OMN + _ind("bot", succeedingLink=["l"])
                  + _ind("l", ["comp:UrdfLink"], succeedingJoint=["j"]) + _ind("j", ["comp:RevoluteUrdfJoint"]))
    model = load_self_model(path, [], Reporter())
    assert model.name == "bot" and [c.iri.rsplit("#")[1] for c in model.components] == ["j", "l"]


SMALL_URDF = """<robot name="tiny">
  <link name="root"/><link name="bx"/><link name="base"/><link name="turn"/>
  <link name="a1"/><link name="a2"/><link name="a3"/><link name="palm"/><link name="f1"/><link name="f2"/>
  <joint name="x" type="prismatic"><parent link="root"/><child link="bx"/><axis xyz="1 0 0"/></joint>
  <joint name="y" type="prismatic"><parent link="bx"/><child link="base"/><axis xyz="0 1 0"/></joint>
  <joint name="yaw" type="continuous"><parent link="base"/><child link="turn"/><axis xyz="0 0 1"/></joint>
  <joint name="j1" type="revolute"><parent link="turn"/><child link="a1"/><axis xyz="0 0 1"/></joint>
  <joint name="j2" type="revolute"><parent link="a1"/><child link="a2"/><axis xyz="0 1 0"/></joint>
  <joint name="j3" type="revolute"><parent link="a2"/><child link="a3"/><axis xyz="0 1 0"/></joint>
  <joint name="wrist" type="fixed"><parent link="a3"/><child link="palm"/></joint>
  <joint name="g1" type="prismatic"><parent link="palm"/><child link="f1"/><axis xyz="0 1 0"/></joint>
  <joint name="g2" type="prismatic"><parent link="palm"/><child link="f2"/><axis xyz="0 -1 0"/></joint>
</robot>
"""


def test_generated_self_model_of_a_small_urdf(tmp_path):
    urdf = _write(tmp_path, "tiny.urdf", SMALL_URDF)
    model = selfmodel_for_sim(urdf, ["http://knowrob.org/kb/knowrob.owl#Cup"])
    comps = {c.iri.rsplit("#", 1)[1]: c for c in model.compositions}
    assert sorted(comps) == ["ArmComposition", "BaseComposition", "GripperComposition"]
    # The base takes each planar degree of freedom once (x, y, yaw): j1, a second
    # rotation about z, is the arm's first joint.
    assert [b.rsplit("#")[1] for b in comps["BaseComposition"].base] == ["root"]
    assert [e.rsplit("#")[1] for e in comps["BaseComposition"].ends] == ["turn"]
    assert [b.rsplit("#")[1] for b in comps["ArmComposition"].base] == ["turn"]
    assert [e.rsplit("#")[1] for e in comps["ArmComposition"].ends] == ["a3"]
    assert sorted(e.rsplit("#")[1] for e in comps["GripperComposition"].ends) == ["f1", "f2"]
    # 10 links + 9 joints + 3 compositions + base controller, localization, arm controller,
    # map, recognition, one object model.
    assert len(model.components) == 10 + 9 + 3 + 6
    models = [c for c in model.components if c.models_for]
    assert [m.models_for for m in models] == [("http://knowrob.org/kb/knowrob.owl#Cup",)]


def test_gripper_openings_are_the_finger_joints_upper_limits(tmp_path):
    limited = SMALL_URDF.replace('<child link="f1"/><axis xyz="0 1 0"/>',
                                 '<child link="f1"/><axis xyz="0 1 0"/><limit lower="0" upper="0.04"/>')
    limited = limited.replace('<child link="f2"/><axis xyz="0 -1 0"/>',
                              '<child link="f2"/><axis xyz="0 -1 0"/><limit lower="0" upper="0.03"/>')
    assert srdl_urdf.gripper_openings(srdl_urdf.read_urdf(_write(tmp_path, "l.urdf", limited))) == \
        (("GripperComposition", "palm", 0.07),)
    # No stated limit (or a rotating finger): no opening a URDF states, so none is claimed.
    assert srdl_urdf.gripper_openings(srdl_urdf.read_urdf(_write(tmp_path, "u.urdf", SMALL_URDF))) == ()
    rotating = limited.replace('name="g1" type="prismatic"', 'name="g1" type="revolute"')
    assert srdl_urdf.gripper_openings(srdl_urdf.read_urdf(_write(tmp_path, "r.urdf", rotating))) == ()


def test_generated_file_round_trips_and_is_deterministic(tmp_path):
    urdf = _write(tmp_path, "tiny.urdf", SMALL_URDF)
    out = tmp_path / "tiny.owl"
    srdl_urdf.main([urdf, str(out)])
    first = out.read_bytes()
    out.unlink()
    # The command the project's own robot is regenerated with; OUT defaults to beside the URDF.
    proc = subprocess.run([sys.executable, "-m", "recompile.compiler.srdl.urdf", urdf], capture_output=True, text=True)
    assert proc.returncode == 0, proc.stderr
    assert out.read_bytes() == first
    loaded = load_self_model(str(out), [], Reporter())
    in_world = selfmodel_for_sim(urdf, [])
    world_only = {"WorldMap"}  # the recognition software is the robot's own; its models and map are the world's
    assert sorted(c.iri for c in loaded.components) == \
        sorted(c.iri for c in in_world.components if c.iri.rsplit("#")[1] not in world_only)


def test_project_robot_self_model_is_up_to_date():
    # The bundled self-model is the robot in the bundled world (what the URDF gives there).
    urdf = ROOT / "runtime" / "robots" / "recompile_mm.urdf"
    committed = urdf.with_suffix(".owl")
    classes, iri = srdl_urdf.world_of(ROOT / "runtime" / "worlds" / "hospital_room.owl")
    assert committed.read_text(encoding="utf-8") == srdl_urdf.self_model_rdfxml(urdf, classes, iri, with_world=True), \
        ("run `python3 -m recompile.compiler.srdl.urdf runtime/robots/recompile_mm.urdf "
         "--world runtime/worlds/hospital_room.owl` after changing the URDF or the world")
    model = load_self_model(str(committed), [], Reporter())
    parsed = srdl_urdf.read_urdf(urdf)
    names = {c.urdf_name for c in model.components if c.urdf_name}
    assert names == set(parsed.links) | {j.name for j in parsed.joints}
    assert {c.iri.rsplit("#")[1] for c in model.compositions} == {"ArmComposition", "BaseComposition",
                                                                  "GripperComposition"}


def test_generator_writes_the_robot_in_a_world(tmp_path):
    urdf = _write(tmp_path, "tiny.urdf", SMALL_URDF)
    out = tmp_path / "tiny.owl"
    world = str(ROOT / "runtime" / "worlds" / "hospital_room.owl")
    assert srdl_urdf.main([urdf, str(out), "--world", world]) == 0
    loaded = load_self_model(str(out), [], Reporter())
    in_world = selfmodel_for_sim(urdf, *srdl_urdf.world_of(world))
    assert sorted(c.iri for c in loaded.components) == sorted(c.iri for c in in_world.components)
    assert srdl_urdf.main([urdf, str(out), "--world", str(tmp_path / "nowhere.owl")]) == 1


def test_bundled_vocabulary_is_valid_manchester():
    pyhornedowl = pytest.importorskip("pyhornedowl")
    onto = pyhornedowl.open_ontology_from_file(str(ROOT / "ontology" / "srdl-base.omn"), "omn")
    classes = set(onto.get_classes())
    assert "http://knowrob.org/kb/srdl2-cap.owl#ArmMotionCapability" in classes
    onto = pyhornedowl.open_ontology_from_file(str(HERE / "fig6.omn"), "omn")
    assert "http://example.org/fig6.owl#TwoDLaserScannerMap" in set(onto.get_classes())


@pytest.mark.slow
def test_emit_robot_is_identical_across_hash_seeds(corpus):
    outs = set()
    for seed in ("1", "2"):
        proc = subprocess.run([sys.executable, "-m", "recompile.cli", str(corpus / "roboearth/re_ontology/owl/amigo.owl"),
                               "-I", str(corpus), "--emit", "robot"], cwd=ROOT, capture_output=True,
                              env={"PYTHONHASHSEED": seed, "PATH": "/usr/bin:/bin", "PYTHONPATH": str(ROOT)})
        assert proc.returncode == 0, proc.stderr
        outs.add(proc.stdout)
    assert len(outs) == 1 and b"\n164 components\n" in outs.pop()
