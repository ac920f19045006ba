"""Matching a session's recipe against a robot, in the world of the session.

The compiler's srdl/ matches values (a requirement tree, a self-model, the
knowledge: srdl/match.py) and explains a Match (srdl/feasibility.py). What
it is matched with is the session's: the recipe's ontology and what was
downloaded for it, the map of an explicit `--world` with the bodies the
recipe's objects bind to, and the knowledge base, asked for what is missing
(downloads.py). Each function here computes once per session and robot and
keeps its result in the session's `matched` (session.py `Matched`).
"""
from __future__ import annotations

from typing import TYPE_CHECKING

from .compiler.srdl.body import Problem, problems, report as report_body
from .compiler.srdl.feasibility import Evaluation, Requirements, report
from .compiler.srdl.match import Match, match
from .compiler.srdl.model import Knowledge, SelfModel
from .compiler.srdl.requirements import collect, map_references
from .compiler.srdl.sources import gather
from .downloads import look_elsewhere

if TYPE_CHECKING:
    from .session import Session


def match_knowledge(session: Session, robot: SelfModel) -> Knowledge:
    """The robot's knowledge plus the recipe's (see srdl/sources.py for the
    list). With `--world MAP` the robot is in that world: its map is the
    robot's knowledge too, and the recipe's objects are the world's bodies
    they bind to (compiler/world.py), whose classes and wholes matching then
    knows."""
    maps = tuple(map_references(session.matched_recipe))
    own = [] if session.from_xml else [session.ontology]  # a BT.CPP XML has no ontology
    loaded = [*own, *session.downloads.supplied]  # and what was downloaded for it
    world = _world_of_run(session)
    if world is not None:
        loaded.append(world[0])
    options = session.options.input
    recipe_side = gather(loaded, options.search_path, session.reporter,
                         extra_iris=maps, near=options.path, cache=session.knowledge_cache)
    if world is not None:
        recipe_side = recipe_side.merged(Knowledge(bound=world[1]))
    return (robot.knowledge or Knowledge()).merged(recipe_side)


def _world_of_run(session: Session):
    """(the map's front-end Ontology, recipe object -> bound body) of an explicit
    `--world`, or None. The map is read as the run reads it (Session.world)."""
    if not session.options.match.world or session.from_xml:
        return None
    bindings = session.world_bindings
    return session.world_ontology, {iri: b.body for iri, b in sorted(bindings.items()) if b.body is not None}


def evaluate(session: Session, robot: SelfModel | None = None) -> Evaluation:
    """The requirement tree of the session's recipe and, with a robot
    (`robot`, else --robot), the match; computed once per session and robot.
    A robot that lacks something is matched again when the knowledge base
    brought knowledge for it (downloads.py, with --kb and --download)."""
    robot = robot if robot is not None else session.robot
    cached = session.matched.evaluation
    if cached is not None and cached[0] is robot:
        return cached[1]
    recipe = session.matched_recipe
    if robot is not None:
        knowledge = match_knowledge(session, robot)
        tree = collect(recipe, knowledge)
        m = match(tree, robot, knowledge)
        if not m.feasible and look_elsewhere(session, m):
            knowledge = match_knowledge(session, robot)
            tree = collect(recipe, knowledge)
            m = match(tree, robot, knowledge)
        result = Evaluation(tree, m, knowledge)
    else:
        options = session.options.input
        knowledge = gather([] if session.from_xml else [session.ontology], options.search_path, session.reporter,
                           near=options.path, cache=session.knowledge_cache)
        result = Evaluation(collect(recipe, knowledge), None, knowledge)
    session.matched.evaluation = (robot, result)
    return result


def check_feasibility(session: Session, robot: SelfModel | None = None) -> Match:
    """Match the session's recipe against `robot` (default: --robot); report
    every gap (srdl/feasibility.py), naming what the knowledge base offers for
    it; check the robot's devices and body parts; return the Match.

    Reports only once per session and robot however often it is called.
    Does not raise on gaps: the caller decides (`session.reporter.check()`).
    Raises ValueError without a robot."""
    robot = robot if robot is not None else session.robot
    if robot is None:
        raise ValueError("check_feasibility needs a robot (--robot)")
    tree, m, knowledge = evaluate(session, robot)
    if not any(r is robot for r in session.matched.reported):
        session.matched.reported.append(robot)
        report(m, tree, robot, knowledge, session.reporter, session.downloads.elsewhere)
    check_body(session, robot)
    return m


def check_body(session: Session, robot: SelfModel, world=None) -> tuple[Problem, ...]:
    """The recipe's devices and body parts against `robot` (srdl/body.py):
    reported once per session and robot, with the world of the run when it
    is known; returns the problems found."""
    done = session.matched.body_checked
    key = (robot.iri, robot.path)
    if key not in done:
        knowledge = evaluate(session, robot).knowledge
        done[key] = problems(session.matched_recipe, robot, knowledge, world)
        report_body(done[key], session.reporter)
    return done[key]


def requirements(session: Session) -> Requirements:
    """What `--emit requirements` prints: every step's requirements and, with
    --robot, the match (its gaps reported first) and the devices and body
    parts the robot lacks."""
    if session.options.match.robot is not None:
        check_feasibility(session)  # reports the gaps; the listing shows the whole match
    tree, m, knowledge = evaluate(session)
    body = tuple(p.missing for p in check_body(session, session.robot) if p.severity == "error") if m is not None else ()
    return Requirements(tree, m, knowledge, body)
