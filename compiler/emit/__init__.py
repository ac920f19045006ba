"""Emitters: every `--emit FORMAT` is one function `fn(session) -> str | bytes`.

The table names modules lazily so that converting a file never imports
py_trees, and nothing here imports pybullet.
"""
from __future__ import annotations

import importlib

EMITTERS: dict[str, str] = {
    # the loaded ontology itself (frontend only)
    "turtle": "compiler.emit.rdf:emit_turtle",
    "rdfxml": "compiler.emit.rdf:emit_rdfxml",
    "manchester": "compiler.emit.manchester:emit_manchester",
    # the recipe IR
    "json": "compiler.emit.json:emit_json",
    "dot": "compiler.emit.dot:emit_dot",
    "svg": "compiler.emit.dot:emit_svg",
    # behaviour trees
    "tree": "compiler.emit.bt:emit_tree",
    "xml": "compiler.emit.btcpp_xml:emit_xml",
    "cpl": "compiler.emit.cpl:emit_cpl",
    # robots and requirements
    "robot": "compiler.emit.robot:emit_robot",
    "requirements": "compiler.emit.robot:emit_requirements",
}


def emit(session, fmt: str):
    module, _, name = EMITTERS[fmt].partition(":")
    return getattr(importlib.import_module(module), name)(session)
