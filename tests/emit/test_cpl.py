"""The CRAM Plan Language emitter (compiler/emit/cpl.py)."""
from __future__ import annotations

import re

from recompile.compiler.emit.cpl import kebab, plan_cpl
from support import bundled_output, check_golden, des, plan_, recipe, serve_a_drink, step

K = "http://knowrob.org/kb/knowrob.owl#"


def read(text: str) -> list:
    """A small Lisp reader: comments, strings, quote/backquote/comma; raises on imbalance."""
    text = re.sub(r";[^\n]*", "", text)
    tokens = re.findall(r'"(?:\\.|[^"\\])*"|[()]|[\'`,]|[^\s()\'`,"]+', text)
    pos = 0

    def form():
        nonlocal pos
        tok = tokens[pos]
        pos += 1
        if tok == "(":
            out = []
            while tokens[pos] != ")":
                out.append(form())
            pos += 1
            return out
        if tok == ")":
            raise SyntaxError("unexpected )")
        if tok in ("'", "`", ","):
            return [tok, form()]
        return tok

    forms = []
    while pos < len(tokens):
        forms.append(form())
    return forms


def cpl_of(r) -> str:
    return plan_cpl(plan_(r)[0])


def find(forms, head):
    """Every list in `forms` whose first element is `head`, depth first."""
    out = []
    for f in forms if isinstance(forms, list) else []:
        if isinstance(f, list):
            if f and f[0] == head:
                out.append(f)
            out.extend(find(f, head))
    return out


def test_kebab_case_names():
    assert kebab("robotPose-grasping1") == "robot-pose-grasping-1"
    assert kebab("ServeADrink") == "serve-a-drink"
    assert kebab("GraspObjectWithRightGripper") == "grasp-object-with-right-gripper"


def test_serve_a_drink_is_a_top_level_plan_with_designators_and_locations():
    forms = read(cpl_of(serve_a_drink()))
    top, goal = forms
    assert top[:2] == ["def-top-level-plan", "serve-a-drink"]
    assert goal[:2] == ["def-goal", ["achieve", ["grasp-bottle"]]]
    binds = dict((b[0], b[1]) for b in find(forms, "with-designators")[0][1])
    assert binds["robot-pose-grasping-1"] == ["location", ["`", [["in-reach-of", [",", "bottle-1"]]]]]
    assert binds["handover-object"][0] == "action"
    locs = [f[1] for f in find(forms, "at-location")]
    assert locs == [["robot-pose-grasping-1"], ["robot-pose-handover-1"]]
    # the steps after a move_base run at its location
    assert find(forms, "at-location")[1][2:] == [["perform", "handover-object"],
                                                ["perform", "open-gripper-for-handover"]]
    assert ["achieve", ["'", ["grasp-bottle"]]] in find(forms, "at-location")[0]


def test_every_performed_action_is_bound():
    forms = read(cpl_of(serve_a_drink()))
    for plan in forms:
        bound = {b[0] for w in find(plan, "with-designators") for b in w[1]}
        for p in find(plan, "perform"):
            assert p[1] in bound


def test_parallel_blocks_are_par_and_n_shapes_partial_orders():
    par = read(cpl_of(recipe("P", [step("A", "move", [des("toLocation", "x")]), step("B"), step("C")],
                             [("B", "C")])))
    [block] = find(par, "par")
    assert ["seq", ["perform", "b"], ["perform", "c"]] in block
    n = read(cpl_of(recipe("N", [step(x) for x in "abcd"], [("a", "c"), ("b", "c"), ("b", "d")])))
    [po] = find(n, "partial-order")
    assert [f for f in po if f[0] == ":order"] == [[":order", "a", "c"], [":order", "b", "c"], [":order", "b", "d"]]
    assert sorted(t[1] for t in po[1]) == ["a", "b", "c", "d"]


def test_abstract_steps_are_flagged():
    text = cpl_of(recipe("R", [step("Juggle", "unknown")]))
    assert "; abstract: no primitive performs Juggle" in text
    read(text)


def test_golden_cpl_of_serve_a_drink(cli):
    text = bundled_output(cli, "cpl")
    read(text)
    check_golden("serve_a_drink.cpl", text)
