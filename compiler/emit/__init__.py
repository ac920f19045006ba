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
    prints a file or a robot as it is."""

    target: str
    matches: bool = True


EMITTERS: dict[str, Emitter] = {
    # the loaded ontology itself (frontend only)
    "turtle": Emitter("recompile.compiler.emit.rdf:emit_turtle", matches=False),
    "rdfxml": Emitter("recompile.compiler.emit.rdf:emit_rdfxml", matches=False),
    "manchester": Emitter("recompile.compiler.emit.manchester:emit_manchester", matches=False),
    # the recipe IR
    "json": Emitter("recompile.compiler.emit.json:emit_json"),
    "dot": Emitter("recompile.compiler.emit.dot:emit_dot"),
    "svg": Emitter("recompile.compiler.emit.dot:emit_svg"),
    # behaviour trees, from the Plan
    "tree": Emitter("recompile.compiler.emit.tree_text:emit_tree"),
    "xml": Emitter("recompile.compiler.emit.btcpp_xml:emit_xml"),
    "cpl": Emitter("recompile.compiler.emit.cpl:emit_cpl"),
    # robots and requirements
    "robot": Emitter("recompile.compiler.emit.robot:emit_robot", matches=False),
    "requirements": Emitter("recompile.compiler.emit.robot:emit_requirements", matches=False),
}


def emit(session, fmt: str):
    module, _, name = EMITTERS[fmt].target.partition(":")
    return getattr(importlib.import_module(module), name)(session)
