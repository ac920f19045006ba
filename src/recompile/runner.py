"""`recompile FILE --run`: compile, check and match against the robot that runs, tick.

The driver above both layers: it takes the tree and the world description
from the session (the compiler side), checks before any backend exists that
the simulation performs every primitive the tree uses (their declarations
say: compiler/plan.py's refuse_unsimulated, unless --dry-run) and that the
robot that runs has the steps' devices and body parts and can hold what
they grasp (compiler/srdl/body.py, compiler/grasping.py), picks the backend
(the dry run, or the PyBullet simulation) and hands both to the runtime's
tick loop (runtime/run.py).
"""
from __future__ import annotations

import sys
from pathlib import Path

from recompile.runtime import sim
from recompile.runtime.dryrun import DryRunBackend
from recompile.runtime.robots import URDF_PATH
from recompile.runtime.run import refuse_abstract, run_tree

from .compiler.diagnostics import Abort, Reporter
from .compiler.emit.articulation import articulation_models
from .compiler.grasping import check_grasps, gripper_of_urdf
from .compiler.plan import refuse_unsimulated
from .compiler.srdl import selfmodel_for_sim
from .compiler.world_choice import check_objects, recipe_objects

from .session import Session, is_urdf


def run_session(session: Session, out=None, after=None) -> int:
    """Compile, refuse abstract steps, primitives the simulation does not perform (unless --dry-run)
    and what the robot cannot do, match, run; the exit status (0 or 1).
    Progress lines and the summary go to `out` (default: standard output); `after(backend)`, when
    given, is called once the run has ended, before the backend closes (what it observed is still
    there: the experiment reads what was learned)."""
    tree = session.tree
    if refuse_abstract(tree.root, session.reporter):
        return 1
    if not session.options.run.dry_run and refuse_unsimulated(session.plan, session.reporter):
        return 1
    if not _physically_possible(session):
        return 1
    try:
        backend = make_backend(session)
    except ImportError as exc:
        session.reporter.error("E0406", f"the simulation backend is not available: {exc}",
                               notes=("use --dry-run to run without physics",))
        return 1
    try:
        if not _feasible(session, backend):
            return 1
        status = run_tree(tree, backend, session.reporter, out)
        if after is not None:
            after(backend)
        return status
    finally:
        close = getattr(backend, "close", None)
        if close is not None:
            close()


def make_backend(session: Session):
    """The dry-run backend with --dry-run, else the PyBullet simulation in the
    session's world (a bad world, picture target or URDF is a diagnostic and
    `Abort`)."""
    opts = session.options.run
    if opts.dry_run:
        return DryRunBackend()

    from recompile.runtime.sim.record import announcement  # numpy and the recorder: not for a dry run

    sim.prepare(opts.snapshot, opts.record, session.reporter)
    world = session.world
    if not session.from_xml:  # a BT.CPP XML names no recipe objects of its own
        world = _bound_world(session, check_objects)  # before the robot moves
    choice = session.world_choice
    if choice.reason is not None:  # the one line saying which map runs, and why
        sys.stdout.write(f"world: {choice.path}: {choice.reason}\n")
    if opts.record:
        sys.stdout.write(announcement(opts.record) + "\n")
    return sim.make_backend(world, session.reporter, robot=session.run_urdf, gui=opts.gui,
                            subclasses=_recipe_subclasses(session), snapshot=opts.snapshot, record=opts.record,
                            door_opening=door_opening(session), perturbation=opts.perturbation)


COMPLIANT = "http://knowrob.org/kb/recompile-srdl.owl#CompliantDoorOpeningCapability"


def door_opening(session: Session):
    """How the robot that runs opens doors (runtime/learning/doors.py), from what it is
    and what it knows. A robot described by an SRDL `--robot` that knows an
    articulation model of a class (an object model with a hinge, downloaded from
    the knowledge base with --download) follows the modelled arc, unless it is
    told to learn (`learn=True`: the compliant one pulls and learns again); one
    that asserts the compliant capability and knows no model pulls and follows,
    learning the joint; any other robot, the simulated one of a URDF above all,
    opens along the simulator's own joint (ground truth, as it perceives
    everything). None: that default."""
    from recompile.runtime.learning.doors import DoorOpening  # numpy: not for a dry run

    from .compiler.object_reader import read_models  # rdflib, for the downloaded models' graphs

    robot_file = session.options.match.robot
    if robot_file is None or is_urdf(robot_file):
        return None
    compliant = COMPLIANT in session.robot.capabilities
    if compliant and session.options.run.learn:
        return DoorOpening("compliant")

    models: dict = {}
    for ontology in session.downloads.supplied:  # what --download brought (feasibility has run before the backend)
        for cls, hinge in sorted(articulation_models(read_models(ontology, Reporter())).items()):
            models.setdefault(cls, hinge)
    if models:  # what another robot learned is used: learning it again would only make a copy
        return DoorOpening("model", models)
    return DoorOpening("compliant") if compliant else None


def _bound_world(session: Session, check_objects):
    """The world with the recipe's objects bound to its bodies (compiler/world_choice.py),
    by what the recipe's graph states of them."""
    from .compiler.semantic_map import stated_types  # rdflib: the drivers load without it

    graph = session.ontology.graph
    return check_objects(session.recipe, session.world, session.reporter,
                         stated_types(graph, recipe_objects(session.recipe)), _recipe_subclasses(session),
                         {str(ns): prefix for prefix, ns in graph.namespaces()})


def _recipe_subclasses(session: Session) -> dict[str, frozenset[str]]:
    """The class ancestry of the recipe's ontology, for grounding class designators."""
    from .compiler.semantic_map import subclass_index  # rdflib: the drivers load without it

    if session.from_xml:  # a BT.CPP XML has no ontology
        return {}
    try:
        return subclass_index(session.ontology.graph)
    except Abort:
        return {}


def _physically_possible(session: Session) -> bool:
    """Before any backend exists (the robot never moves): the robot that will run
    (the bundled URDF, `--robot X.urdf`, or an SRDL `--robot`) has the devices and
    body parts the steps use (compiler/srdl/body.py), and its gripper can hold
    what they grasp in the world of the run (compiler/grasping.py). The dry run
    is checked so too: it stands for the run."""
    from .matching import check_body  # rdflib (capability knowledge): the drivers load without it

    world = session.world
    urdf = str(Path(session.run_urdf or URDF_PATH).resolve())
    robot_file = session.options.match.robot
    if robot_file is not None and not is_urdf(robot_file):
        robot = session.robot
    else:
        try:
            robot = selfmodel_for_sim(urdf, world.object_classes(), world.iri, cache=session.knowledge_cache)
        except (ValueError, OSError):  # a URDF the simulation refuses itself, located (E0706)
            robot = None
    if robot is not None:
        check_body(session, robot, world)
    check_grasps(session.plan, world, gripper_of_urdf(urdf), session.reporter, _recipe_subclasses(session))
    return not session.reporter.has_errors


def _feasible(session: Session, backend) -> bool:
    """Match the recipe against the robot before the first tick.

    An SRDL `--robot` is matched as it is. Otherwise the robot that runs is
    the simulated one (the bundled URDF or `--robot X.urdf`): it perceives its
    world through ground truth, so its self-model offers a recognition model
    for every class of object in the world and the world's own map (see
    compiler/srdl/urdf.py). The dry run matches nothing unless `--robot`
    names a self-model. A BT.CPP XML is matched as the recipe it reads back
    as (Session.matched_recipe), so that emitting a tree is no way around the check.
    """
    robot_file = session.options.match.robot
    if robot_file is not None and not is_urdf(robot_file):
        session.robot  # a robot file that cannot be read is bad input (Abort); its gaps are a refusal
        match = session.check_feasibility()
        return bool(match.feasible) and not session.reporter.has_errors
    if session.options.run.dry_run:
        return True
    world_map = getattr(getattr(backend.world, "map", None), "iri", None)
    robot = selfmodel_for_sim(backend.spec.urdf_path, backend.object_classes(), world_map,
                              cache=session.knowledge_cache)
    match = session.check_feasibility(robot)
    return bool(match.feasible) and not session.reporter.has_errors
