"""Requirements of a recipe: stated, inherited, recognition models, maps, sub-recipes."""
from __future__ import annotations

from recompile.compiler.diagnostics import Reporter, Span
from recompile.compiler.ir import Designator, Recipe, Requirement, Step
from recompile.compiler.srdl.model import CAP, COMP, KNOWROB, MAP, ClassExpr, Dependency, Knowledge
from recompile.compiler.srdl.requirements import collect, dependencies, map_references
from recompile.compiler.srdl.sources import bundled_knowledge

K = KNOWROB
EX = "http://example.org/r.owl#"
MAPNS = "http://www.roboearth.org/kb/map_hospital_room.owl#"


def step(name, ancestors=(), params=(), requirements=(), recipe=None):
    return Step(EX + name, name, None, ancestors[:1], tuple(ancestors), tuple(params), tuple(requirements),
                (), recipe, Span("r.owl", 10, 3))


def recipe(name, steps, ancestors=(), params=()):
    return Recipe(EX + name, name, None, ancestors[:1], tuple(ancestors), tuple(steps), (), (), tuple(params),
                  Span("r.owl", 1, 1))


def needs_of(tree, name):
    entry = next(e for e in tree.entries if e.name == name)
    return sorted((n.kind, n.target.named_classes(), n.origin) for n in entry.needs)


def test_requirements_inherited_from_any_ancestor():
    k = bundled_knowledge(Reporter())
    # Reaching is two levels up: every subclass of Reaching needs ArmMotionCapability.
    r = recipe("R", [step("ReachHigh", (EX + "ReachingUp", K + "Reaching", K + "Action"))])
    tree = collect(r, k)
    assert needs_of(tree, "ReachHigh") == [("capability", (CAP + "ArmMotionCapability",), K + "Reaching")]
    assert needs_of(tree, "R") == []


def test_stated_requirements_and_any_dependson_subproperty():
    k = Knowledge(parents={EX + "special": ()}).merged(bundled_knowledge(Reporter()))
    req = Requirement(COMP + "dependsOnComponent", COMP + "ArmComponent", EX + "Wave", Span("r.owl", 4, 5))
    # A property the ontology declares below srdl2:dependsOn counts too (decided by its target).
    extra = Dependency("auto", EX + "needsPart", ClassExpr.named(CAP + "GripperMotionCapability"), EX + "Wave")
    k = k.merged(Knowledge(dependencies={EX + "Wave": (extra,)}))
    tree = collect(recipe("R", [step("Wave", (EX + "Wave",), requirements=[req])]), k)
    assert needs_of(tree, "Wave") == [("capability", (CAP + "GripperMotionCapability",), EX + "Wave"),
                                      ("component", (COMP + "ArmComponent",), EX + "Wave")]
    entry = next(e for e in tree.entries if e.name == "Wave")
    assert next(n for n in entry.needs if n.kind == "component").span == Span("r.owl", 4, 5)


def test_recognition_models_for_objects_acted_on():
    k = bundled_knowledge(Reporter())
    bottle = Designator(K + "objectActedOn", "individual", MAPNS + "bottle1", "value", (K + "DrinkingBottle",))
    cup = Designator(K + "objectActedOn", "class", K + "Cup", "some", (K + "Cup",))
    where = Designator(K + "toLocation", "class", K + "Place", "some", (K + "Place",))
    tree = collect(recipe("R", [step("Grab", (K + "Reaching",), [bottle, cup, where])]), k)
    entry = next(e for e in tree.entries if e.name == "Grab")
    rec = sorted((n.target.named_classes(), n.subject) for n in entry.needs if n.kind == "recognition")
    assert rec == [((K + "Cup",), K + "Cup"), ((K + "DrinkingBottle",), MAPNS + "bottle1")]


def test_environment_map_the_recipe_refers_to():
    k = bundled_knowledge(Reporter())
    pose = Designator(K + "toLocation", "individual", EX + "pose1", "value", (K + "Point2D",),
                      ((K + "inReachOf", MAPNS + "bed1"),))
    tree = collect(recipe("R", [step("Go", (K + "Translation-LocationChange",), [pose])]), k)
    top = tree.entries[0]
    assert top.is_recipe and [(n.kind, n.target, n.subject) for n in top.needs] == \
        [("map", ClassExpr.named(MAP), "http://www.roboearth.org/kb/map_hospital_room.owl")]
    assert map_references(recipe("R", [step("Go", (), [pose])])) == \
        {"http://www.roboearth.org/kb/map_hospital_room.owl": [MAPNS + "bed1"]}
    # Individuals of the recipe's own namespace or of the vocabularies are no map.
    own = Designator(K + "toLocation", "individual", EX + "pose2", "value", (), ((K + "inReachOf", K + "Thing"),))
    assert map_references(recipe("R", [step("Go", (), [own])])) == {}


def test_sub_recipes_are_walked_with_their_path():
    k = bundled_knowledge(Reporter())
    inner = recipe("Grasp", [step("Close", (K + "ClosingAGripper",)), step("Reach", (K + "Reaching",))])
    outer = recipe("Serve", [step("Grasp", (K + "GraspingSomething",), recipe=inner),
                             step("Go", (K + "Translation-LocationChange",))], ancestors=(K + "CarryingWhileLocomoting",))
    tree = collect(outer, k)
    assert [(e.name, e.path) for e in tree.entries] == [("Serve", ()), ("Grasp", ("Serve",)), ("Close", ("Serve", "Grasp")),
                                                       ("Reach", ("Serve", "Grasp")), ("Go", ("Serve",))]
    assert needs_of(tree, "Serve") == [("capability", (CAP + "BaseMotionCapability",), K + "CarryingWhileLocomoting")]
    assert needs_of(tree, "Close") == [("capability", (CAP + "GripperMotionCapability",), K + "ClosingAGripper")]


def test_closure_over_capability_dependencies():
    k = bundled_knowledge(Reporter())
    deps = dependencies("capability", ClassExpr.named(CAP + "GraspingCapability"), k)
    # inherited from ObjectManipulationCapability
    assert sorted(d.target.iri for d in deps) == [CAP + "ArmMotionCapability", CAP + "GripperMotionCapability",
                                                  CAP + "ObjectRecognitionCapability"]
    assert {d.origin for d in deps} == {CAP + "ObjectManipulationCapability"}


def test_corpus_serve_drink_requirements(corpus):
    from recompile.session import Options, Session
    from recompile.compiler.extract import extract_recipe
    from recompile.matching import evaluate

    s = Session(Options.of(str(corpus / "knowrob/knowrob_actions/owl/serve_drink.owl"), search_path=[str(corpus)]))
    s.__dict__["recipe"] = extract_recipe(s.ontology, s.reporter)
    tree, match, knowledge = evaluate(s)
    assert match is None
    names = [e.name for e in tree.entries]
    assert names[0] == "ServeADrink" and len(names) == 1 + 5 + 6
    reaching = [e.name for e in tree.entries
                if ("capability", (CAP + "ArmMotionCapability",), K + "Reaching") in needs_of(tree, e.name)]
    assert reaching == ["LiftObjectToApproachPose", "ReachForObjectPose", "ReachToApproachPose",
                        "ReachToParkingPose", "HandoverObject"]
    assert ("map", (MAP,), None) in needs_of(tree, "ServeADrink")
