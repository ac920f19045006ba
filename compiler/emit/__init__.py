"""Emitters: every `--emit FORMAT` is one function `fn(session) -> str | bytes`.

The table names modules lazily so that converting a file never imports
py_trees, and nothing here imports pybullet. Each entry also says whether
its output is of a recipe, which `--robot` must then be able to perform.
"""
from __future__ import annotations

import importlib
from dataclasses import dataclass


@dataclass(frozen=True)
class Emitter:
    """`target` is "module:function"; `matches` is True when the output is of
    a recipe (so a `--robot` is matched against it first), False when it
    prints a file or a robot as it is; `formats` are the `--format` values
    it takes (none: `--format` is refused); `summary` is its line in `--help`."""

    target: str
    summary: str
    matches: bool = True
    formats: tuple[str, ...] = ()


EMITTERS: dict[str, Emitter] = {
    # the loaded ontology itself (frontend only)
    "turtle": Emitter("recompile.compiler.emit.rdf:emit_turtle",
                      "the file itself as Turtle (any ontology)", matches=False),
    "rdfxml": Emitter("recompile.compiler.emit.rdf:emit_rdfxml",
                      "the file itself as RDF/XML (any ontology)", matches=False),
    "manchester": Emitter("recompile.compiler.emit.manchester:emit_manchester",
                          "the file itself in Manchester syntax (any ontology)", matches=False),
    # the recipe IR
    "json": Emitter("recompile.compiler.emit.json:emit_json", "the checked recipe IR as JSON"),
    "dot": Emitter("recompile.compiler.emit.dot:emit_dot", "the recipe's steps and ordering as a Graphviz graph"),
    "svg": Emitter("recompile.compiler.emit.dot:emit_svg", "that graph drawn as SVG (needs Graphviz's dot)"),
    # behaviour trees, from the Plan
    "tree": Emitter("recompile.compiler.emit.tree_text:emit_tree", "the behaviour tree as indented text"),
    "xml": Emitter("recompile.compiler.emit.btcpp_xml:emit_xml", "the behaviour tree as BehaviorTree.CPP XML"),
    "cpl": Emitter("recompile.compiler.emit.cpl:emit_cpl", "the behaviour tree as a CPL (Lisp) plan"),
    # robots and requirements
    "robot": Emitter("recompile.compiler.emit.robot:emit_robot",
                     "a robot's self-model (an SRDL file, or generated from a URDF)",
                     matches=False, formats=("text", "json")),
    "requirements": Emitter("recompile.compiler.emit.robot:emit_requirements",
                            "every step's requirements, matched against --robot",
                            matches=False, formats=("text", "json")),
    # object models
    "model": Emitter("recompile.compiler.emit.model:emit_model",
                     "the object models: parts, joints, poses (placed by a map or --world)",
                     matches=False, formats=("text", "json")),
}


def emit(session, fmt: str):
    module, _, name = EMITTERS[fmt].target.partition(":")
    return getattr(importlib.import_module(module), name)(session)
