"""Extraction (compiler/extract/): recipe shapes, inheritance, hierarchy, and
the same IR whatever the syntax, the order of frames and PYTHONHASHSEED."""
from __future__ import annotations

import json
import os
import random
import re
import subprocess
import sys
from pathlib import Path

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from recompile.compiler.checks import check_recipe
from recompile.compiler.diagnostics import Abort, Reporter
from recompile.compiler.extract import extract_recipe, top_recipes
from recompile.compiler.frontend import load
from recompile.compiler.ir import local_name, to_data

ROOT = Path(__file__).resolve().parent.parent
K = "http://knowrob.org/kb/knowrob.owl#"
EX = "http://example.org/r#"

HEADER = """\
Prefix: : <http://example.org/r#>
Prefix: knowrob: <http://knowrob.org/kb/knowrob.owl#>
Prefix: srdl2cap: <http://knowrob.org/kb/srdl2-cap.owl#>
Ontology: <http://example.org/r>
    Import: <http://knowrob.org/kb/knowrob.owl>
"""


def extract_text(tmp_path, text, suffix=".omn", name=None, check=True):
    path = tmp_path / f"recipe{suffix}"
    path.write_text(text)
    rep = Reporter(verbose=True)
    onto = load(str(path), [], rep)
    recipe = extract_recipe(onto, rep, name=name)
    if check:
        check_recipe(recipe, onto, rep)
    return recipe, rep


def test_three_shapes_of_steps(tmp_path):
    # SubClassOf a restriction, inside an intersection, and EquivalentTo
    text = HEADER + """
Class: :ViaSubClass
    SubClassOf: knowrob:Action, knowrob:subAction some knowrob:Reaching
Class: :ViaIntersection
    SubClassOf: knowrob:Action and (knowrob:subAction some knowrob:Reaching) and (knowrob:subAction some :ViaSubClass)
Class: :ViaEquivalent
    EquivalentTo: knowrob:Action and (knowrob:subEvents some :ViaIntersection)
"""
    recipe, rep = extract_text(tmp_path, text)
    assert recipe.name == "ViaEquivalent"
    (step,) = recipe.steps
    assert step.name == "ViaIntersection"
    assert sorted(s.name for s in step.recipe.steps) == ["Reaching", "ViaSubClass"]
    deep = step.recipe.step(EX + "ViaSubClass")
    assert [s.name for s in deep.recipe.steps] == ["Reaching"]  # three levels


def test_subproperties_of_subaction_and_ordering_by_declaration(tmp_path):
    text = HEADER + """
ObjectProperty: :firstDo
    SubPropertyOf: knowrob:subAction
ObjectProperty: :myOrder
    SubPropertyOf: knowrob:orderingConstraints
ObjectProperty: :myBefore
    SubPropertyOf: knowrob:occursBeforeInOrdering
ObjectProperty: :myAfter
    SubPropertyOf: knowrob:occursAfterInOrdering
Class: :R
    SubClassOf: :firstDo some :A, knowrob:subAction some :B, :myOrder value :O
Individual: :O
    Facts: :myBefore :B, :myAfter :A
Class: :A
    SubClassOf: knowrob:Reaching
Class: :B
    SubClassOf: knowrob:Reaching
"""
    recipe, rep = extract_text(tmp_path, text)
    assert not [d for d in rep.diagnostics if d.severity != "note"]
    assert [(local_name(o.before), local_name(o.after)) for o in recipe.orderings] == [("B", "A")]


def test_parameters_and_requirements_are_inherited_nearest_first(tmp_path):
    text = HEADER + """
Class: :Reach
    SubClassOf: knowrob:Reaching, knowrob:bodyPartsUsed value :arm,
        srdl2cap:dependsOnCapability some srdl2cap:ArmMotionCapability
Class: :ReachHigh
    SubClassOf: :Reach, knowrob:toLocation value :high
Class: :R
    SubClassOf: knowrob:subAction some :ReachHigh
Individual: :arm
    Types: knowrob:HolderGripper
Individual: :high
    Types: knowrob:Point3D
    Facts: knowrob:aboveOf :table
"""
    recipe, rep = extract_text(tmp_path, text)
    (step,) = recipe.steps
    assert [(local_name(d.role), local_name(d.value), local_name(d.origin)) for d in step.parameters] == [
        ("toLocation", "high", "ReachHigh"), ("bodyPartsUsed", "arm", "Reach")]
    high = step.parameters[0]
    assert high.kind == "individual" and high.restriction == "value"
    assert high.types == (K + "Point3D",) and high.facts == ((K + "aboveOf", EX + "table"),)
    assert [(local_name(r.property), local_name(r.target), local_name(r.origin)) for r in step.requirements] == [
        ("dependsOnCapability", "ArmMotionCapability", "Reach")]
    assert step.ancestors[:3] == (EX + "Reach", K + "Reaching", K + "VoluntaryBodyMovement")
    assert step.action_classes == (EX + "Reach",)


def test_designator_kinds(tmp_path):
    text = HEADER + """
DataProperty: :speed
Class: :R
    SubClassOf: knowrob:subAction some :S
Class: :S
    SubClassOf: knowrob:Reaching,
        knowrob:objectActedOn some knowrob:DrinkingBottle,
        knowrob:toLocation some (knowrob:Point3D and (knowrob:aboveOf value :bed)),
        knowrob:deviceUsed min 2 knowrob:HolderGripper,
        :speed value 0.5
"""
    recipe, rep = extract_text(tmp_path, text)
    got = {local_name(d.role): (d.kind, d.restriction, d.value, d.count) for d in recipe.steps[0].parameters}
    assert got["objectActedOn"] == ("class", "some", K + "DrinkingBottle", None)
    assert got["toLocation"] == ("expression", "some",
                                 "knowrob:Point3D and (knowrob:aboveOf value <http://example.org/r#bed>)", None)
    assert got["deviceUsed"] == ("class", "min", K + "HolderGripper", 2)
    assert got["speed"][:3] == ("literal", "value", "0.5")


def test_inherited_steps_do_not_make_a_recipe(tmp_path):
    # knowrob:PuttingSomethingSomewhere has sub-actions in knowrob.owl; a step
    # specialising it is still one step
    text = HEADER + """
Class: :Put
    SubClassOf: knowrob:subAction some :Fetch, knowrob:subAction some :Place
Class: :Fetch
    SubClassOf: knowrob:subAction some knowrob:Reaching
Class: :Place
    SubClassOf: :Fetch
"""
    recipe, rep = extract_text(tmp_path, text)
    step = {s.name: s for s in recipe.steps}
    assert step["Fetch"].recipe is not None and step["Place"].recipe is None


def test_rdfxml_and_manchester_give_the_same_ir(tmp_path):
    n, edges = 4, [(0, 1), (1, 3), (0, 2)]
    a, _ = extract_text(tmp_path, manchester(n, edges), ".omn", check=False)
    b, _ = extract_text(tmp_path, rdfxml(n, edges), ".owl", check=False)
    assert strip_spans(to_data(a)) == strip_spans(to_data(b))


# --- random orders, as Manchester and as RDF/XML ------------------------------


def manchester(n, edges):
    out = [HEADER, "Class: :R\n    SubClassOf: knowrob:Action"]
    out += [f",\n        knowrob:subAction some :S{i}" for i in range(n)]
    out += [f",\n        knowrob:orderingConstraints value :O{k}" for k in range(len(edges))]
    out.append("\n")
    for k, (a, b) in enumerate(edges):
        out.append(f"Individual: :O{k}\n    Types: knowrob:PartialOrdering-Strict\n"
                   f"    Facts: knowrob:occursBeforeInOrdering :S{a}, knowrob:occursAfterInOrdering :S{b}\n")
    for i in range(n):
        out.append(f"Class: :S{i}\n    SubClassOf: knowrob:Reaching\n")
    return "".join(out)


def rdfxml(n, edges):
    parts = ['<?xml version="1.0"?>\n<rdf:RDF xmlns:rdf="http://www.w3.org/1999/02/22-rdf-syntax-ns#" '
             'xmlns:rdfs="http://www.w3.org/2000/01/rdf-schema#" xmlns:owl="http://www.w3.org/2002/07/owl#" '
             'xmlns:knowrob="http://ias.cs.tum.edu/kb/knowrob.owl#" xml:base="http://example.org/r">\n'
             '<owl:Ontology rdf:about="http://example.org/r">'
             '<owl:imports rdf:resource="http://ias.cs.tum.edu/kb/knowrob.owl"/></owl:Ontology>\n'
             '<owl:Class rdf:about="#R"><rdfs:subClassOf rdf:resource="http://ias.cs.tum.edu/kb/knowrob.owl#Action"/>'
             '<rdfs:subClassOf><owl:Class><owl:intersectionOf rdf:parseType="Collection">\n']
    for i in range(n):
        parts.append(f'<owl:Restriction><owl:onProperty rdf:resource="http://ias.cs.tum.edu/kb/knowrob.owl#subAction"/>'
                     f'<owl:someValuesFrom rdf:resource="#S{i}"/></owl:Restriction>\n')
    for k in range(len(edges)):
        parts.append('<owl:Restriction><owl:onProperty rdf:resource="http://ias.cs.tum.edu/kb/knowrob.owl#'
                     f'orderingConstraints"/><owl:hasValue rdf:resource="#O{k}"/></owl:Restriction>\n')
    parts.append("</owl:intersectionOf></owl:Class></rdfs:subClassOf></owl:Class>\n")
    for k, (a, b) in enumerate(edges):
        parts.append(f'<knowrob:PartialOrdering-Strict rdf:about="#O{k}"><knowrob:occursBeforeInOrdering '
                     f'rdf:resource="#S{a}"/><knowrob:occursAfterInOrdering rdf:resource="#S{b}"/>'
                     "</knowrob:PartialOrdering-Strict>\n")
    for i in range(n):
        parts.append(f'<owl:Class rdf:about="#S{i}"><rdfs:subClassOf '
                     'rdf:resource="http://ias.cs.tum.edu/kb/knowrob.owl#Reaching"/></owl:Class>\n')
    parts.append("</rdf:RDF>\n")
    return "".join(parts)


def strip_spans(data):
    if isinstance(data, dict):
        return {k: strip_spans(v) for k, v in data.items() if k != "span"}
    if isinstance(data, list):
        return [strip_spans(v) for v in data]
    return data


def has_cycle(n, edges):
    succ = {i: {b for a, b in edges if a == i} for i in range(n)}
    state = {}

    def visit(v):
        state[v] = 1
        for w in succ[v]:
            if state.get(w) == 1 or (w not in state and visit(w)):
                return True
        state[v] = 2
        return False

    return any(v not in state and visit(v) for v in range(n))


@st.composite
def orders(draw, acyclic: bool):
    n = draw(st.integers(1, 7))
    if acyclic:
        perm = draw(st.permutations(list(range(n))))
        pairs = [(perm[i], perm[j]) for i in range(n) for j in range(i + 1, n)]
        edges = draw(st.lists(st.sampled_from(pairs), max_size=10, unique=True)) if pairs else []
    else:
        edges = draw(st.lists(st.tuples(st.integers(0, n - 1), st.integers(0, n - 1)), max_size=10, unique=True))
    return n, edges


def run_order(tmp_path, fmt, n, edges):
    text = manchester(n, edges) if fmt == "omn" else rdfxml(n, edges)
    try:
        recipe, rep = extract_text(tmp_path, text, "." + fmt)
    except Abort:  # pragma: no cover - extraction itself should not stop
        raise AssertionError("extraction aborted")
    return recipe, rep


@pytest.mark.slow
@pytest.mark.parametrize("fmt", ["omn", "owl"])
@settings(max_examples=25)
@given(graph=orders(acyclic=False))
def test_every_cycle_is_found_with_a_real_witness(tmp_path_factory, fmt, graph):
    n, edges = graph
    recipe, rep = run_order(tmp_path_factory.mktemp("g"), fmt, n, edges)
    errors = [d for d in rep.diagnostics if d.severity == "error"]
    loops = {(a, b) for a, b in edges if a == b}
    proper = [(a, b) for a, b in edges if a != b]
    assert len([d for d in errors if d.code == "E0213"]) == len(loops)
    cycles = [d for d in errors if d.code == "E0214"]
    assert bool(cycles) == has_cycle(n, proper)
    for d in cycles:
        names = d.message.split(": ", 1)[1].split(" -> ")
        assert names[0] == names[-1]
        steps = [int(x[1:]) for x in names]
        assert all((steps[i], steps[i + 1]) in set(edges) for i in range(len(steps) - 1))
        assert len(d.related) == len(steps) - 2  # every other constraint on the cycle is located


@pytest.mark.slow
@pytest.mark.parametrize("fmt", ["omn", "owl"])
@settings(max_examples=25)
@given(graph=orders(acyclic=True))
def test_no_acyclic_order_is_rejected(tmp_path_factory, fmt, graph):
    n, edges = graph
    recipe, rep = run_order(tmp_path_factory.mktemp("g"), fmt, n, edges)
    assert not rep.has_errors, rep.render()
    got = sorted((int(local_name(o.before)[1:]), int(local_name(o.after)[1:])) for o in recipe.orderings)
    assert got == sorted(edges)
    assert len(recipe.steps) == n
    # the order the IR carries is the input's: same closure, and an SP tree
    # exactly when it is N-free
    from recompile.compiler import order

    index = {s.iri: i for i, s in enumerate(recipe.steps)}
    ir_edges = [(index[o.before], index[o.after]) for o in recipe.orderings]
    relabel = {index[EX + f"S{i}"]: i for i in range(n)}
    closure = {(relabel[a], relabel[b]) for a, r in enumerate(order.closure(n, ir_edges))
               for b in range(n) if (r >> b) & 1}
    expected = {(a, b) for a, r in enumerate(order.closure(n, edges)) for b in range(n) if (r >> b) & 1}
    assert closure == expected
    tree = order.series_parallel(n, ir_edges)
    assert (tree is None) == (order.find_n(n, ir_edges) is not None)
    if tree is not None:
        assert {(relabel[a], relabel[b]) for a, b in tree.pairs()} == expected


# --- determinism ----------------------------------------------------------------

EXTRACT = """
import sys
from recompile.compiler.diagnostics import Reporter
from recompile.compiler.extract import extract_recipe
from recompile.compiler.frontend import load
from recompile.compiler.ir import to_json
rep = Reporter()
print(to_json(extract_recipe(load(sys.argv[1], sys.argv[2:], rep), rep)), end="")
"""


def extract_in_subprocess(path, seed, *search):
    env = dict(os.environ, PYTHONHASHSEED=str(seed), PYTHONPATH=str(ROOT))
    proc = subprocess.run([sys.executable, "-c", EXTRACT, str(path), *map(str, search)], cwd=ROOT, env=env,
                          capture_output=True, text=True, check=True)
    return proc.stdout


def shuffle_frames(text, seed):
    head, *frames = re.split(r"\n(?=(?:Class|Individual|ObjectProperty):)", text)
    random.Random(seed).shuffle(frames)
    return head + "\n" + "\n".join(frames) + "\n"


def test_ir_is_identical_whatever_the_frame_order_and_hash_seed(tmp_path):
    source = (ROOT / "recipes/serve_a_drink.owl").read_text()
    original = tmp_path / "original.owl"
    original.write_text(source)
    first = extract_in_subprocess(original, 0)
    assert extract_in_subprocess(original, 4242) == first  # byte-identical, spans included
    for seed in (1, 2):
        shuffled = tmp_path / f"shuffled{seed}.owl"
        shuffled.write_text(shuffle_frames(source, seed))
        assert shuffled.read_text() != source
        other = extract_in_subprocess(shuffled, seed * 77)
        assert strip_spans(json.loads(other)) == strip_spans(json.loads(first).copy())
        assert json.loads(other)["recipe"]["steps"][0]["span"]["path"].endswith(shuffled.name)


def test_rdfxml_ir_is_identical_across_hash_seeds(corpus):
    owl = corpus / "roboearth/re_ontology/owl"
    assert extract_in_subprocess(owl / "serve_drink.owl", 1, owl) == extract_in_subprocess(owl / "serve_drink.owl", 99, owl)


# --- the bundled recipe -----------------------------------------------------------

MAP = "http://www.roboearth.org/kb/map_hospital_room.owl#"
SAD = "http://www.roboearth.org/kb/serve_a_drink.owl#"


def test_bundled_serve_a_drink_needs_no_corpus(cli):
    res = cli(str(ROOT / "recipes/serve_a_drink.owl"), "--emit", "json", "-v")
    assert res.status == 0 and res.err == ""  # the bundled KnowRob base resolves the import
    from recompile.compiler.ir import from_json

    recipe = from_json(res.out)
    chain = ["MoveBaseToCabinet", "OpenCabinetDoor", "MoveBaseToGraspPose", "GraspBottle", "MoveBaseToHandoverPose",
             "HandoverObject", "OpenGripperForHandover"]
    by_name = {s.name: s for s in recipe.steps}
    assert sorted(by_name) == sorted(chain)
    assert sorted((local_name(o.before), local_name(o.after)) for o in recipe.orderings) == sorted(zip(chain, chain[1:]))
    grasp = by_name["GraspBottle"].recipe
    assert [s.name for s in sorted(grasp.steps, key=lambda s: s.name)] == [
        "CloseGripperForGrasping", "LiftObjectToApproachPose", "OpenGripperForGrasping", "ReachForObjectPose",
        "ReachToApproachPose", "ReachToParkingPose"]
    assert len(grasp.orderings) == 5
    door = by_name["OpenCabinetDoor"]
    (obj,) = [d for d in door.parameters if local_name(d.role) == "objectActedOn"]
    assert obj.value == MAP + "door1" and obj.types == (K + "Door",)
    assert (K + "hingedTo", MAP + "cabinet1") in obj.facts
    assert door.ancestors[:3] == (K + "OpeningADoor", K + "OpeningAContainerArtifact", K + "OpeningSomething")
    (pose,) = by_name["MoveBaseToGraspPose"].parameters
    assert pose.value == SAD + "robotPose-grasping1" and pose.facts == ((K + "inReachOf", MAP + "bottle1"),)


def test_bundled_recipe_uses_the_real_map_iris(corpus):
    from rdflib import Graph

    real = Graph().parse(corpus / "roboearth/re_ontology/owl/map_hospital_room.owl", format="xml")
    subjects = {str(s) for s in real.subjects()}
    text = (ROOT / "recipes/serve_a_drink.owl").read_text()
    used = {MAP + m for m in re.findall(r"\bmap:([\w-]+)", text)}
    assert used == {MAP + x for x in ("bottle1", "bed1", "cabinet1", "door1")}
    assert used <= subjects


def test_knowrob_base_agrees_with_the_real_knowrob(corpus):
    # every class of the bundled base has the superclasses the real KnowRob gives it
    from rdflib import RDFS, Graph, URIRef

    real = Graph().parse(corpus / "knowrob@a1773154/knowrob_common/owl/knowrob.owl", format="xml")
    rep = Reporter()
    base = load(str(ROOT / "ontology/knowrob-base.omn"), [], rep)
    assert not rep.has_errors
    classes = sorted({s for s in base.own.subjects(RDFS.subClassOf, None) if str(s).startswith(K)})
    assert len(classes) > 80
    for c in classes:
        mine = {o for o in base.own.objects(c, RDFS.subClassOf) if isinstance(o, URIRef)}
        theirs = {o for o in real.objects(c, RDFS.subClassOf) if isinstance(o, URIRef) and str(o).startswith(K)}
        assert mine == theirs, c


def test_anonymous_ordering_individual_is_named_by_content(tmp_path):
    text = HEADER + """
Class: :R
    SubClassOf: knowrob:subAction some :A, knowrob:subAction some :B,
        knowrob:orderingConstraints value _:o1
Individual: _:o1
    Facts: knowrob:occursBeforeInOrdering :A, knowrob:occursAfterInOrdering :B
Class: :A
    SubClassOf: knowrob:Reaching
Class: :B
    SubClassOf: knowrob:Reaching
"""
    recipe, rep = extract_text(tmp_path, text)
    (o,) = recipe.orderings
    assert (o.before, o.after, o.constraint) == (EX + "A", EX + "B", "[A before B]")


def test_the_top_recipes_are_those_no_other_uses_as_a_step():
    # the one rule, for the compiler (E0203 when several) and the knowledge base's entries and index
    steps = {"Serve": {"Grasp", "Move"}, "Grasp": {"Reach"}, "Tidy": set()}
    assert top_recipes(["Grasp", "Serve", "Tidy"], steps.get) == ["Serve", "Tidy"]
    assert top_recipes(["A", "B"], {"A": {"B"}, "B": {"A"}}.get) == []  # a cycle: building reports it
