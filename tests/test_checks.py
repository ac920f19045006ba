"""Checks on hand-written Manchester recipes: exit status, code, message and
the line:column of the offending individual or restriction."""
from __future__ import annotations

import textwrap

import pytest

HEADER = """\
Prefix: : <http://example.org/r#>
Prefix: knowrob: <http://knowrob.org/kb/knowrob.owl#>
Ontology: <http://example.org/r>
    Import: <http://knowrob.org/kb/knowrob.owl>
"""


def recipe_text(steps, orders, extra="", name="R", more_axioms=""):
    """A recipe `name` with the given step names and (constraint, before, after) triples."""
    axioms = ["knowrob:Action"] + [f"knowrob:subAction some :{s}" for s in steps]
    axioms += [f"knowrob:orderingConstraints value :{o}" for o, _, _ in orders]
    if more_axioms:
        axioms.append(more_axioms)
    out = [HEADER, f"Class: :{name}\n    SubClassOf:\n        " + ",\n        ".join(axioms) + "\n"]
    for o, before, after in orders:
        facts = []
        if before:
            facts.append(f"knowrob:occursBeforeInOrdering :{before}")
        if after:
            facts.append(f"knowrob:occursAfterInOrdering :{after}")
        out.append(f"Individual: :{o}\n    Types: knowrob:PartialOrdering-Strict\n"
                   + (f"    Facts: {', '.join(facts)}\n" if facts else ""))
    for s in steps:
        out.append(f"Class: :{s}\n    SubClassOf: knowrob:Reaching\n")
    out.append(textwrap.dedent(extra))
    return "\n".join(out)


def at(text: str, needle: str, nth: int = 1) -> str:
    """LINE:COL of the nth occurrence of needle."""
    pos = -1
    for _ in range(nth):
        pos = text.index(needle, pos + 1)
    line = text.count("\n", 0, pos) + 1
    col = pos - (text.rfind("\n", 0, pos) + 1) + 1
    return f"{line}:{col}"


@pytest.fixture
def compile_text(tmp_path, cli):
    def run(text, *args):
        path = tmp_path / "recipe.omn"
        path.write_text(text)
        return str(path), cli(str(path), "--emit", "json", *args)
    return run


def test_valid_recipe_compiles(compile_text):
    text = recipe_text(["A", "B", "C"], [("O1", "A", "B"), ("O2", "B", "C")])
    path, res = compile_text(text)
    assert res.status == 0, res.err
    assert res.err == ""
    assert '"name": "R"' in res.out


def test_cycle_reports_one_shortest_cycle_in_order(compile_text):
    # A -> B -> C -> A, and a longer way round A -> B -> D -> C -> A
    text = recipe_text(["A", "B", "C", "D", "E"],
                       [("O1", "A", "B"), ("O2", "B", "C"), ("O3", "C", "A"), ("O4", "B", "D"), ("O5", "D", "C"),
                        ("O6", "A", "E")])
    path, res = compile_text(text)
    assert res.status == 1 and res.out == ""
    errors = [line for line in res.err.splitlines() if ": error: " in line]
    assert errors == [f"{path}:{at(text, ':O1', 2)}: error: the ordering of R has a cycle: A -> B -> C -> A [E0214]"]
    # every constraint on the cycle is shown where it is written
    assert f"{path}:{at(text, ':O2', 2)}: note: B before C (O2)" in res.err
    assert f"{path}:{at(text, ':O3', 2)}: note: C before A (O3)" in res.err


def test_two_separate_cycles_are_both_reported(compile_text):
    text = recipe_text(["A", "B", "C", "D"], [("O1", "A", "B"), ("O2", "B", "A"), ("O3", "C", "D"), ("O4", "D", "C")])
    path, res = compile_text(text)
    assert res.status == 1
    assert res.err.count("[E0214]") == 2
    assert "cycle: A -> B -> A" in res.err and "cycle: C -> D -> C" in res.err


def test_ordering_names_a_non_step_with_did_you_mean(compile_text):
    text = recipe_text(["MoveBase", "Grasp"], [("O1", "MoveBse", "Grasp")])
    path, res = compile_text(text)
    assert res.status == 1
    assert f"{path}:{at(text, ':O1', 2)}: error: ordering constraint O1 names MoveBse, which is not a step of R [E0211]" in res.err
    assert "= did you mean MoveBase?" in res.err


def test_ordering_names_a_superclass_of_a_step(compile_text):
    # the ordering names knowrob:Reaching; step A is a Reaching
    text = recipe_text(["A", "B"], [("O1", "A", "B")]).replace(
        "knowrob:occursAfterInOrdering :B", "knowrob:occursAfterInOrdering knowrob:Reaching")
    path, res = compile_text(text)
    assert res.status == 1
    assert "names Reaching, which is not a step of R [E0211]" in res.err
    assert "= did you mean A? it is a subclass of Reaching" in res.err


def test_ordering_names_a_subclass_of_a_step(compile_text):
    text = recipe_text(["A", "B"], [("O1", "A", "Special")], extra="""
        Class: :Special
            SubClassOf: :B
        """)
    path, res = compile_text(text)
    assert res.status == 1
    assert "= did you mean B? Special is a subclass of it" in res.err


def test_ordering_without_after(compile_text):
    text = recipe_text(["A", "B"], [("O1", "A", None)])
    path, res = compile_text(text)
    assert res.status == 1
    assert f"{path}:{at(text, ':O1', 2)}: error: ordering constraint O1 of R has no occursAfterInOrdering [E0212]" in res.err


def test_an_ordering_never_described_is_a_warning_and_ignored(compile_text):
    # KnowRob's own recipes keep `orderingConstraints value X` after X was deleted.
    text = recipe_text(["A", "B"], [("O1", "A", "B"), ("O2", None, None)])
    text = text.replace("Individual: :O2\n    Types: knowrob:PartialOrdering-Strict\n", "")
    assert "Individual: :O2" not in text
    path, res = compile_text(text)
    assert res.status == 0, res.err
    assert (f"{path}:{at(text, ':O2')}: warning: ordering constraint O2 of R "
            "is referenced but never described") in res.err and "[W0216]" in res.err
    import json
    assert [(o["before"].rsplit("#")[1], o["after"].rsplit("#")[1])
            for o in json.loads(res.out)["recipe"]["orderings"]] == [("A", "B")]


def test_an_ordering_with_neither_step_is_a_warning(compile_text):
    text = recipe_text(["A", "B"], [("O1", None, None)])
    path, res = compile_text(text)
    assert res.status == 0, res.err
    assert f"{path}:{at(text, ':O1', 2)}: warning: ordering constraint O1 of R is referenced" in res.err


def test_werror_makes_every_warning_an_error(compile_text):
    text = recipe_text(["A", "B"], [("O1", None, None)])
    for flag in ("-Werror", "--strict"):
        path, res = compile_text(text, flag)
        assert res.status == 1 and res.out == ""
        assert f"{path}:{at(text, ':O1', 2)}: error: ordering constraint O1 of R is referenced" in res.err
        assert "[W0216]" in res.err and "= a warning, made an error by -Werror" in res.err


def test_step_ordered_before_itself(compile_text):
    text = recipe_text(["A", "B"], [("O1", "A", "A")])
    path, res = compile_text(text)
    assert res.status == 1
    assert f"{path}:{at(text, ':O1', 2)}: error: step A is ordered before itself by O1 [E0213]" in res.err
    assert "[E0214]" not in res.err  # not also reported as a cycle


def test_ordering_with_two_befores(compile_text):
    text = recipe_text(["A", "B", "C"], [("O1", "A", "C")]).replace(
        "knowrob:occursBeforeInOrdering :A", "knowrob:occursBeforeInOrdering :A, knowrob:occursBeforeInOrdering :B")
    path, res = compile_text(text)
    assert res.status == 1
    assert f"{path}:{at(text, ':O1', 2)}: error: ordering constraint O1 has 2 occursBeforeInOrdering values (A, B)" in res.err
    assert "[E0206]" in res.err


def test_redundant_constraints_are_notes_with_verbose(compile_text):
    text = recipe_text(["A", "B", "C"], [("O1", "A", "B"), ("O2", "B", "C"), ("O3", "A", "C")])
    path, res = compile_text(text)
    assert res.status == 0 and "N0215" not in res.err
    path, res = compile_text(text, "-v")
    assert res.status == 0
    assert (f"{path}:{at(text, ':O3', 2)}: note: O3 (A before C) is implied by the other constraints of R [N0215]"
            in res.err)
    assert res.err.count("[N0215]") == 1


REQUIRING = """
    Class: :Fetching
        SubClassOf: knowrob:Action, knowrob:objectActedOn some knowrob:DrinkingBottle
    Class: :FetchBottle
        SubClassOf: :Fetching
    Class: :FetchBottle1
        SubClassOf: :Fetching, knowrob:objectActedOn value :bottle1
    Individual: :bottle1
        Types: knowrob:DrinkingBottle
    """


def test_missing_required_parameter(compile_text):
    text = recipe_text(["FetchBottle", "FetchBottle1"], [], extra=REQUIRING)
    path, res = compile_text(text)
    assert res.status == 1
    errors = [line for line in res.err.splitlines() if ": error: " in line]
    assert errors == [
        f"{path}:{at(text, 'knowrob:subAction some :FetchBottle')}: error: step FetchBottle does not give "
        "objectActedOn, which Fetching requires (objectActedOn some DrinkingBottle) [E0220]"]
    # and where the requirement is stated
    assert f"{path}:{at(text, 'knowrob:objectActedOn some knowrob:DrinkingBottle')}: note: Fetching requires it here" in res.err


def test_required_parameter_given_by_a_subproperty(compile_text):
    text = recipe_text(["FetchBottle"], [], extra=REQUIRING + """
    ObjectProperty: :grasped
        SubPropertyOf: knowrob:objectActedOn
    Class: :FetchBottle
        SubClassOf: :grasped value :bottle1
    """)
    path, res = compile_text(text)
    assert res.status == 0, res.err


def test_unknown_class_from_unresolved_import_is_a_warning(compile_text):
    text = recipe_text(["A"], []).replace("Import: <http://knowrob.org/kb/knowrob.owl>",
                                          "Import: <http://example.org/missing.owl>").replace(
        "SubClassOf: knowrob:Reaching", "SubClassOf: <http://example.org/missing.owl#Lifting>")
    path, res = compile_text(text)
    assert res.status == 0
    assert ("warning: class <http://example.org/missing.owl#Lifting> of step A is not defined in the loaded "
            "ontologies, so the parameters it requires are not checked [W0221]") in res.err


def test_recipe_containing_itself(compile_text):
    text = HEADER + """
Class: :Outer
    SubClassOf: knowrob:subAction some :Inner
Class: :Inner
    SubClassOf: knowrob:subAction some :Innermost
Class: :Innermost
    SubClassOf: knowrob:subAction some :Inner
"""
    path, res = compile_text(text)
    assert res.status == 1
    assert (f"{path}:{at(text, 'knowrob:subAction some :Inner', 3)}: error: recipe Inner contains itself: "
            "Inner -> Innermost -> Inner [E0202]") in res.err


def test_recipe_containing_itself_directly(compile_text):
    text = HEADER + "\nClass: :Loop\n    SubClassOf: knowrob:subAction some :Loop\n"
    path, res = compile_text(text)
    assert res.status == 1
    assert "error: recipe Loop contains itself: Loop -> Loop [E0202]" in res.err


def test_several_candidates_need_recipe_flag(compile_text):
    text = HEADER + """
Class: :First
    SubClassOf: knowrob:subAction some knowrob:Reaching
Class: :Second
    SubClassOf: knowrob:subAction some knowrob:Reaching
"""
    path, res = compile_text(text)
    assert res.status == 1
    assert f"{path}:{at(text, ':First')}: error: 2 recipes could be compiled: First, Second [E0203]" in res.err
    assert f"{path}:{at(text, ':Second')}: note: recipe Second" in res.err
    assert "--recipe" in res.err
    path, res = compile_text(text, "--recipe", "Second")
    assert res.status == 0 and '"name": "Second"' in res.out
    path, res = compile_text(text, "--recipe", "Secnd")
    assert res.status == 1
    assert "error: no recipe named Secnd [E0204]" in res.err and "did you mean Second?" in res.err


def test_no_recipe(compile_text):
    path, res = compile_text(HEADER + "\nClass: :Nothing\n    SubClassOf: knowrob:Action\n")
    assert res.status == 1
    assert f"{path}:1:1: error: no recipe here" in res.err and "[E0201]" in res.err


def test_anonymous_step_resolution_rule(compile_text):
    text = HEADER + """
Class: :R
    SubClassOf: knowrob:subAction some :A,
        knowrob:subAction some (knowrob:Reaching and (knowrob:toLocation value :p)),
        knowrob:orderingConstraints value :O1
Individual: :O1
    Facts: knowrob:occursBeforeInOrdering :A, knowrob:occursAfterInOrdering :ReachP
Individual: :p
    Types: knowrob:Point3D
Class: :A
    SubClassOf: knowrob:Reaching
"""
    path, res = compile_text(text)
    assert res.status == 0, res.err
    assert "[W0205]" in res.err and "name ReachP, which is not a step" in res.err
    assert '"iri": "http://example.org/r#ReachP"' in res.out


def test_two_anonymous_steps_are_not_guessed(compile_text):
    text = HEADER + """
Class: :R
    SubClassOf: knowrob:subAction some (knowrob:Reaching and (knowrob:toLocation value :p)),
        knowrob:subAction some (knowrob:Reaching and (knowrob:toLocation value :q)),
        knowrob:orderingConstraints value :O1
Individual: :O1
    Facts: knowrob:occursBeforeInOrdering :ReachP, knowrob:occursAfterInOrdering :ReachQ
"""
    path, res = compile_text(text)
    assert res.status == 1
    assert "names ReachP, which is not a step of R [E0211]" in res.err
    assert "steps of R: Reaching, Reaching-2" in res.err  # the generated names


def test_duplicate_constraint_is_a_note_with_verbose(compile_text):
    text = recipe_text(["A", "B"], [("O1", "A", "B"), ("O2", "A", "B")])
    path, res = compile_text(text, "-v")
    assert res.status == 0
    assert f"{path}:{at(text, ':O2', 2)}: note: O2 (A before B) states the same pair as O1 [N0215]" in res.err


@pytest.mark.parametrize("number", ['"NaN"^^xsd:double', '"INF"^^xsd:double', '"-INF"^^xsd:float'])
def test_a_non_finite_number_parameter_is_an_error_at_its_place(compile_text, number):
    extra = f"""
    Prefix: xsd: <http://www.w3.org/2001/XMLSchema#>
    DataProperty: :distance
    Class: :B
        SubClassOf: knowrob:Reaching, :distance value {number}
    """
    text = recipe_text(["A"], [], more_axioms="knowrob:subAction some :B")
    text = text.replace("Ontology:", "Prefix: xsd: <http://www.w3.org/2001/XMLSchema#>\nOntology:", 1)
    text += textwrap.dedent(extra).replace("Prefix: xsd: <http://www.w3.org/2001/XMLSchema#>\n", "")
    path, res = compile_text(text)
    assert res.status == 1, res.err
    assert f"{path}:{at(text, ':distance value')}: error: step B: distance is not a finite number" in res.err
