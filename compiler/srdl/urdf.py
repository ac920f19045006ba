"""A URDF described as an SRDL self-model (the simulated robot's, and any other).

Components follow the kinematic structure the way SRDL models of real
robots (PR2.owl, amigo.owl) describe it: the robot individual's
`succeedingLink` is the URDF root link, every link `succeedingJoint` each
joint whose parent it is, every joint `succeedingLink` its child; links are
`UrdfLink`s, joints `RevoluteUrdfJoint`, `PrismaticUrdfJoint`, ... by type.
Compositions are found from the structure alone (names are not trusted):
- a base: the chain from the root of prismatic joints along x/y and
  revolute joints about z (or one planar/floating joint) with at least two
  planar degrees of freedom: a `HolonomicBase` from the root to its end;
- an arm: every maximal chain of three or more consecutive revolute or
  continuous joints not in the base: a `SerialArm`;
- a gripper: a link with two or more movable child joints whose children
  are leaves (the fingers): a `ParallelGripper`; with prismatic fingers its
  widest opening is the sum of their upper limits (`gripper_openings`).
- a force-torque sensor: a `<gazebo reference=R><sensor type="force_torque">`
  (the ROS way of declaring one) with R on an arm: a `ForceTorqueSensor`
  in that arm's composition, and with it the arm's `CompliantArmController`
  and the robot's `CompliantDoorOpeningCapability` (asserted; docs/robot.md
  says why not derived).
The robot records its URDF (`sim:urdfFile`, relative to the self-model's
folder), so that `--run` with the self-model moves that robot.
Software the runtime provides comes with them: an `IKArmController` per arm
(placo + ruckig), a `HolonomicBaseController` and `GroundTruthLocalization`
for a base, `GroundTruthObjectRecognition` (the simulation perceives its
world through ground truth), and, for a given world (`selfmodel_for_sim`),
the world's `SimulatedSemanticMap` and one `GroundTruthObjectModel`
providing a model for every class of object in the world; without a world
the robot has no object models and no map: it must be given them (the
experiment's robots download them from the knowledge base). The robot
asserts the capabilities its primitives implement (arm, gripper and base
motion; navigation and localisation with a base; object recognition in a
world). The vocabulary is ontology/srdl-base.omn.

`python3 -m recompile.compiler.srdl.urdf URDF [OUT] [--world MAP]` writes
the self-model as RDF/XML (default: beside the URDF, `.owl`): without
`--world` the world-independent one, with it the robot as it runs in that
semantic map (what `--robot URDF --world MAP` matches against). The bundled
robot's, runtime/robots/recompile_mm.owl, is the robot in the bundled world,
so that `--robot recompile_mm.owl` and `--robot recompile_mm.urdf` give one
answer; it is rewritten with `python3 -m recompile.compiler.srdl.urdf
runtime/robots/recompile_mm.urdf --world runtime/worlds/hospital_room.owl`.
"""
from __future__ import annotations

import os
import re
import sys
from pathlib import Path
from xml.sax.saxutils import escape, quoteattr

from ..urdf import Joint, Urdf, UrdfError, read_urdf  # noqa: F401 (UrdfError: this module's callers catch it)
from ..diagnostics import Abort, Reporter, Span

KB = "http://knowrob.org/kb/"
PREFIXES = {
    "rdf": "http://www.w3.org/1999/02/22-rdf-syntax-ns#",
    "owl": "http://www.w3.org/2002/07/owl#",
    "knowrob": KB + "knowrob.owl#",
    "comp": KB + "srdl2-comp.owl#",
    "cap": KB + "srdl2-cap.owl#",
    "sim": KB + "recompile-srdl.owl#",
}
JOINT_CLASSES = {"revolute": "comp:RevoluteUrdfJoint", "continuous": "comp:ContinuousUrdfJoint",
                 "prismatic": "comp:PrismaticUrdfJoint", "fixed": "comp:FixedUrdfJoint",
                 "planar": "comp:PlanarUrdfJoint", "floating": "comp:FloatingUrdfJoint"}
ROTARY = ("revolute", "continuous")


def _along(axis, index: int) -> bool:
    return abs(axis[index]) > 0.99 and sum(abs(a) for a in axis) < 1.01


def find_base(urdf: Urdf) -> tuple[str, str, tuple[Joint, ...]] | None:
    """(base link, end link, joints) of a planar base from the root, or None."""
    link, chain, used = urdf.root, [], set()
    while True:
        below = urdf.below(link)
        movable = [j for j in below if j.type != "fixed"]
        if len(movable) != 1:
            break
        j = movable[0]
        if j.type in ("planar", "floating"):
            dof = {"x", "y", "yaw"}
        elif j.type == "prismatic" and _along(j.axis, 0):
            dof = {"x"}
        elif j.type == "prismatic" and _along(j.axis, 1):
            dof = {"y"}
        elif j.type in ROTARY and _along(j.axis, 2):
            dof = {"yaw"}
        else:
            break
        if dof & used:  # each planar degree of freedom once: a second yaw joint is the arm's
            break
        used |= dof
        chain.append(j)
        link = j.child
    if len(used) < 2:
        return None
    return urdf.root, chain[-1].child, tuple(chain)


def find_arms(urdf: Urdf, exclude: set[str]) -> list[tuple[Joint, ...]]:
    """Maximal chains of >= 3 consecutive rotary joints (not in `exclude`)."""
    rotary = [j for j in urdf.joints if j.type in ROTARY and j.name not in exclude]
    by_parent: dict[str, list[Joint]] = {}
    for j in rotary:
        by_parent.setdefault(j.parent, []).append(j)
    children = {j.child for j in rotary}
    arms = []
    for j in rotary:
        if j.parent in children:
            continue  # not the start of a chain
        chain = [j]
        while len(by_parent.get(chain[-1].child, [])) == 1:
            chain.append(by_parent[chain[-1].child][0])
        if len(chain) >= 3:
            arms.append(tuple(chain))
    return arms


def find_grippers(urdf: Urdf) -> list[tuple[str, tuple[str, ...]]]:
    """(palm link, finger links) for every link with >= 2 movable joints to leaf links."""
    out = []
    for link in urdf.links:
        fingers = [j.child for j in urdf.below(link)
                   if j.type != "fixed" and not [k for k in urdf.below(j.child) if k.type != "fixed"]]
        if len(fingers) >= 2:
            out.append((link, tuple(sorted(fingers))))
    return out


def gripper_openings(urdf: Urdf) -> tuple[tuple[str, str, float], ...]:
    """(gripper composition name, palm link, widest opening in metres) of every
    gripper whose fingers all slide (prismatic finger joints: the opening is the
    sum of their upper limits, 0 being closed, as the bundled robot's are); a
    gripper with rotating fingers has no opening a URDF states and is left out.
    The names are the self-model's (`GripperComposition`, `GripperComposition_2`)."""
    out = []
    for i, (palm, fingers) in enumerate(find_grippers(urdf), 1):
        joints = [j for j in urdf.below(palm) if j.child in fingers]
        if joints and all(j.type == "prismatic" and j.upper is not None and j.upper >= 0 for j in joints):
            name = "GripperComposition" if i == 1 else f"GripperComposition_{i}"
            out.append((name, palm, round(sum(j.upper for j in joints), 6)))
    return tuple(out)


def arm_of(urdf: Urdf, ref: str, arms: list[tuple[Joint, ...]]) -> int | None:
    """The index of the arm a link or joint is on (in its chain, or on what
    it carries, like a wrist sensor or a gripper), or None (the base, say)."""
    parent = {j.child: j.parent for j in urdf.joints}
    link = next((j.child for j in urdf.joints if j.name == ref), ref)
    seen = set()
    while link is not None and link not in seen:
        seen.add(link)
        for i, chain in enumerate(arms):
            if link in {j.child for j in chain}:
                return i
        link = parent.get(link)
    return None


def _local(text: str) -> str:
    return re.sub(r"[^A-Za-z0-9_-]", "_", text)


def self_model_rdfxml(urdf_path: str | Path, world_object_classes=(), world_map: str | None = None,
                      with_world: bool = False, out_dir: str | Path | None = None) -> str:
    """The self-model as RDF/XML text (deterministic: sorted statements).
    The robot records its URDF (`sim:urdfFile`) relative to `out_dir`, the
    folder the self-model is written to (default: the URDF's own)."""
    urdf = read_urdf(urdf_path)
    urdf_path = Path(urdf_path)
    record = os.path.relpath(urdf_path.resolve(), Path(out_dir or urdf_path.parent).resolve())
    ns = f"{KB}{_local(urdf.name)}.owl#"
    robot = f"{_local(urdf.name)}_robot1"
    facts: dict[str, list[tuple[str, str]]] = {}

    def say(subject: str, prop: str, obj: str) -> None:
        facts.setdefault(subject, []).append((prop, obj))

    urdf_names = set(urdf.links) | {j.name for j in urdf.joints}

    def me(name: str, generated: bool = False) -> str:
        # Generated parts are CamelCase; a URDF name taken already gets a prefix.
        return f":{'srdl_' if generated and name in urdf_names else ''}{_local(name)}"

    say(me(robot), "a", "knowrob:Robot")
    say(me(robot), "comp:succeedingLink", me(urdf.root))
    say(me(robot), "sim:urdfFile", _literal(Path(record).as_posix()))
    for link in urdf.links:
        say(me(link), "a", "comp:UrdfLink")
        say(me(link), "comp:urdfName", _literal(link))
    for j in urdf.joints:
        say(me(j.name), "a", JOINT_CLASSES.get(j.type, "comp:UrdfJoint"))
        say(me(j.name), "comp:urdfName", _literal(j.name))
        say(me(j.parent), "comp:succeedingJoint", me(j.name))
        say(me(j.name), "comp:succeedingLink", me(j.child))

    caps = []

    def composition(name: str, cls: str, base: str, ends) -> None:
        say(me(robot), "comp:subComponent", me(name, True))
        say(me(name, True), "a", cls)
        say(me(name, True), "comp:baseLinkOfComposition", me(base))
        for e in ends:
            say(me(name, True), "comp:endLinkOfComposition", me(e))

    def software(name: str, cls: str) -> None:
        say(me(robot), "comp:subComponent", me(name, True))
        say(me(name, True), "a", cls)

    base = find_base(urdf)
    if base is not None:
        composition("BaseComposition", "sim:HolonomicBase", base[0], [base[1]])
        software("BaseController", "sim:HolonomicBaseController")
        software("Localization", "sim:GroundTruthLocalization")
        caps += ["cap:BaseMotionCapability", "cap:NavigationCapability", "cap:LocalizationCapability"]
    arms = find_arms(urdf, {j.name for j in base[2]} if base else set())
    for i, chain in enumerate(arms, 1):
        suffix = "" if len(arms) == 1 else f"_{i}"
        composition(f"ArmComposition{suffix}", "sim:SerialArm", chain[0].parent, [chain[-1].child])
        software(f"ArmController{suffix}", "sim:IKArmController")
        caps.append("cap:ArmMotionCapability")
        sensors = [ref for ref in urdf.force_torque if arm_of(urdf, ref, arms) == i - 1]
        for k, ref in enumerate(sensors):
            sensor = me(f"WristForceTorqueSensor{suffix}{'' if k == 0 else f'_{k + 1}'}", True)
            say(me(f"ArmComposition{suffix}", True), "comp:subComponent", sensor)
            say(sensor, "a", "sim:ForceTorqueSensor")
            say(sensor, "comp:urdfName", _literal(ref))
        if sensors:
            # The runtime's compliant door opening follows the sensed forces:
            # with both components its primitive works, so the capability is
            # asserted like the other primitives' (derived, it would also need
            # ObjectManipulation's ObjectRecognitionCapability, which a robot
            # without a world lacks; the door's recognition model stays a
            # requirement of the recipe's own).
            software(f"CompliantArmController{suffix}", "sim:CompliantArmController")
            caps.append("sim:CompliantDoorOpeningCapability")
    elsewhere = [ref for ref in urdf.force_torque if arm_of(urdf, ref, arms) is None]
    for k, ref in enumerate(elsewhere, 1):  # a sensor, but no arm to comply with what it feels
        software(f"ForceTorqueSensor_{k}", "sim:ForceTorqueSensor")
        say(me(f"ForceTorqueSensor_{k}", True), "comp:urdfName", _literal(ref))
    for i, (palm, fingers) in enumerate(find_grippers(urdf), 1):
        composition("GripperComposition" if i == 1 else f"GripperComposition_{i}", "sim:ParallelGripper", palm, fingers)
        caps.append("cap:GripperMotionCapability")
    if not with_world:
        # The perception software is the robot's own wherever it is; the models it
        # needs for a world's objects, and the world's map, are what it lacks
        # without a world (the experiment's robots download them).
        software("ObjectRecognition", "sim:GroundTruthObjectRecognition")
    if with_world:
        software("WorldMap", "sim:SimulatedSemanticMap")
        if world_map:
            say(me("WorldMap", True), "comp:describesMap", f"<{world_map}>")
        software("ObjectRecognition", "sim:GroundTruthObjectRecognition")
        caps.append("cap:ObjectRecognitionCapability")
        for cls in sorted(set(world_object_classes)):
            model = f"ObjectModel_{_local(cls.rsplit('#', 1)[-1].rsplit('/', 1)[-1])}"
            software(model, "sim:GroundTruthObjectModel")
            say(me(model, True), "comp:providesModelFor", f"<{cls}>")
    for c in sorted(set(caps)):
        say(me(robot), "cap:hasCapability", c)

    return _rdfxml(ns, facts)


def _expand(term: str, ns: str) -> str:
    if term.startswith("<"):
        return term[1:-1]
    prefix, _, name = term.partition(":")
    return (ns if prefix == "" else PREFIXES[prefix]) + name


def _rdfxml(ns: str, facts: dict[str, list[tuple[str, str]]]) -> str:
    """RDF/XML, the syntax of the corpus's self-models; statements sorted."""
    out = ['<?xml version="1.0" encoding="utf-8"?>',
           "<rdf:RDF " + "\n         ".join(f'xmlns:{p}="{iri}"' for p, iri in PREFIXES.items()) + ">",
           f'  <owl:Ontology rdf:about="{ns[:-1]}"/>',
           f'  <owl:AnnotationProperty rdf:about="{PREFIXES["sim"]}urdfFile"/>']
    for subject in sorted(facts, key=lambda s: _expand(s, ns)):
        pairs = sorted(set(facts[subject]), key=lambda po: (po[0] != "a", po))
        out.append(f"  <rdf:Description rdf:about={quoteattr(_expand(subject, ns))}>")
        for p, o in pairs:
            tag = "rdf:type" if p == "a" else p
            if o.startswith('"'):
                out.append(f"    <{tag}>{escape(o[1:-1])}</{tag}>")
            else:
                out.append(f"    <{tag} rdf:resource={quoteattr(_expand(o, ns))}/>")
        out.append("  </rdf:Description>")
    out.append("</rdf:RDF>")
    return "\n".join(out) + "\n"


def _literal(text: str) -> str:
    return '"' + text + '"'


def selfmodel_for_sim(urdf_path: str | Path, world_object_classes=(), world_map: str | None = None,
                      cache: dict | None = None):
    """The SelfModel of the simulated robot in a world with objects of
    `world_object_classes` (class IRIs): what `--run` matches against.
    Raises ValueError for a URDF it cannot describe (no single root)."""
    # rdflib: this module reads URDFs for the drivers, which load without it
    from rdflib import Graph

    from .selfmodel import extract_self_model
    from .sources import bundled_knowledge

    reporter = Reporter()
    text = self_model_rdfxml(urdf_path, world_object_classes, world_map, with_world=True)
    graph = Graph()
    graph.parse(data=text, format="xml")
    model = extract_self_model(graph, bundled_knowledge(reporter, cache), str(urdf_path), reporter)
    if model is None or reporter.has_errors:
        raise ValueError("; ".join(d.message for d in reporter.errors()) or "no robot")
    return model


URDF_FILE = PREFIXES["sim"] + "urdfFile"


def recorded_urdf(path: str, robot_iri: str, search_path=(), imports=None):
    """(the URDF file the self-model `path` records for its robot, resolved
    against the self-model's folder; where the statement is) or None when
    it records none. The place is the `urdfFile` element below the robot's
    description when the file shows it, else the robot's description."""
    from rdflib import URIRef  # rdflib: the drivers load this module without it

    from ..frontend import load

    onto = load(path, list(search_path), Reporter(), imports)
    values = sorted(str(v) for v in onto.graph.objects(URIRef(robot_iri), URIRef(URDF_FILE)))
    if not values:
        return None
    where = onto.spans.get(URIRef(robot_iri)) or Span(path, 1, 1)
    try:
        lines = Path(path).read_text(encoding="utf-8").splitlines()
    except (OSError, UnicodeDecodeError):
        lines = []
    for n in range(max(where.line - 1, 0), len(lines)):
        col = lines[n].find("urdfFile")
        if col >= 0:
            where = Span(path, n + 1, lines[n].rfind("<", 0, col) + 1 if "<" in lines[n][:col] else col + 1)
            break
    return str(Path(path).parent / values[0]), where


def world_of(map_path: str | Path) -> tuple[tuple[str, ...], str | None]:
    """The object classes and the map IRI of a semantic map file; raises
    ValueError when it cannot be read as one."""
    from ..frontend import load  # rdflib: the self-model of a URDF is made without it
    from ..semantic_map import read_map

    reporter = Reporter()
    try:
        world = read_map(load(str(map_path), (), reporter), reporter)
    except Abort:
        raise ValueError("; ".join(f"{d.span}: {d.message}" for d in reporter.errors())) from None
    return world.object_classes(), world.iri


def main(argv: list[str] | None = None) -> int:
    argv = list(sys.argv[1:] if argv is None else argv)
    world = None
    if "--world" in argv:
        at = argv.index("--world")
        world = argv[at + 1] if at + 1 < len(argv) else None
        del argv[at:at + 2]
        if world is None:
            argv = []
    if not 1 <= len(argv) <= 2:
        sys.stderr.write("usage: python3 -m recompile.compiler.srdl.urdf URDF [OUT] [--world MAP]\n")
        return 2
    urdf = Path(argv[0])
    out = Path(argv[1]) if len(argv) > 1 else urdf.with_suffix(".owl")
    if world is None:
        text = self_model_rdfxml(urdf, out_dir=out.parent)
    else:
        try:
            classes, iri = world_of(world)
        except ValueError as exc:
            sys.stderr.write(f"{world}: error: not a semantic map: {exc}\n")
            return 1
        text = self_model_rdfxml(urdf, classes, iri, with_world=True, out_dir=out.parent)
    out.write_text(text, encoding="utf-8")
    print(f"wrote {out}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
