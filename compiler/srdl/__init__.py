"""Robot self-models (SRDL) and capability matching.

The pipeline of this package, one module per phase:
- `sources.py`     which ontologies the capability knowledge is read from
- `knowledge.py`   graph -> Knowledge (class hierarchy, dependsOn restrictions)
- `selfmodel.py`   graph -> SelfModel (the robot and its components)
- `urdf.py`        URDF -> SRDL self-model (the simulated robot's, with its world)
- `requirements.py` recipe IR -> requirement tree (what each step needs)
- `match.py`       requirements x self-model x knowledge -> Match (pure)
- `feasibility.py` Match -> diagnostics
- `body.py`        the steps' devices and body parts -> components of the robot

Matching a session's recipe, in its world and with what the knowledge base
offers, is the package's (src/recompile/matching.py): everything here is a
function of values.

Semantics follow mod_srdl's Prolog rules (KnowRob srdl2.pl); see
docs/capabilities.md.
"""
from __future__ import annotations

from ..diagnostics import Reporter
from .model import ClassExpr, Component, Composition, Dependency, Knowledge, Offer, SelfModel
from .urdf import selfmodel_for_sim as build


def load_self_model(path: str, search_path=(), reporter: Reporter | None = None,
                    cache: dict | None = None, imports=None, data: bytes | None = None) -> SelfModel | None:
    """Read the robot described by the SRDL file `path` (any input syntax).

    Reports problems into `reporter` (the caller checks it); returns None
    when the file describes no robot. The model carries the capability
    knowledge it was read with (`model.knowledge`); with `cache` (a
    session's `knowledge_cache`) each file of it is read once per session,
    and with `imports` (its `import_cache`) each imported file. `data`: the
    file's bytes when they are in hand (standard input; `path` names it).
    """
    # rdflib: the drivers import this package without it (a URDF's self-model needs none)
    from ..frontend import load
    from .selfmodel import extract_self_model
    from .sources import gather

    reporter = reporter if reporter is not None else Reporter()
    onto = load(path, list(search_path), reporter, imports, data=data)
    knowledge = gather([onto], list(search_path), reporter, near=path, cache=cache)
    return extract_self_model(onto.graph, knowledge, path, reporter, onto.spans)


def selfmodel_for_sim(urdf_path: str, world_object_classes=(), world_map: str | None = None,
                      cache: dict | None = None) -> SelfModel:
    """The self-model of the simulated robot built from `urdf_path`, with a
    recognition model for every class in `world_object_classes` (the world
    is perceived through ground truth) and the world's semantic map."""
    return build(urdf_path, world_object_classes, world_map, cache)


__all__ = ["load_self_model", "selfmodel_for_sim", "SelfModel", "Component",
           "Composition", "Knowledge", "Dependency", "Offer", "ClassExpr"]
