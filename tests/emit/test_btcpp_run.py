"""The emitted XML in the real BehaviorTree.CPP (behaviortreepy binds it).

Every primitive of the `<TreeNodesModel>` is registered as a stateful
action that runs for a random number of ticks, and nothing else is: the
control flow, including the synchronisation of orders that are not
series-parallel, is BT.CPP's own builtins. behaviortreepy 0.1.4 registers
Python actions without ports, so the primitives' port attributes are dropped
before loading; the control flow is what is tested here. Each run must end in
SUCCESS and respect every ordering; unordered steps that share no resource
must overlap in some run.
"""
from __future__ import annotations

import itertools
import random
import xml.etree.ElementTree as ET

import pytest
from hypothesis import given, settings

from recompile.compiler.emit.btcpp_xml import tree_xml
from recompile.compiler.ir import local_name
from recompile.compiler.primitives import conflicts
from support import BUNDLED, CORPUS_RECIPES, corpus_search_path, des, partial_orders, plan_, recipe, serve_a_drink, step

bt = pytest.importorskip("behaviortreepy")

MAX_TICKS = 10_000


def factory_xml(text: str) -> tuple[str, list[str]]:
    """The XML without the primitives' ports (see the module docstring), and the primitives' IDs."""
    root = ET.fromstring(text)
    ids = sorted(m.get("ID") for m in root.find("TreeNodesModel"))
    for e in root.iter():
        if e.tag in ids:
            for k in [k for k in e.attrib if k != "name"]:
                del e.attrib[k]
    return ET.tostring(root, encoding="unicode"), ids


def run_btcpp(text: str, seed: int, durations: dict[str, int] | None = None, default: int | None = None):
    """Tick the tree in BT.CPP to the end: (status, {step path: [start, end)} in ticks).
    A step lasts `durations[path]` ticks, else `default`, else a random 1 to 4."""
    rng = random.Random(seed)
    xml, ids = factory_xml(text)
    clock = [0]
    spans: dict[str, list[int]] = {}
    left: dict[int, int] = {}

    def start(node):
        path = node.full_path()
        assert path not in spans, f"{path} ran twice"
        spans[path] = [clock[0], -1]
        left[node.uid()] = (durations or {}).get(path) or default or rng.randint(1, 4)
        return bt.NodeStatus.RUNNING

    def running(node):
        left[node.uid()] -= 1
        if left[node.uid()] > 0:
            return bt.NodeStatus.RUNNING
        spans[node.full_path()][1] = clock[0]
        return bt.NodeStatus.SUCCESS

    def halted(node):
        spans[node.full_path()][1] = clock[0]

    factory = bt.BehaviorTreeFactory()
    for node_id in ids:
        factory.register_simple_stateful_action(node_id, start, running, halted)
    tree = factory.create_tree_from_text(xml)
    status = tree.tick_exactly_once()
    while status == bt.NodeStatus.RUNNING and clock[0] < MAX_TICKS:
        clock[0] += 1
        status = tree.tick_exactly_once()
    return status, spans


def interval(spans, path: str) -> tuple[int, int]:
    """A step's first start and last end; a sub-recipe step's over all its leaves."""
    inside = [v for p, v in spans.items() if p == path or p.startswith(path + "/")]
    assert inside, f"step {path} never ran"
    return min(s for s, _ in inside), max(e for _, e in inside)


def orderings(plan, prefix: str = ""):
    """Every stated ordering of the recipe and its sub-recipes, as (before, after) step paths."""
    path = {s.step.iri: (f"{prefix}/{s.name}" if prefix else s.name) for s in plan.steps}
    for o in plan.recipe.orderings:
        yield path[o.before], path[o.after]
    for s in plan.steps:
        if s.recipe is not None:
            yield from orderings(s.recipe, path[s.step.iri])


def check_run(plan, text: str, seed: int, durations=None, default=None):
    status, spans = run_btcpp(text, seed, durations, default)
    assert status == bt.NodeStatus.SUCCESS, f"seed {seed}: {status}"
    for a, b in orderings(plan):
        assert interval(spans, a)[1] <= interval(spans, b)[0], f"seed {seed}: {b} started before {a} ended"
    return spans


def overlap(spans, a: str, b: str) -> bool:
    (sa, ea), (sb, eb) = interval(spans, a), interval(spans, b)
    return sa < eb and sb < ea


def test_the_bundled_recipe_runs_in_btcpp(cli):
    res = cli(str(BUNDLED), "--emit", "xml")
    assert res.status == 0, res.err
    from recompile.session import Options, Session

    plan = Session(Options.of(str(BUNDLED))).plan
    for seed in range(5):
        spans = check_run(plan, res.out, seed)
    assert sorted(spans) == sorted(s.path for s in _leaves(plan))


def _leaves(plan):
    for s in plan.steps:
        if s.recipe is not None:
            yield from _leaves(s.recipe)
        else:
            yield s


@pytest.mark.parametrize("path", CORPUS_RECIPES)
def test_every_corpus_recipe_that_compiles_runs_in_btcpp(corpus, cli, path):
    res = cli(str(corpus / path), "--emit", "xml", *corpus_search_path(corpus))
    if res.status != 0:
        pytest.skip(f"{path} does not compile")
    from recompile.session import Options, Session

    session = Session(Options.of(str(corpus / path), search_path=corpus_search_path(corpus)[1::2]))
    for seed in range(3):
        check_run(session.plan, res.out, seed)


def test_an_n_shape_synchronises_through_builtins_only():
    # a<c, b<c, b<d, with resources: arm, base, none, gripper
    n_shape = recipe("N", [step("a", "reach", [des("toLocation", "a")]), step("b", "move", [des("toLocation", "b")]),
                           step("c", "wait"), step("d", "open_gripper")], [("a", "c"), ("b", "c"), ("b", "d")])
    plan, _ = plan_(n_shape)
    text = tree_xml(plan)
    assert [m.get("ID") for m in ET.fromstring(text).find("TreeNodesModel")] == \
        ["MoveBase", "OpenGripper", "Reach", "Wait"]
    for seed in range(20):
        check_run(plan, text, seed)
    # d waits for b only: with a long a, d runs while a does
    spans = check_run(plan, text, 0, durations={"a": 20}, default=1)
    assert overlap(spans, "a", "d")


@settings(max_examples=40, deadline=None)
@given(partial_orders(resources=True))
def test_random_orders_run_in_btcpp_and_no_order_is_added(example):
    r, _ = example
    plan, _ = plan_(r)
    text = tree_xml(plan)
    names = [s.name for s in plan.steps]
    res = {s.name: s.resources for s in plan.steps}
    effective = {(local_name(o.before), local_name(o.after)) for o in r.orderings} | \
        {(a, b) for a, b, _ in plan.added}
    for seed in range(3):
        spans = check_run(plan, text, seed)
        for a, b in effective:
            assert interval(spans, a)[1] <= interval(spans, b)[0]
    after = {n: {b for a, b in effective if a == n} for n in names}  # the closure of the effective order
    for _ in names:
        for n in names:
            after[n] |= {c for b in after[n] for c in after[b]}
    big = 4 * len(names) + 4
    for a, b in itertools.combinations(names, 2):
        if b in after[a] or a in after[b] or conflicts(res[a], res[b]):
            continue
        spans = check_run(plan, text, 0, durations={a: big, b: big}, default=1)
        assert overlap(spans, a, b), f"unordered {a} and {b} never overlap"


def test_the_serve_a_drink_of_the_tests_runs_in_btcpp():
    plan, _ = plan_(serve_a_drink())
    for seed in range(3):
        check_run(plan, tree_xml(plan), seed)
