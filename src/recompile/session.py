"""The compilation session: each pipeline stage computed once, on demand.

An emitter declares the stages it reads (compiler/emit's `EMITTERS`:
`ontology`, `recipe`, `plan`, `printed_robot`...) and `Session.emit`
computes only those: converting a file to Turtle never extracts a recipe,
printing a robot never builds a tree. Each stage reports into
`session.reporter` and raises `Abort` on errors. Matching and the knowledge
base's downloads are matching.py's and downloads.py's; what they computed is
declared here (`Matched`, `Downloads`).
A BehaviorTree.CPP XML input (`from_xml`) is read straight into the Plan
(compiler/btcpp_reader.py): it has a tree, and no ontology or recipe.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from functools import cached_property
from pathlib import Path
from typing import TYPE_CHECKING

from recompile.runtime.worlds import DEFAULT_WORLD, OBJECT_CLASSES

from .compiler.btcpp_reader import is_btcpp_xml, read_plan_file
from .compiler.checks import check_recipe
from .compiler.diagnostics import Abort, Reporter, Span
from .compiler.emit import EMITTERS
from .compiler.ir import local_name
from .compiler.limits import Limits
from .compiler.plan import plan_recipe
from .compiler.sniff import root_element, root_of_bytes
from .compiler.source import file_span

# What a BehaviorTree.CPP XML input can be printed as: the formats that read the plan only.
XML_FORMATS = tuple(sorted((fmt for fmt, emitter in EMITTERS.items() if set(emitter.reads) == {"plan"}),
                           key=lambda fmt: (fmt != "tree", fmt)))
XML_PRINTS = f"--emit {', '.join(XML_FORMATS[:-1])} or {XML_FORMATS[-1]}"

if TYPE_CHECKING:
    from py_trees.trees import BehaviourTree

    from .compiler.frontend import Ontology
    from .compiler.ir import Recipe
    from .compiler.object_model import ObjectModel
    from .compiler.plan import RecipePlan
    from .compiler.srdl.body import Problem
    from .compiler.srdl.feasibility import Evaluation, Requirements
    from .compiler.srdl.match import Match
    from .compiler.srdl.model import SelfModel
    from .compiler.world import Binding, SemanticMap
    from .compiler.world_choice import WorldChoice
    from .kb.supply import Where


@dataclass(frozen=True)
class InputOptions:
    """What is read: the input file, further files merged in, where imports
    are looked for, which recipe, and the input limits."""

    path: str  # the input (its name in diagnostics when `data` holds it)
    also: list[str] = field(default_factory=list)  # further input files, merged in as imports are
    data: bytes | None = None  # the input's bytes when it is no file (standard input)
    search_path: list[str] = field(default_factory=list)
    recipe: str | None = None
    limits: Limits = field(default_factory=Limits)  # input limits (compiler/limits.py)


@dataclass(frozen=True)
class MatchOptions:
    """What the recipe is matched against: the robot's file (SRDL or URDF) and the world's map."""

    robot: str | None = None
    world: str | None = None


@dataclass(frozen=True)
class RunOptions:
    """Whether the recipe is run (`--run`), and how."""

    enabled: bool = False
    gui: bool = False
    snapshot: str | None = None
    record: str | None = None
    dry_run: bool = False
    # in the simulation: small seeded errors (runtime/perturbation.py's Perturbation); None: none
    perturbation: object | None = None
    # open doors compliantly and learn their joints even when a downloaded object model holds them
    learn: bool = False


@dataclass(frozen=True)
class KBOptions:
    """The knowledge base a compile asks (kb/supply.py): None asks none."""

    location: str | None = None  # its folder or URL
    wait: float = 10.0
    timeout: float = 10.0
    download: bool = False  # fetch what matching finds missing from it
    download_dir: str | None = None  # where to (default: the user's data folder, recompile/downloads)


@dataclass(frozen=True)
class OutputOptions:
    """What is printed and where: the emitted format, `-o`, `--format`, and how diagnostics count."""

    emit: str = "tree"
    file: str | None = None  # -o
    format: str = "text"
    verbose: bool = False
    werror: bool = False  # every warning is an error


# The flat keyword options (the command line's flags, the public API's
# keywords: recompile/__init__.py) -> (group, field).
_GROUPS = {"input": InputOptions, "match": MatchOptions, "run": RunOptions, "kb": KBOptions, "output": OutputOptions}
_FLAT = {
    **{name: ("input", name) for name in ("path", "also", "data", "search_path", "recipe", "limits")},
    **{name: ("match", name) for name in ("robot", "world")},
    "run": ("run", "enabled"), **{name: ("run", name) for name in ("gui", "snapshot", "record", "dry_run", "perturbation", "learn")},
    "kb": ("kb", "location"), "kb_wait": ("kb", "wait"), "kb_timeout": ("kb", "timeout"),
    **{name: ("kb", name) for name in ("download", "download_dir")},
    "emit": ("output", "emit"), "output": ("output", "file"),
    **{name: ("output", name) for name in ("format", "verbose", "werror")},
}


@dataclass(frozen=True)
class Options:
    """What to compile and how, in groups: what is read, what it is matched
    against, the run, the knowledge base, the output."""

    input: InputOptions
    match: MatchOptions = field(default_factory=MatchOptions)
    run: RunOptions = field(default_factory=RunOptions)
    kb: KBOptions = field(default_factory=KBOptions)
    output: OutputOptions = field(default_factory=OutputOptions)

    @classmethod
    def of(cls, path: str, **flat) -> Options:
        """The options of the flat keywords the command line and the public
        API use (`robot=`, `run=`, `kb=`, `output=` for -o...: `_FLAT`);
        raises TypeError for a keyword that is none of them."""
        unknown = sorted(set(flat) - set(_FLAT))
        if unknown:
            raise TypeError(f"unknown options: {', '.join(unknown)}")
        groups: dict[str, dict] = {name: {} for name in _GROUPS}
        for name, value in {"path": path, **flat}.items():
            group, key = _FLAT[name]
            groups[group][key] = value
        return cls(**{name: _GROUPS[name](**values) for name, values in groups.items()})


@dataclass
class Matched:
    """What matching computed in a session (matching.py), so that each is
    done and reported once: the last evaluation and the robot it is of
    (None: no robot), the robots whose gaps were reported, the body checks
    by (robot IRI, its file)."""

    evaluation: tuple[SelfModel | None, Evaluation] | None = None
    reported: list[SelfModel] = field(default_factory=list)
    body_checked: dict[tuple[str, str | None], tuple[Problem, ...]] = field(default_factory=dict)


@dataclass
class Downloads:
    """What the knowledge base offered for a session's gaps (downloads.py):
    `elsewhere`, wanted (srdl/feasibility.py `wanted`) -> its suppliers, each
    asked once; `downloaded`, the identifiers fetched; `supplied`, their
    files as the front end loaded them."""

    elsewhere: dict[tuple[str, tuple[str, ...]], list | tuple] = field(default_factory=dict)
    downloaded: set[str] = field(default_factory=set)
    supplied: list[Ontology] = field(default_factory=list)


def is_urdf(path: str) -> bool:
    """A URDF robot description (by suffix, or a `<robot` root element)."""
    return path.lower().endswith(".urdf") or root_element(path) == "robot"


class Session:
    """One compilation: its options, its reporter, and its stages (the
    `cached_property`s below), each computed once when first asked for; the
    state of matching and downloads (`matched`, `downloads`) and the caches
    of what was read (`knowledge_cache`, `import_cache`)."""

    def __init__(self, options: Options, reporter: Reporter | None = None, import_cache=None):
        self.options = options
        if reporter is None:
            reporter = Reporter(verbose=options.output.verbose, werror=options.output.werror)
        self.reporter = reporter
        # The capability knowledge of each SRDL file, read once per session (srdl/sources.py).
        self.knowledge_cache: dict = {}
        # Imported files' headers and graphs (frontend/imports.py): read once per session,
        # or once for several sessions that are given the same cache.
        if import_cache is None:
            from .compiler.frontend.imports import ImportCache  # rdflib: the drivers load without it

            import_cache = ImportCache()
        self.import_cache = import_cache
        # What matching computed (matching.py) and what the knowledge base
        # offered and gave for the robot's gaps (downloads.py), each once.
        self.matched = Matched()
        self.downloads = Downloads()

    @cached_property
    def from_xml(self) -> bool:
        """Is the input a BehaviorTree.CPP XML (a tree to run, not an ontology)?"""
        if self.options.input.data is not None:  # standard input: its bytes in hand
            return root_of_bytes(self.options.input.data) == "root"
        return is_btcpp_xml(self.options.input.path)

    @cached_property
    def ontology(self) -> Ontology:
        """The input file and its imports as one graph (frontend/)."""
        from .compiler.frontend import load  # rdflib, with the first stage that reads a graph

        if self.from_xml:
            self.reporter.error("E0407", "this is a BehaviorTree.CPP XML, not an ontology: recompile runs it "
                                f"(--run) and prints it ({XML_PRINTS})", Span(self.options.input.path, 1, 1))
            raise Abort()

        fetch = None
        if self.kb is not None:  # an import no folder provides is looked up in it
            from .kb.supply import ImportSource  # the store and rdflib, only with a knowledge base

            fetch = ImportSource(self.kb, self.reporter)
        onto = load(self.options.input.path, self.options.input.search_path, self.reporter, also=self.options.input.also,
                    data=self.options.input.data, cache=self.import_cache, limits=self.options.input.limits, fetch=fetch)
        self.reporter.check()
        return onto

    @cached_property
    def recipe(self) -> Recipe:
        """The checked recipe IR (extract.py, checks.py)."""
        # rdflib: the drivers load without it (a BT.CPP XML or a URDF needs none)
        from .compiler.extract import extract_recipe
        from .compiler.extract.graph import OwlView

        view = OwlView(self.ontology.graph)  # one reading of the graph, for extraction and checks
        recipe = extract_recipe(self.ontology, self.reporter, name=self.options.input.recipe, view=view)
        self.reporter.check()
        check_recipe(recipe, self.ontology, self.reporter, view=view, search_path=self.options.input.search_path)
        self.reporter.check()
        return recipe

    @cached_property
    def robot(self) -> SelfModel | None:
        """The robot self-model named by --robot (srdl.py), or None."""
        return None if self.options.match.robot is None else self.self_model(self.options.match.robot)

    def self_model(self, path: str, data: bytes | None = None) -> SelfModel | None:
        """The self-model of a robot file: an SRDL file as it is; a URDF
        describes a simulated robot, whose self-model is generated from it,
        perceiving the world it would run in (--world, or the bundled one)
        by ground truth. Reports and raises `Abort` on errors; None when an
        SRDL file describes no robot. `data`: the file's bytes in hand
        (standard input), an SRDL file's only: a URDF is read from its path."""
        # The stages below load only when asked for: rdflib (the drivers load without
        # it), and start-up (a file converted to another format reads no robot or world).
        from .compiler.srdl import load_self_model, selfmodel_for_sim

        if data is not None and root_of_bytes(data) == "robot":
            self.reporter.error("E0008", "a URDF robot description cannot be read from standard input",
                                Span(path, 1, 1), notes=(
                                    "a URDF names its meshes relative to its own folder, and the simulation "
                                    "loads it by path: give the file (`recompile ROBOT.urdf --emit robot`)",))
            raise Abort()
        if data is None and is_urdf(path):
            world = self.world
            try:
                return selfmodel_for_sim(path, world.object_classes(), world.iri, cache=self.knowledge_cache)
            except (ValueError, OSError) as exc:
                where = Span(path, getattr(exc, "line", 0), getattr(exc, "col", 0))
                reason = exc.strerror if isinstance(exc, OSError) and exc.strerror else exc
                self.reporter.error("E0605", f"cannot describe this URDF as a robot: {reason}", where)
                raise Abort() from None

        model = load_self_model(path, self.options.input.search_path, self.reporter, cache=self.knowledge_cache,
                                imports=self.import_cache, data=data)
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
        robot = self.options.match.robot
        if robot is None or is_urdf(robot):
            return robot
        model = self.robot
        if model is not None:
            from .compiler.srdl.urdf import recorded_urdf  # start-up: only for a URDF to run

            found = recorded_urdf(robot, model.iri, self.options.input.search_path, self.import_cache)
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
    def plan(self) -> RecipePlan:
        """The Plan of the recipe: grounded steps, resources, order (plan.py)."""
        if self.from_xml:
            # Port values name objects of the world the tree runs in; a dry run needs none.
            # Matching against --robot needs them too: a designator's class is what recognition is of.
            run = self.options.run
            names = self.world_names if run.enabled and (not run.dry_run or self.options.match.robot) else None
            plan = read_plan_file(self.options.input.path, self.reporter, names=names, data=self.options.input.data)
            self.reporter.check()
            return plan
        plan = plan_recipe(self.recipe, self.reporter)
        self.reporter.check()
        return plan

    @cached_property
    def matched_recipe(self) -> Recipe:
        """The recipe matched against a robot: the checked recipe IR, or for a
        BT.CPP XML the recipe its Plan reads back as (compiler/btcpp_reader.py:
        its trees' action classes, its primitives' classes, the designators of its
        ports). What the XML does not carry for matching is warning W0404, once."""
        if not self.from_xml:
            return self.recipe
        recipe = self.plan.recipe
        if self.options.match.robot is not None:  # the robot the user named: say what it is matched without
            self.reporter.warning("W0404", "matched by its trees' action classes, its primitives' classes and its "
                                  "steps' designators: a BehaviorTree.CPP XML carries no requirement the "
                                  "recipe's ontology states, no ancestor of an action class and no designator "
                                  "of a recipe as a whole", recipe.span,
                                  notes=("for the whole check, match the recipe: `recompile RECIPE.owl --robot ROBOT`",))
        return recipe

    @cached_property
    def tree(self) -> BehaviourTree:
        """The py_trees behaviour tree of the Plan (emit/bt.py)."""
        from .compiler.emit.bt import tree_of  # py_trees, only for a tree to run or print

        return tree_of(self.plan)

    @cached_property
    def kb(self) -> Where | None:
        """Where the knowledge base is (--kb; kb/supply.py), or None:
        a compile asks none unless told to. A URL that is no plain http(s)
        server base (`ftp://...`) is error E0802 and `Abort`: it is never
        taken for a folder, nor left unused without a word."""
        if self.options.kb.location is None:
            return None
        # the store and rdflib, only with a knowledge base
        from .kb import KBError, is_server
        from .kb.remote import endpoints_for
        from .kb.supply import Where

        if is_server(self.options.kb.location):
            try:
                endpoints_for(self.options.kb.location)
            except KBError as exc:
                self.reporter.error(exc.code, exc.message, Span(exc.where, 0, 0))
                raise Abort() from None

        return Where(self.options.kb.location, self.options.kb.wait, self.options.kb.timeout)

    @cached_property
    def feasibility(self) -> Match:
        """The match of the recipe's requirements against --robot (matching.py);
        with --kb, what is missing is looked up there (and with --download
        fetched, and matched again). Raises `Abort` when it has gaps."""
        match = self.check_feasibility()
        self.reporter.check()
        return match

    def check_feasibility(self, robot: SelfModel | None = None) -> Match:
        """The Match of the recipe against `robot` (default: --robot), its gaps
        reported once (matching.py `check_feasibility`); never raises on gaps."""
        from .matching import check_feasibility  # rdflib (capability knowledge), only when matching

        return check_feasibility(self, robot)

    @cached_property
    def requirements(self) -> Requirements:
        """Every step's requirements and, with --robot, the match (matching.py)."""
        from .matching import requirements  # rdflib (capability knowledge), only when matching

        return requirements(self)

    @cached_property
    def printed_robot(self) -> SelfModel:
        """The robot `--emit robot` prints: --robot, else the input file's
        (`Abort` when it describes none)."""
        if self.options.match.robot is not None:
            return self.robot
        if self.from_xml:
            self.reporter.error("E0407", "this is a BehaviorTree.CPP XML, not a robot: recompile runs it "
                                f"(--run) and prints it ({XML_PRINTS})", Span(self.options.input.path, 1, 1),
                                notes=("to print a robot, give its SRDL file or URDF: `recompile ROBOT --emit robot`",))
            raise Abort()
        model = self.self_model(self.options.input.path, data=self.options.input.data)
        if model is None:
            raise Abort()
        return model

    def emit(self, fmt: str) -> str | bytes:
        """What `--emit FMT` prints: the emitter of compiler/emit's table
        called with the stages it reads, in its order, and the options it
        takes. Raises `Abort` when a stage or the emitter reported errors,
        `ValueError` (listing the formats) when `fmt` is none of them."""
        emitter = EMITTERS.get(fmt)
        if emitter is None:
            raise ValueError(f"unknown format {fmt!r}: the formats are {', '.join(sorted(EMITTERS))}")
        values = [getattr(self, stage) for stage in emitter.reads]
        keywords = {"format": lambda: self.options.output.format, "reporter": lambda: self.reporter}
        return emitter.function()(*values, **{name: keywords[name]() for name in emitter.options})

    @cached_property
    def world_choice(self) -> WorldChoice:
        """Which map a run uses (compiler/world_choice.py): --world, else the map
        the recipe's objects belong to when it is found, else the bundled
        hospital room. Printing a robot has no recipe to look at: the bundled
        room then."""
        from .compiler.world_choice import choose_world  # start-up: only for a run or a match

        recipe = self.recipe if self.options.output.emit != "robot" and not self.from_xml else None  # an XML has no recipe
        return choose_world(self.options.match.world, recipe, self.options.input.path, self.options.input.search_path,
                            default=str(DEFAULT_WORLD), cache=self.import_cache)

    @cached_property
    def world(self) -> SemanticMap:
        """The chosen map read into a world description (compiler/world.py)."""
        return self.read_world(self.world_choice.path)

    @cached_property
    def world_bindings(self) -> dict[str, Binding]:
        """Each recipe object's binding to a body of the chosen world (compiler/world.py
        bind_object), by what the recipe's graph states of it; computed once."""
        # rdflib (the map's reader) and start-up: only for a run or a match
        from .compiler.semantic_map import stated_types, subclass_index
        from .compiler.world_choice import bind_objects, recipe_objects

        recipe, graph = self.recipe, self.ontology.graph
        return bind_objects(recipe, self.world, stated_types(graph, recipe_objects(recipe)), subclass_index(graph))

    @cached_property
    def world_ontology(self) -> Ontology:
        """The chosen map as the front end reads it, with the class table (what matching knows of the world)."""
        from .compiler.frontend import load  # rdflib, with the first stage that reads a graph

        ontology = load(self.world_choice.path, self.options.input.search_path, self.reporter, self.import_cache,
                        self.options.input.limits, also=[str(OBJECT_CLASSES)])
        self.reporter.check()
        return ontology

    def read_world(self, path: str) -> SemanticMap:
        """A map file read into a world description, with the class table's details
        (runtime/worlds/object_classes.omn); reports and raises `Abort` on errors."""
        from .compiler.frontend import load  # rdflib, with the first stage that reads a graph
        from .compiler.semantic_map import read_map

        world = load(path, self.options.input.search_path, self.reporter, self.import_cache, self.options.input.limits,
                     also=[str(OBJECT_CLASSES)])
        self.reporter.check()
        return read_map(world, self.reporter)

    @cached_property
    def object_models(self) -> tuple[ObjectModel, ...]:
        """The object models of the input (compiler/object_model.py); none is error E0723."""
        # rdflib, with the models' graph (the drivers load without it)
        from .compiler.object_reader import read_models

        models = read_models(self.ontology, self.reporter)
        self.reporter.check()
        if not models:
            self.reporter.error("E0723", "no object model here: nothing provides a model for a class "
                                "(roboearth:providesModelFor)", file_span(self.options.input.path))
            raise Abort()
        return models

    @cached_property
    def model_map(self) -> SemanticMap | None:
        """The map placing the object models' instances: --world, else the
        input itself when it is a map (several FILEs are merged), else None."""
        if self.options.match.world is not None:  # (not world_choice: that looks at a recipe, and a model is none)
            return self.read_world(self.options.match.world)

        from .compiler.semantic_map import is_map, read_map  # rdflib: the drivers load without it

        if not is_map(self.ontology):
            return None
        semantic_map = read_map(self.ontology, self.reporter)
        self.reporter.check()
        return semantic_map

    @cached_property
    def world_names(self) -> dict[str, tuple[str, str, tuple[str, ...]]]:
        """The world's objects and their classes by local name, for the designators
        of a BT.CPP XML: name -> (kind, IRI, types); an object wins over a class."""
        names: dict[str, tuple[str, str, tuple[str, ...]]] = {}
        for obj in self.world.objects:  # sorted by IRI: the first of a name wins
            for t in obj.types:
                names.setdefault(local_name(t), ("class", t, ()))
        for obj in self.world.objects:
            names[local_name(obj.iri)] = ("individual", obj.iri, tuple(obj.types))
        return names
