"""Emitters: every `--emit FORMAT` is one function `fn(session) -> str | bytes`.

The table names modules lazily so that converting a file never imports
py_trees, and nothing here imports pybullet.
"""
from __future__ import annotations

import importlib

EMITTERS: dict[str, str] = {
    # the loaded ontology itself (frontend only)
    "turtle": "recompile.compiler.emit.rdf:emit_turtle",
    "rdfxml": "recompile.compiler.emit.rdf:emit_rdfxml",
    "manchester": "recompile.compiler.emit.manchester:emit_manchester",
    # the recipe IR
    "json": "recompile.compiler.emit.json:emit_json",
    "dot": "recompile.compiler.emit.dot:emit_dot",
    "svg": "recompile.compiler.emit.dot:emit_svg",
    # behaviour trees
    "tree": "recompile.compiler.emit.bt:emit_tree",
    "xml": "recompile.compiler.emit.btcpp_xml:emit_xml",
    "cpl": "recompile.compiler.emit.cpl:emit_cpl",
    # robots and requirements
    "robot": "recompile.compiler.emit.robot:emit_robot",
    "requirements": "recompile.compiler.emit.robot:emit_requirements",
}


def emit(session, fmt: str):
    module, _, name = EMITTERS[fmt].partition(":")
    return getattr(importlib.import_module(module), name)(session)
