"""Emitters: every `--emit FORMAT` is one function of values, returning str or bytes.

An emitter takes the values its entry `reads` (an ontology graph, the recipe
IR, the Plan, a self-model, the requirements and their match, object models
and their map), positionally in that order, and the keyword `options` it
declares (`format`: the `--format` value; `reporter`: where it reports
what it finds, e.g. E0009, E0010, E0230). The Session computes those stages
and calls it (`Session.emit`). The table names modules lazily so that
converting a file never imports py_trees, and nothing here imports pybullet.
Each entry also says whether its output is of a recipe, which `--robot` must
then be able to perform.
"""
from __future__ import annotations

import importlib
from dataclasses import dataclass

# What an emitter may read: the Session's stages (src/recompile/session.py) of these names.
STAGES = ("ontology", "recipe", "plan", "printed_robot", "requirements", "object_models", "model_map")
OPTIONS = ("format", "reporter")


@dataclass(frozen=True)
class Emitter:
    """`target` is "module:function"; `reads` the stages it takes (of
    `STAGES`), in order; `options` the keyword arguments it takes (of
    `OPTIONS`); `matches` is True when the output is of a recipe (so a
    `--robot` is matched against it first), False when it prints a file or a
    robot as it is; `formats` are the `--format` values it takes (none:
    `--format` is refused); `summary` is its line in `--help`."""

    target: str
    summary: str
    reads: tuple[str, ...]
    options: tuple[str, ...] = ()
    matches: bool = True
    formats: tuple[str, ...] = ()

    def function(self):
        """The emitter itself (its module imported now)."""
        module, _, name = self.target.partition(":")
        return getattr(importlib.import_module(module), name)


EMITTERS: dict[str, Emitter] = {
    # the loaded ontology itself (frontend only)
    "turtle": Emitter("recompile.compiler.emit.rdf:emit_turtle",
                      "the file itself as Turtle (any ontology)", ("ontology",), ("reporter",), matches=False),
    "rdfxml": Emitter("recompile.compiler.emit.rdf:emit_rdfxml",
                      "the file itself as RDF/XML (any ontology)", ("ontology",), ("reporter",), matches=False),
    "manchester": Emitter("recompile.compiler.emit.manchester:emit_manchester",
                          "the file itself in Manchester syntax (any ontology)", ("ontology",), ("reporter",),
                          matches=False),
    # the recipe IR
    "json": Emitter("recompile.compiler.emit.json:emit_json", "the checked recipe IR as JSON", ("recipe",)),
    "dot": Emitter("recompile.compiler.emit.dot:emit_dot", "the recipe's steps and ordering as a Graphviz graph",
                   ("recipe", "plan")),
    "svg": Emitter("recompile.compiler.emit.dot:emit_svg", "that graph drawn as SVG (needs Graphviz's dot)",
                   ("recipe", "plan"), ("reporter",)),
    # behaviour trees, from the Plan
    "tree": Emitter("recompile.compiler.emit.tree_text:emit_tree", "the behaviour tree as indented text", ("plan",)),
    "xml": Emitter("recompile.compiler.emit.btcpp_xml:emit_xml", "the behaviour tree as BehaviorTree.CPP XML",
                   ("plan",)),
    "cpl": Emitter("recompile.compiler.emit.cpl:emit_cpl", "the behaviour tree as a CPL (Lisp) plan", ("plan",)),
    # robots and requirements
    "robot": Emitter("recompile.compiler.emit.robot:emit_robot",
                     "a robot's self-model (an SRDL file, or generated from a URDF)",
                     ("printed_robot",), ("format",), matches=False, formats=("text", "json")),
    "requirements": Emitter("recompile.compiler.emit.robot:emit_requirements",
                            "every step's requirements, matched against --robot",
                            ("requirements",), ("format",), matches=False, formats=("text", "json")),
    # object models
    "model": Emitter("recompile.compiler.emit.model:emit_model",
                     "the object models: parts, joints, poses (placed by a map or --world)",
                     ("object_models", "model_map"), ("format",), matches=False, formats=("text", "json")),
}
