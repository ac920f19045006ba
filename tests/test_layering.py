"""One-way layering, read from the source: every import statement (those
inside functions too) of compiler/, kb/, runtime/ and recompile/, every
function signature of compiler/ and kb/, and the package list of
pyproject.toml.

The layers, bottom up:
- `recompile.compiler` (compiler/) reads files and compiles; it imports no
  `recompile.runtime`, no `recompile.cli` / `recompile.session` /
  `recompile.runner`, and not the public API of the `recompile` package itself;
  its phases and emitters are functions of values: none takes the Session
  (a parameter named `session`, or annotated with one), which would hide
  what it reads from the import walk;
- `recompile.kb` (kb/) is the knowledge base, a sibling of the compiler: it
  reads uploads with the compiler's front end and extraction, and imports
  nothing above it (no runtime, no driver, not the public API); the compiler
  never imports it;
- `recompile.runtime` (runtime/) runs trees; of the compiler it imports only
  the data modules (rank 0 below: the IR, diagnostics, the declared
  primitives and the leaf <-> backend contract, the world description) and
  the leaf behaviours compiled trees are made of (emit/leaves.py), and nothing
  of the drivers;
- `recompile` (src/recompile/: the API, cli.py, session.py, matching.py,
  downloads.py, runner.py) drives them all.

Within the compiler, a phase imports only its own or earlier phases:

    rank 0  diagnostics, ir, namespaces, primitives, backend, world,   data and declarations (backend:
            sniff, limits, units, poses                                the leaf <-> backend contract;
                                                                       limits: the input limits; units:
                                                                       QUDT -> SI; poses: relativeTo chains)
    rank 1  frontend/                                                  files -> one rdflib graph
    rank 2  extract/, semantic_map, world_choice,                      graph -> recipe IR / world description / which map
            object_model, object_reader, literals                      / object models; numbers in SI, located
    rank 3  order, checks                                              ordering and parameter checks
    rank 4  srdl/                                                      self-models (also from a URDF), matching
    rank 5  plan, btcpp_reader                                         checked IR -> Plan; a BT.CPP XML read back into one
            grasping                                                   the Plan's grasps against the world of the run
    rank 6  emit/                                                      every output format

The graph emitters (emit/rdf.py, emit/manchester.py) read the front end's
graph directly and so branch off before extraction; emit/robot.py prints
self-models and requirements (srdl), emit/model.py object models. Both are earlier ranks, so allowed.
"""
from __future__ import annotations

import ast
import subprocess
import sys
import tomllib
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
# Folder -> the package name it installs as (pyproject's package-dir).
FOLDERS = {"src/recompile": "recompile", "compiler": "recompile.compiler", "kb": "recompile.kb", "runtime": "recompile.runtime",
           "grammars": "recompile.grammars", "ontology": "recompile.ontology", "recipes": "recompile.recipes"}
RANK = {"diagnostics": 0, "ir": 0, "namespaces": 0, "primitives": 0, "backend": 0, "world": 0, "sniff": 0, "limits": 0,
        "units": 0, "poses": 0, "urdf": 0, "source": 0,
        "frontend": 1, "extract": 2, "semantic_map": 2, "world_choice": 2, "object_model": 2, "object_reader": 2, "literals": 2, "order": 3, "checks": 3, "srdl": 4, "plan": 5, "grasping": 5, "btcpp_reader": 5, "emit": 6}
DATA = {name for name, rank in RANK.items() if rank == 0}
# What the runtime may use of the compiler: the data modules, and the leaf
# behaviours a compiled tree is made of (it ticks them and binds their backend).
RUNTIME_MAY_USE = {f"recompile.compiler.{name}" for name in DATA} | {"recompile.compiler.emit.leaves"}
DRIVERS = ("recompile.cli", "recompile.session", "recompile.runner")


def _module_name(path: Path) -> tuple[str, bool]:
    """(dotted name, is a package's __init__) of a source file."""
    rel = path.relative_to(ROOT)
    top = next(f for f in FOLDERS if rel.parts[:len(Path(f).parts)] == Path(f).parts)
    parts = [FOLDERS[top], *rel.with_suffix("").parts[len(Path(top).parts):]]
    if parts[-1] == "__init__":
        return ".".join(parts[:-1]), True
    return ".".join(parts), False


def _imports(path: Path) -> list[tuple[int, str]]:
    """(line, absolute module name) of every import in a file; `from X import
    y` counts as X and as X.y (y may be a module)."""
    name, is_package = _module_name(path)
    package = name if is_package else name.rpartition(".")[0]
    out = []
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"), str(path))):
        if isinstance(node, ast.Import):
            out += [(node.lineno, alias.name) for alias in node.names]
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = package.split(".")[:len(package.split(".")) - node.level + 1]
                module = ".".join(base + ([node.module] if node.module else []))
            else:
                module = node.module
            out.append((node.lineno, module))
            out += [(node.lineno, f"{module}.{alias.name}") for alias in node.names]
    return out


def _sources(folder: str) -> list[Path]:
    return sorted((ROOT / folder).rglob("*.py"))


def _phase(module: str) -> str | None:
    """The compiler phase of `recompile.compiler.X...`: X."""
    parts = module.split(".")
    return parts[2] if len(parts) > 2 and parts[:2] == ["recompile", "compiler"] else None


def _in(module: str, package: str) -> bool:
    return module == package or module.startswith(package + ".")


def _violations(folder: str, rule) -> list[str]:
    """One line per offending import statement: `path:line: ... imports ...: why`."""
    found: dict[tuple[str, int], tuple[str, str]] = {}
    for path in _sources(folder):
        name, _ = _module_name(path)
        for line, target in _imports(path):
            reason = rule(name, target)
            where = (str(path.relative_to(ROOT)), line)
            if reason and len(target) > len(found.get(where, ("", ""))[0]):
                found[where] = (target, f"{name} imports {target}: {reason}")
    return [f"{path}:{line}: {message}" for (path, line), (_, message) in sorted(found.items())]


def _compiler_rule(name: str, target: str) -> str | None:
    if _in(target, "recompile.runtime"):
        return "the compiler never imports the runtime"
    if _in(target, "recompile.kb"):
        return "the compiler never imports the knowledge base"
    if any(_in(target, d) for d in DRIVERS):
        return "the compiler never imports the drivers above it"
    if target == "recompile" or (_in(target, "recompile") and target.split(".")[1] not in
                                 ("compiler", "grammars", "ontology")):
        return "the compiler never imports the public API above it"
    own, theirs = _phase(name), _phase(target)
    if own is None or theirs is None:
        return None
    if own not in RANK:
        return f"phase {own} is not in the table of test_layering.py"
    if theirs in RANK and RANK[theirs] > RANK[own]:
        return f"phase {own} (rank {RANK[own]}) imports a later phase {theirs} (rank {RANK[theirs]})"
    return None


def _kb_rule(name: str, target: str) -> str | None:
    if _in(target, "recompile.runtime"):
        return "the knowledge base never imports the runtime"
    if any(_in(target, d) for d in DRIVERS) or target == "recompile" or (
            _in(target, "recompile") and target.split(".")[1] not in ("compiler", "kb", "grammars", "ontology")):
        return "the knowledge base imports nothing above it (no driver, not the public API)"
    return None


def _runtime_rule(name: str, target: str) -> str | None:
    if any(_in(target, d) for d in DRIVERS) or target == "recompile":
        return "the runtime never imports the drivers above it"
    if _phase(target) is not None and not any(_in(target, m) for m in RUNTIME_MAY_USE):
        return ("the runtime imports only the compiler's data modules and the compiled leaves ("
                + ", ".join(sorted(RUNTIME_MAY_USE)) + ")")
    return None


def test_the_compiler_imports_neither_the_runtime_nor_later_phases():
    assert _violations("compiler", _compiler_rule) == []


def test_the_knowledge_base_imports_nothing_above_it():
    assert _violations("kb", _kb_rule) == []


def _takes_a_session(path: Path) -> list[str]:
    """`path:line: name` of every function (lambdas too) with a parameter named
    `session` or annotated with a Session."""
    found = []
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"), str(path))):
        if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef, ast.Lambda)):
            a = node.args
            for arg in [*a.posonlyargs, *a.args, *a.kwonlyargs, a.vararg, a.kwarg]:
                if arg is None:
                    continue
                annotation = ast.unparse(arg.annotation) if arg.annotation is not None else ""
                if arg.arg == "session" or "Session" in annotation.replace("'", "").replace('"', "").split("."):
                    found.append(f"{path.relative_to(ROOT)}:{node.lineno}: {getattr(node, 'name', 'lambda')}"
                                 f"({arg.arg})")
    return found


@pytest.mark.parametrize("folder", ["compiler", "kb"])
def test_no_compiler_or_kb_function_takes_the_session(folder):
    """The compiler's phases and emitters are functions of values: the driver's
    Session (its stages, downloads, caches) is handed to none of them."""
    assert [hit for path in _sources(folder) for hit in _takes_a_session(path)] == []


def test_the_session_walker_sees_a_parameter_and_an_annotation(tmp_path, monkeypatch):
    monkeypatch.setattr(sys.modules[__name__], "ROOT", tmp_path)
    source = tmp_path / "m.py"
    source.write_text("def a(session): pass\ndef b(s: 'Session'): pass\ndef c(x, *, s: recompile.Session): pass\n"
                      "def d(sessions): pass\n", encoding="utf-8")
    assert [hit.split(": ")[1] for hit in _takes_a_session(source)] == ["a(session)", "b(s)", "c(s)"]


def test_every_compiler_phase_is_in_the_table():
    phases = {p.name.removesuffix(".py") for p in (ROOT / "compiler").iterdir()
              if (p.suffix == ".py" and p.name != "__init__.py") or (p / "__init__.py").is_file()}
    assert phases - set(RANK) == set()


def test_the_runtime_imports_only_compiler_data_and_no_driver():
    assert _violations("runtime", _runtime_rule) == []


def test_the_walker_sees_imports_inside_functions_and_relative_ones():
    """The rules are only as good as the walk: a late relative import is an import."""
    imports = {t for _, t in _imports(ROOT / "src" / "recompile" / "session.py")}
    assert "recompile.compiler.frontend.load" in imports  # `from .compiler.frontend import load`, in a method
    runtime = {t for _, t in _imports(ROOT / "runtime" / "sim" / "backend.py")}
    assert "recompile.runtime.sim.grounding" in runtime  # `from .grounding import Grounder`
    assert _compiler_rule("recompile.compiler.checks", "recompile.compiler.emit.bt")
    assert _compiler_rule("recompile.compiler.srdl.urdf", "recompile.runtime.robots")
    assert _compiler_rule("recompile.compiler.emit.bt", "recompile.session")
    assert _compiler_rule("recompile.compiler.srdl.match", "recompile.kb.supply")
    assert _kb_rule("recompile.kb.supply", "recompile.session")
    assert _kb_rule("recompile.kb.prepare", "recompile.compiler.frontend") is None
    assert _compiler_rule("recompile.compiler.emit.rdf", "recompile.compiler.frontend.rdf") is None
    assert _runtime_rule("recompile.runtime.run", "recompile.session.is_urdf")
    assert _runtime_rule("recompile.runtime.sim.backend", "recompile.compiler.frontend")
    assert _runtime_rule("recompile.runtime.sim.world", "recompile.compiler.world.MapObject") is None


def _packages_on_disk() -> set[str]:
    return {_module_name(init)[0] for folder in FOLDERS for init in (ROOT / folder).rglob("__init__.py")}


def test_pyproject_lists_every_package():
    config = tomllib.loads((ROOT / "pyproject.toml").read_text(encoding="utf-8"))["tool"]["setuptools"]
    assert config["package-dir"] == {pkg: folder for folder, pkg in FOLDERS.items()}
    assert sorted(config["packages"]) == sorted(_packages_on_disk())


@pytest.mark.parametrize("folder", sorted(FOLDERS))
def test_every_folder_with_sources_is_a_package(folder):
    """A folder of modules without __init__.py would install nothing (setuptools lists packages)."""
    for path in _sources(folder):
        assert (path.parent / "__init__.py").is_file(), path.relative_to(ROOT)


# The front end, extraction and the readers (srdl's, the semantic map's) read
# graphs; the graph emitters print them; the knowledge base (and its command
# line) reads uploaded files into graphs. Everything else works on their data.
READS_RDF = ("recompile.kb", "recompile.kb_cli", "recompile.experiment", "recompile.matching", "recompile.downloads", "recompile.compiler.frontend", "recompile.compiler.extract", "recompile.compiler.semantic_map", "recompile.compiler.object_reader",
             "recompile.compiler.srdl.knowledge", "recompile.compiler.srdl.selfmodel",
             "recompile.compiler.srdl.sources", "recompile.compiler.srdl.urdf",
             "recompile.compiler.emit.rdf", "recompile.compiler.emit.manchester")


def test_nothing_after_extraction_imports_rdflib():
    """The README's promise: the runtime, checks, plan, the tree emitters and
    the drivers load without rdflib (a fresh interpreter imports them all)."""
    modules = sorted(_module_name(path)[0] for folder in ("compiler", "kb", "runtime", "src/recompile")
                     for path in _sources(folder)
                     if not any(_in(_module_name(path)[0], r) for r in READS_RDF))
    assert "recompile.runtime.sim.world" in modules and "recompile.compiler.checks" in modules
    code = ("import importlib, sys\n"
            f"for name in {modules!r}:\n"
            "    importlib.import_module(name)\n"
            "    assert 'rdflib' not in sys.modules, name\n")
    proc = subprocess.run([sys.executable, "-c", code], cwd=ROOT, capture_output=True, text=True)
    assert proc.returncode == 0, proc.stderr[-2000:]
