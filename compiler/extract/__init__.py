"""Extraction: the merged graph -> the recipe IR (compiler/ir.py).

`extract_recipe(ontology, reporter, name=None)` picks the recipe to compile
and builds it with its sub-recipes. Which recipe: among the recipe classes
the input file itself defines, the one no other of them uses as a step;
`--recipe NAME` (local name, prefixed name or full IRI) picks any loaded
recipe instead. Nothing after this stage needs rdflib.

The graph reading is in graph.py, the IR building in recipe.py.
"""
from __future__ import annotations

import difflib
from typing import Any, Callable, Iterable

from rdflib import OWL, RDFS, URIRef

from ..diagnostics import Abort, Reporter, Span
from ..frontend import subjects_of
from ..ir import Recipe, local_name
from .graph import defined_here
from .recipe import RecipeBuilder

__all__ = ["extract_recipe", "recipe_classes", "recipe_steps", "top_recipes", "RecipeBuilder"]


def recipe_classes(builder: RecipeBuilder, graph, subjects=None) -> list[URIRef]:
    """Named classes of `graph` (or among `subjects`) that state steps of their own, sorted."""
    if subjects is None:
        subjects = subjects_of(graph, (RDFS.subClassOf, OWL.equivalentClass))
    return sorted((s for s in subjects if isinstance(s, URIRef) and builder.is_recipe(s)), key=str)


def extract_recipe(ontology, reporter: Reporter, name: str | None = None, view=None) -> Recipe:
    """The recipe `name` (or the file's one top-level recipe) of `ontology`;
    `view`: an OwlView of its graph to share with the checks (made if None)."""
    builder = RecipeBuilder(ontology, reporter, view)
    try:
        own = recipe_classes(builder, None, defined_here(ontology))
        if name is not None:
            root = _named(builder, ontology, reporter, own, name)
        else:
            root = _root(builder, ontology, reporter, own)
        recipe = builder.recipe(root)
    finally:
        _report_local_names(builder, reporter)
    if recipe is None:
        raise Abort()
    return recipe


def _report_local_names(builder: RecipeBuilder, reporter: Reporter) -> None:
    view = builder.view
    seen: set = set()
    for role, expected, found in sorted(view.by_local_name, key=lambda t: (str(t[2]), t[0])):
        if found in seen:
            continue
        seen.add(found)
        users = list(view.g.subjects(OWL.onProperty, found)) + [s for s, _ in view.g.subject_objects(found)]
        where = sorted((builder.span(u) for u in users), key=lambda s: (s.path, s.line, s.col))
        reporter.warning(
            "W0207", f"<{found}> is not <{expected}>; treating it as that by its local name",
            where[0] if where else builder.span(found),
            notes=(f"declare it `SubPropertyOf: {view.name(URIRef(expected))}` to say so",))


def recipe_steps(builder: RecipeBuilder, recipe: URIRef) -> set[URIRef]:
    """The classes `recipe`'s steps name (a step resolved through an
    equivalent class names that class too)."""
    used: set[URIRef] = set()
    for s in builder.raw(recipe).steps:
        used.update(s.named)
        if s.resolved_from is not None:
            used.add(s.resolved_from)
    return used


def top_recipes(recipes: list, steps_of: Callable[[Any], Iterable]) -> list:
    """The file's top recipes: those of `recipes` that no other of them uses as a
    step (`steps_of(r)`: what recipe r uses), in their order; [] when they all
    are steps of one another (a cycle, which building reports)."""
    used = {s for r in recipes for s in steps_of(r) or ()}
    return [r for r in recipes if r not in used]


def _root(builder: RecipeBuilder, ontology, reporter: Reporter, own: list[URIRef]) -> URIRef:
    if not own:
        reporter.error("E0201", "no recipe here: no class states `subAction some ...` restrictions of its own",
                       Span(ontology.path, 1, 1),
                       notes=("a recipe is a class with `SubClassOf: knowrob:subAction some STEP`",))
        raise Abort()
    roots = top_recipes(own, lambda r: recipe_steps(builder, r))
    if not roots:
        # every recipe is a step of another: they contain each other; building
        # the first reports the chain (E0202).
        return own[0]
    if len(roots) > 1:
        reporter.error(
            "E0203", f"{len(roots)} recipes could be compiled: {', '.join(local_name(str(r)) for r in roots)}",
            builder.span(roots[0]),
            related=tuple((builder.span(r), f"recipe {local_name(str(r))}") for r in roots[1:]),
            notes=(f"pick one with --recipe NAME (e.g. --recipe {local_name(str(roots[0]))})",))
        raise Abort()
    return roots[0]


def _named(builder: RecipeBuilder, ontology, reporter: Reporter, own: list[URIRef], name: str) -> URIRef:
    everything = recipe_classes(builder, ontology.graph)
    view = builder.view

    def matches(c: URIRef) -> bool:
        return name in (str(c), local_name(str(c)), view.name(c), f"<{c}>")

    for pool in (own, everything):
        found = [c for c in pool if matches(c)]
        if len(found) == 1:
            return found[0]
        if len(found) > 1:
            reporter.error("E0204", f"--recipe {name} is ambiguous: {', '.join(str(c) for c in found)}",
                           builder.span(found[0]), notes=("give the full IRI",))
            raise Abort()
    names = sorted({local_name(str(c)) for c in own or everything})
    close = difflib.get_close_matches(name, names, n=1)
    notes = [f"did you mean {close[0]}?"] if close else []
    notes.append("recipes here: " + (", ".join(names) if names else "none"))
    reporter.error("E0204", f"no recipe named {name}", Span(ontology.path, 1, 1), notes=tuple(notes))
    raise Abort()
