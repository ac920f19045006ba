"""The compilation session: each pipeline stage computed once, on demand.

An emitter asks for what it needs (`session.ontology`, `session.recipe`,
`session.tree`, `session.robot`...) and only those stages run: converting a
file to Turtle never extracts a recipe, printing a robot never builds a tree.
Each stage reports into `session.reporter` and raises `Abort` on errors.
A BehaviorTree.CPP XML input (`from_xml`) is read straight into the Plan
(compiler/btcpp_reader.py): it has a tree, and no ontology or recipe.
"""
from __future__ import annotations

import os
from dataclasses import dataclass, field
from functools import cached_property
from pathlib import Path

from .compiler.diagnostics import Reporter, Span
from .compiler.limits import Limits


@dataclass
class Options:
    """What to compile and how: the command line's flags (cli.py), and the
    keyword options of the public API (recompile/__init__.py)."""

    path: str  # the input (its name in diagnostics when `data` holds it)
    also: list[str] = field(default_factory=list)  # further input files, merged in as imports are
    data: bytes | None = None  # the input's bytes when it is no file (standard input)
    emit: str = "tree"
    output: str | None = None
    search_path: list[str] = field(default_factory=list)
    recipe: str | None = None
    robot: str | None = None
    world: str | None = None
    format: str = "text"
    verbose: bool = False
    werror: bool = False  # every warning is an error
    run: bool = False
    gui: bool = False
    snapshot: str | None = None
    record: str | None = None
    dry_run: bool = False
    limits: Limits = field(default_factory=Limits)  # input limits (compiler/limits.py)
    kb: str | None = None  # the knowledge base's folder or URL (kb/supply.py); None: none is asked
    kb_wait: float = 10.0
    kb_timeout: float = 10.0
    download: bool = False  # fetch what matching finds missing from the knowledge base
    download_dir: str | None = None  # where to (default: the user's data folder, recompile/downloads)


def is_urdf(path: str) -> bool:
    """A URDF robot description (by suffix, or a `<robot` root element)."""
    from .compiler.sniff import root_element

    return path.lower().endswith(".urdf") or root_element(path) == "robot"


class Session:
    def __init__(self, options: Options, reporter: Reporter | None = None, import_cache=None):
        self.options = options
        if reporter is None:
            reporter = Reporter(verbose=options.verbose, werror=options.werror)
        self.reporter = reporter
        # The capability knowledge of each SRDL file, read once per session (srdl/sources.py).
        self.knowledge_cache: dict = {}
        # Imported files' headers and graphs (frontend/imports.py): read once per session,
        # or once for several sessions that are given the same cache.
        if import_cache is None:
            from .compiler.frontend.imports import ImportCache

            import_cache = ImportCache()
        self.import_cache = import_cache
        # What the knowledge base offered for the robot's gaps (look_elsewhere):
        # wanted -> its entries; the identifiers and ontologies downloaded.
        self.elsewhere: dict = {}
        self.downloaded: set[str] = set()
        self.supplied: list = []

    @cached_property
    def from_xml(self) -> bool:
        """Is the input a BehaviorTree.CPP XML (a tree to run, not an ontology)?"""
        from .compiler.btcpp_reader import is_btcpp_xml

        return is_btcpp_xml(self.options.path)

    @cached_property
    def ontology(self):
        """The input file and its imports as one graph (frontend/)."""
        from .compiler.frontend import load

        if self.from_xml:
            from .compiler.diagnostics import Abort

            self.reporter.error("E0407", "this is a BehaviorTree.CPP XML, not an ontology: recompile runs it "
                                "(--run) and prints it (--emit tree or xml)", Span(self.options.path, 1, 1))
            raise Abort()

        fetch = None
        if self.kb is not None:  # an import no folder provides is looked up in it
            from .kb.supply import ImportSource

            fetch = ImportSource(self.kb, self.reporter)
        onto = load(self.options.path, self.options.search_path, self.reporter, also=self.options.also,
                    data=self.options.data, cache=self.import_cache, limits=self.options.limits, fetch=fetch)
        self.reporter.check()
        return onto

    @cached_property
    def recipe(self):
        """The checked recipe IR (extract.py, checks.py)."""
        from .compiler.checks import check_recipe
        from .compiler.extract import extract_recipe
        from .compiler.extract.graph import OwlView

        view = OwlView(self.ontology.graph)  # one reading of the graph, for extraction and checks
        recipe = extract_recipe(self.ontology, self.reporter, name=self.options.recipe, view=view)
        self.reporter.check()
        check_recipe(recipe, self.ontology, self.reporter, view=view, search_path=self.options.search_path)
        self.reporter.check()
        return recipe

    @cached_property
    def robot(self):
        """The robot self-model named by --robot (srdl.py), or None."""
        return None if self.options.robot is None else self.self_model(self.options.robot)

    def self_model(self, path: str):
        """The self-model of a robot file: an SRDL file as it is; a URDF
        describes a simulated robot, whose self-model is generated from it,
        perceiving the world it would run in (--world, or the bundled one)
        by ground truth. Reports and raises `Abort` on errors; None when an
        SRDL file describes no robot."""
        from .compiler.diagnostics import Abort

        if is_urdf(path):
            from .compiler.srdl import selfmodel_for_sim

            world = self.world
            try:
                return selfmodel_for_sim(path, world.object_classes(), world.iri, cache=self.knowledge_cache)
            except (ValueError, OSError) as exc:
                where = Span(path, getattr(exc, "line", 0), getattr(exc, "col", 0))
                reason = exc.strerror if isinstance(exc, OSError) and exc.strerror else exc
                self.reporter.error("E0605", f"cannot describe this URDF as a robot: {reason}", where)
                raise Abort() from None
        from .compiler.srdl import load_self_model

        model = load_self_model(path, self.options.search_path, self.reporter, cache=self.knowledge_cache,
                                imports=self.import_cache)
        self.reporter.check()
        return model

    @cached_property
    def run_urdf(self) -> str | None:
        """The URDF a run moves (--run, and what --run --dry-run checks):
        `--robot X.urdf`; for an SRDL `--robot`, the URDF its robot records
        (`sim:urdfFile`, relative to the self-model: compiler/srdl/urdf.py
        writes it) or, recording none, one beside it under the same name;
        None: the bundled robot. A recorded URDF that does not exist is an
        error at its statement (E0640, `Abort`)."""
        from .compiler.diagnostics import Abort

        robot = self.options.robot
        if robot is None or is_urdf(robot):
            return robot
        model = self.robot
        if model is not None:
            from .compiler.srdl.urdf import recorded_urdf

            found = recorded_urdf(robot, model.iri, self.options.search_path, self.import_cache)
            if found is not None:
                urdf, where = found
                if not Path(urdf).is_file():
                    self.reporter.error("E0640", f"the robot's URDF {urdf} does not exist", where,
                                        notes=("the self-model records it (sim:urdfFile) relative to its own folder",))
                    raise Abort()
                return urdf
        from recompile.runtime.robots import urdf_of  # the rule for a self-model recording none

        return urdf_of(robot)

    @cached_property
    def plan(self):
        """The Plan of the recipe: grounded steps, resources, order (plan.py)."""
        from .compiler.plan import plan_recipe

        if self.from_xml:
            from .compiler.btcpp_reader import read_plan_file

            # Port values name objects of the world the tree runs in; a dry run needs none.
            names = self.world_names if self.options.run and not self.options.dry_run else None
            plan = read_plan_file(self.options.path, self.reporter, names=names)
            self.reporter.check()
            return plan
        plan = plan_recipe(self.recipe, self.reporter)
        self.reporter.check()
        return plan

    @cached_property
    def tree(self):
        """The py_trees behaviour tree of the Plan (emit/bt.py)."""
        from .compiler.emit.bt import tree_of

        return tree_of(self.plan)

    @cached_property
    def kb(self):
        """Where the knowledge base is (--kb; kb/supply.py), or None:
        a compile asks none unless told to."""
        if self.options.kb is None:
            return None
        from .kb.supply import Where

        return Where(self.options.kb, self.options.kb_wait, self.options.kb_timeout)

    @cached_property
    def feasibility(self):
        """The match of the recipe's requirements against --robot (srdl/);
        with --kb, what is missing is looked up there (and with --download
        fetched, and matched again)."""
        from .compiler.srdl import check_feasibility

        match = check_feasibility(self)
        self.reporter.check()
        return match

    def look_elsewhere(self, match) -> bool:
        """Matching found gaps (srdl/feasibility.py asks): with --kb, note the
        knowledge base's entries that would fill each (`self.elsewhere`, named
        in the report); with --download fetch and load them (`self.supplied`).
        True when that brought new knowledge, to match again with."""
        if self.kb is None:
            return False
        from .compiler.diagnostics import Abort
        from .kb import KBError
        from .kb.supply import suppliers
        from .compiler.srdl.feasibility import wanted
        from .output import OutputError

        gaps = match.gaps()
        asked = sorted({w for w in map(wanted, gaps) if w is not None} - set(self.elsewhere))
        if not asked:
            return False
        # A recipe that names a map's objects needs the semantic map: of the
        # maps the store offers, one (kb/maps.py, as the experiment's find).
        for_maps: dict = {}  # wanted -> the map individuals the recipe names
        for g in gaps:
            if g.need.kind == "map" or g.leaf.kind == "map":
                for_maps.setdefault(wanted(g), set()).update(self._named_in_map(g.need.subject))
        try:
            with self.kb.open() as kb:
                found = {w: suppliers(kb, *w) for w in asked}
                for w in sorted(set(asked) & set(for_maps)):
                    found[w] = self._one_map(kb, found[w], for_maps[w])
                ids = sorted({s.id for supplies in found.values() for s in supplies} - self.downloaded)
                paths = self._download(kb, ids) if self.options.download and ids else []
        except (KBError, OutputError, OSError) as exc:
            reason = exc.message if isinstance(exc, KBError) else (getattr(exc, "strerror", None) or str(exc))
            self.reporter.warning("W0841", f"cannot look up what the robot lacks in the knowledge base: {reason}",
                                  notes=(f"knowledge base: {self.options.kb}",))
            self.elsewhere.update({w: () for w in asked})  # asked once
            return False
        self.elsewhere.update(found)
        self.downloaded.update(ids if paths else ())
        from .compiler.frontend import load

        for path in paths:
            self.reporter.note("N0842", f"downloaded {os.path.relpath(path, self.download_dir)} from the "
                               f"knowledge base into {self.download_dir}", Span(path, 1, 1))
            try:
                self.supplied.append(load(path, self.options.search_path, self.reporter, self.import_cache,
                                          self.options.limits))
            except Abort:
                continue  # reported; matching goes on without it
        return bool(paths)

    def _named_in_map(self, document: str | None) -> list[str]:
        """The individuals of the map `document` that the recipe names (none without a recipe)."""
        from .compiler.srdl.requirements import map_references

        if document is None or self.from_xml:
            return []
        return list(map_references(self.recipe).get(document, ()))

    def _one_map(self, kb, offered: list, objects) -> list:
        """Of the suppliers of a map, the semantic environment map
        (kb/maps.py choose_map; those posing more of `objects`, the
        recipe's, first), or none when no offered entry is one; the others
        are said in note N0844."""
        from .kb.maps import choose_map

        if not offered:
            return offered
        choice = choose_map(kb, [s.id for s in offered], sorted(objects))
        if choice.passed_over:
            chosen = f"took {choice.chosen}" if choice.chosen else "no entry is a semantic environment map"
            self.reporter.note("N0844", f"of the maps the knowledge base offers, {chosen}; {choice.note()}",
                               notes=(f"knowledge base: {self.options.kb}",))
        return [s for s in offered if s.id == choice.chosen]

    def _download(self, kb, identifiers) -> list[str]:
        """Each entry's current version written into download_dir/ID@N/ as
        `recompile kb get ID -o DIR` writes it; the paths of the entries' own
        files. An entry naming a file that would leave its folder is W0843
        and not written."""
        from .output import write_entry

        paths = []
        for identifier in identifiers:
            path = write_entry(self.download_dir, kb.get(identifier))
            if path is None:
                self.reporter.warning("W0843", f"{identifier} names a file that would leave {self.download_dir}: "
                                      "not downloaded", notes=(f"knowledge base: {self.options.kb}",))
                continue
            paths.append(path)
        return paths

    @property
    def download_dir(self) -> str:
        if self.options.download_dir:
            return self.options.download_dir
        import platformdirs

        return os.path.join(platformdirs.user_data_dir(), "recompile", "downloads")

    @cached_property
    def world_choice(self):
        """Which map a run uses (compiler/world_choice.py): --world, else the map
        the recipe's objects belong to when it is found, else the bundled
        hospital room. Printing a robot has no recipe to look at: the bundled
        room then."""
        from recompile.runtime.worlds import DEFAULT_WORLD

        from .compiler.world_choice import choose_world

        recipe = self.recipe if self.options.emit != "robot" and not self.from_xml else None  # an XML has no recipe
        return choose_world(self.options.world, recipe, self.options.path, self.options.search_path,
                            default=str(DEFAULT_WORLD), cache=self.import_cache)

    @cached_property
    def world(self):
        """The chosen map read into a world description (compiler/world.py)."""
        return self.read_world(self.world_choice.path)

    @cached_property
    def world_bindings(self):
        """Each recipe object's binding to a body of the chosen world (compiler/world.py
        bind_object), by what the recipe's graph states of it; computed once."""
        from .compiler.semantic_map import stated_types, subclass_index
        from .compiler.world_choice import bind_objects, recipe_objects

        recipe, graph = self.recipe, self.ontology.graph
        return bind_objects(recipe, self.world, stated_types(graph, recipe_objects(recipe)), subclass_index(graph))

    @cached_property
    def world_ontology(self):
        """The chosen map as the front end reads it, with the class table (what matching knows of the world)."""
        from recompile.runtime.worlds import OBJECT_CLASSES

        from .compiler.frontend import load

        ontology = load(self.world_choice.path, self.options.search_path, self.reporter, self.import_cache,
                        self.options.limits, also=[str(OBJECT_CLASSES)])
        self.reporter.check()
        return ontology

    def read_world(self, path: str):
        """A map file read into a world description, with the class table's details
        (runtime/worlds/object_classes.omn); reports and raises `Abort` on errors."""
        from recompile.runtime.worlds import OBJECT_CLASSES

        from .compiler.frontend import load
        from .compiler.semantic_map import read_map

        world = load(path, self.options.search_path, self.reporter, self.import_cache, self.options.limits,
                     also=[str(OBJECT_CLASSES)])
        self.reporter.check()
        return read_map(world, self.reporter)

    @cached_property
    def object_models(self):
        """The object models of the input (compiler/object_model.py); none is error E0723."""
        from .compiler.diagnostics import Abort
        from .compiler.frontend.rdf import file_span
        from .compiler.object_model import read_models

        models = read_models(self.ontology, self.reporter)
        self.reporter.check()
        if not models:
            self.reporter.error("E0723", "no object model here: nothing provides a model for a class "
                                "(roboearth:providesModelFor)", file_span(self.options.path))
            raise Abort()
        return models

    @cached_property
    def model_map(self):
        """The map placing the object models' instances: --world, else the
        input itself when it is a map (several FILEs are merged), else None."""
        if self.options.world is not None:  # (not world_choice: that looks at a recipe, and a model is none)
            return self.read_world(self.options.world)
        from .compiler.semantic_map import is_map, read_map

        if not is_map(self.ontology):
            return None
        semantic_map = read_map(self.ontology, self.reporter)
        self.reporter.check()
        return semantic_map

    @cached_property
    def world_names(self) -> dict[str, tuple[str, str, tuple[str, ...]]]:
        """The world's objects and their classes by local name, for the designators
        of a BT.CPP XML: name -> (kind, IRI, types); an object wins over a class."""
        from .compiler.ir import local_name

        names: dict[str, tuple[str, str, tuple[str, ...]]] = {}
        for obj in self.world.objects:  # sorted by IRI: the first of a name wins
            for t in obj.types:
                names.setdefault(local_name(t), ("class", t, ()))
        for obj in self.world.objects:
            names[local_name(obj.iri)] = ("individual", obj.iri, tuple(obj.types))
        return names
