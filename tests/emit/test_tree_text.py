"""`--emit tree` (compiler/emit/tree_text.py): the tree of a Plan as text."""
from __future__ import annotations

import py_trees
from hypothesis import given, settings

from recompile.compiler.emit import leaves
from recompile.compiler.emit.bt import tree_of
from recompile.compiler.emit.tree_text import render_tree
from support import BUNDLED, T, bundled_output, check_golden, des, partial_orders, plan_, recipe, serve_a_drink, step


def behaviours_text(root) -> str:
    """The same text, made from the py_trees behaviours emit/bt.py builds
    (recipe roots are the composites named after a step, not "Sequence" or
    "Parallel"; here every sub-recipe is named as its step is)."""
    lines: list[str] = []

    def label(node, top):
        if isinstance(node, leaves.PrimitiveAction):
            args = " ".join(f"{r}={','.join(d.value.rsplit('#', 1)[-1] for d in ds)}"
                            for r, ds in node.defaults.items())
            res = f" [{' '.join(node.resources)}]" if node.resources else ""
            return f"--> {node.name}: {node.primitive}{' ' + args if args else ''}{res}"
        if isinstance(node, leaves.AbstractAction):
            return f"--> {node.name}: ABSTRACT ({node.action_class.rsplit('#', 1)[-1]})"
        if isinstance(node, leaves.WaitForFlag):
            return f"... wait until {node.flag}"
        if isinstance(node, leaves.SetFlags):
            return f"::: {node.name}"
        if isinstance(node, leaves.SimTimeout):
            return f"-^- {node.name}: Timeout {node.seconds:g} s"
        if isinstance(node, py_trees.decorators.Retry):
            return f"-^- {node.name}: Retry x{node.num_failures}"
        kind = "[=] " if isinstance(node, py_trees.composites.Parallel) else "[-] "
        recipe_root = top or node.name not in ("Sequence", "Parallel")
        return kind + node.name + ("  (recipe)" if recipe_root else "")

    def walk(node, prefix, last, top):
        lines.append(label(node, top) if top else prefix + ("└── " if last else "├── ") + label(node, top))
        inner = "" if top else prefix + ("    " if last else "│   ")
        for i, child in enumerate(node.children):
            walk(child, inner, i == len(node.children) - 1, False)

    walk(root, "", True, True)
    return "\n".join(lines) + "\n"


def test_series_parallel_orders_nest_sequence_and_parallel():
    # A ; (B || (C ; D)) ; E
    r = recipe("R", [step(x) for x in "ABCDE"], [("A", "B"), ("A", "C"), ("C", "D"), ("B", "E"), ("D", "E")])
    assert render_tree(plan_(r)[0]) == (
        "[-] R  (recipe)\n"
        "├── --> A: wait\n"
        "├── [=] Parallel\n"
        "│   ├── --> B: wait\n"
        "│   └── [-] Sequence\n"
        "│       ├── --> C: wait\n"
        "│       └── --> D: wait\n"
        "└── --> E: wait\n")


def test_an_n_shaped_order_shows_its_chains_and_wait():
    text = render_tree(plan_(recipe("N", [step(x) for x in "abcd"], [("a", "c"), ("b", "c"), ("b", "d")]))[0])
    assert text == ("[-] N  (recipe)\n"
                    "├── ::: done_b := false\n"
                    "└── [=] Parallel\n"
                    "    ├── [-] Sequence\n"
                    "    │   ├── --> a: wait\n"
                    "    │   ├── ... wait until done_b\n"
                    "    │   └── --> c: wait\n"
                    "    └── [-] Sequence\n"
                    "        ├── --> b: wait\n"
                    "        ├── ::: done_b := true\n"
                    "        └── --> d: wait\n")


def test_decorators_and_abstract_actions_are_shown():
    r = recipe("R", [step("Go", "move", [des("toLocation", "x"), des("timeout", "30", kind="literal")]),
                     step("Try", "reach", [des("toLocation", "y"), des("attempts", "4", kind="literal")]),
                     step("Look", "wait", hints=[(T + "attempts", "2")]), step("Bake", "bake")])
    text = render_tree(plan_(r)[0])
    assert "-^- Go: Timeout 30 s" in text and "-^- Try: Retry x4" in text and "-^- Look: Retry x2" in text
    assert "--> Bake: ABSTRACT (Bake)" in text
    assert "timeout=" not in text and "attempts=" not in text  # directives, not designators


def test_a_sub_recipe_named_otherwise_than_its_step_says_so():
    inner = recipe("Grasp", [step("A")])
    text = render_tree(plan_(recipe("R", [step("First", "serve", recipe=inner)]))[0])
    assert "└── [-] First  (recipe Grasp)\n" in text


def test_the_text_shows_the_nodes_the_py_trees_emitter_builds_for_the_same_plan():
    plan, _ = plan_(serve_a_drink())
    assert render_tree(plan) == behaviours_text(tree_of(plan).root)


@settings(max_examples=60)
@given(partial_orders(resources=True))
def test_on_random_orders_the_text_and_the_py_trees_tree_agree(example):
    plan, _ = plan_(example[0])
    assert render_tree(plan) == behaviours_text(tree_of(plan).root)


def test_text_is_deterministic_and_free_of_ids():
    a = render_tree(plan_(serve_a_drink())[0])
    b = render_tree(plan_(serve_a_drink())[0])
    assert a == b and "0x" not in a and "uuid" not in a


def test_golden_tree_text_of_serve_a_drink(cli):
    check_golden("serve_a_drink.tree.txt", bundled_output(cli, "tree"))


def test_compiling_without_emit_prints_the_tree_and_diagnostics_only(cli):
    res = cli(str(BUNDLED))
    assert res.status == 0
    assert res.out == bundled_output(cli, "tree")
