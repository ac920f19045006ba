"""`recompile FILE... [options]`: argument parsing and exit codes, on the public API.

The compilation itself is recompile's public API (recompile/__init__.py);
this module adds what belongs to a process: parsing argv (and refusing
flags that would do nothing), standard input, colour on a terminal, printing
the diagnostics in the order things happen, writing the output, the exit
status. See docs/cli.md.

Exit status: 0 success, 1 bad input / infeasible recipe / failed run, 2 usage.
Output is written only when the whole compilation succeeded; how `-o FILE`
is written (atomically, or in place for a device) is output.py's.
"""
from __future__ import annotations

import argparse
import logging
import os
import signal
import sys

from . import CompileError, __version__, emit, match, run, tree
# Also the names `recompile kb` and the tests once took from here.
from .command import (Terminated, UsageParser, add_store_patience, conclude, stopped, store_patience_error,  # noqa: F401
                      use_color)
from .compiler.diagnostics import Printer, Reporter, Span
from .compiler.emit import EMITTERS
from .compiler.limits import MAX_DEPTH, Limits
from .experiment_cli import main as experiment_main
from .output import OutputError, write_output
from .session import Options, Session, is_urdf

# Formats that print a file or a robot as it is: nothing to match.
NO_MATCH = frozenset(fmt for fmt, emitter in EMITTERS.items() if not emitter.matches)
# Flags that only mean something to a run.
RUN_ONLY = ("--world", "--gui", "--snapshot", "--record", "--dry-run")
# What --snapshot and --record write: (the suffixes, said as a user reads them).
PICTURES = {"--snapshot": ((".png",), "a PNG picture (.png)"),
            "--record": ((".gif", ".mp4"), "a GIF animation (.gif) or an MP4 video (.mp4)")}

EPILOG = """\
formats (--emit):
{formats}

examples:
  recompile recipes/serve_a_drink.owl                      print the behaviour tree
  recompile serve_drink.owl -I corpus --robot PR2.owl --emit requirements
                                                           can this robot do it? why not?
  recompile recipes/serve_a_drink.owl --run --record run.gif
                                                           run it in PyBullet, recording

commands (a file named kb or experiment is ./kb or ./experiment):
  recompile kb COMMAND ...  the knowledge base: upload, get, find, ... (kb --help)
  recompile experiment ...  the paper's two-robot experiment (experiment --help)

exit status:
  0  success
  1  bad input, an infeasible recipe, or a failed run (the diagnostics say why)
  2  usage error
"""


def make_parser() -> argparse.ArgumentParser:
    formats = "\n".join(f"  {name:<13}{e.summary}" for name, e in sorted(EMITTERS.items()))
    p = UsageParser(prog="recompile", description="Compile RoboEarth OWL action recipes into behaviour trees.",
                epilog=EPILOG.format(formats=formats), formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--version", action="version", version=f"recompile {__version__}")
    inp = p.add_argument_group("input")
    inp.add_argument("paths", nargs="+", metavar="FILE",
                     help="recipe, ontology or robot model (Manchester, RDF/XML, Turtle; `-` reads standard "
                          "input), or a BehaviorTree.CPP v4 XML tree to run; several FILEs are merged as "
                          "imports are, the first one's recipe is compiled")
    inp.add_argument("-I", dest="search_path", action="append", default=[], metavar="DIR",
                     help="look for imported ontologies in DIR (repeatable; after the importing file's own "
                          "folder, in the order given, before the bundled vocabulary)")
    inp.add_argument("--recipe", metavar="NAME", help="the recipe to compile when the files have several")
    inp.add_argument("--stdin-name", metavar="NAME", default="<stdin>",
                     help="the name of standard input in diagnostics (default: <stdin>)")
    out = p.add_argument_group("output")
    out.add_argument("--emit", choices=sorted(EMITTERS), default=None, metavar="FORMAT",
                     help="what to print, one of the formats below (default: tree; with --run: nothing)")
    out.add_argument("-o", "--output", metavar="FILE", help="write the output to FILE instead of standard output")
    out.add_argument("--format", choices=("text", "json"), default=None,
                     help="text (default) or json, for --emit robot, requirements and model")
    out.add_argument("-v", "--verbose", action="store_true", help="also show notes (redundant constraints, ...)")
    out.add_argument("-Werror", "--strict", dest="werror", action="store_true",
                     help="treat every warning as an error (exit 1)")
    out.add_argument("--color", choices=("auto", "always", "never"), default="auto",
                     help="colour the diagnostics (auto: on a terminal, unless NO_COLOR is set)")
    robot = p.add_argument_group("robot")
    robot.add_argument("--robot", metavar="FILE",
                       help="robot self-model (SRDL) or URDF to match the recipe against")
    robot.add_argument("--world", metavar="FILE",
                       help="semantic environment map to run in (with --run; a URDF robot: what it perceives; "
                            "--emit model: where the modelled objects are)")
    kb = p.add_argument_group("knowledge base (recompile kb --help for its own commands)")
    kb.add_argument("--kb", metavar="DIR|URL",
                    help="look up imports no folder provides, and what the robot lacks, in this knowledge base "
                         "(a folder or a SPARQL 1.1 server's URL)")
    kb.add_argument("--download", action="store_true",
                    help="with --kb and --robot: fetch the entries that supply what the robot lacks, and match "
                         "again")
    kb.add_argument("--download-dir", metavar="DIR",
                    help="where --download writes them (default: the user's data folder, recompile/downloads)")
    add_store_patience(kb)
    sim = p.add_argument_group("run")
    sim.add_argument("--run", action="store_true", help="run the recipe in the PyBullet simulation")
    sim.add_argument("--dry-run", action="store_true", help="with --run: run on the dry-run backend, no physics")
    sim.add_argument("--gui", action="store_true", help="with --run: open PyBullet's window")
    sim.add_argument("--snapshot", metavar="PNG", help="with --run: save the final scene")
    sim.add_argument("--record", metavar="GIF", help="with --run: record the run (.gif or .mp4)")
    bounds = p.add_argument_group("input limits (a file beyond one is a located error naming the limit)")
    limits = Limits()
    bounds.add_argument("--max-depth", type=_depth, default=limits.max_depth, metavar="N",
                        help=f"how deeply anonymous expressions may nest (default {limits.max_depth}, "
                             f"from 1 to {MAX_DEPTH})")
    bounds.add_argument("--max-expansion", type=int, default=limits.max_expansion, metavar="N",
                        help=f"characters XML entities may expand to (default {limits.max_expansion:,})")
    bounds.add_argument("--max-entity-depth", type=int, default=limits.max_entity_depth, metavar="N",
                        help=f"how deeply XML entities may refer to entities (default {limits.max_entity_depth})")
    bounds.add_argument("--max-import-size", type=int, default=limits.max_import_size, metavar="BYTES",
                        help=f"bytes of an imported file (default {limits.max_import_size:,})")
    return p


def _depth(text: str) -> int:
    """`--max-depth N`: a whole number from 1 to MAX_DEPTH; else a usage error
    (argparse's ArgumentTypeError, exit 2) saying why."""
    try:
        depth = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"invalid int value: {text!r}") from None
    if depth < 1:
        raise argparse.ArgumentTypeError(f"{depth}: the nesting limit is at least 1")
    if depth > MAX_DEPTH:
        raise argparse.ArgumentTypeError(f"{depth}: the nesting limit is at most {MAX_DEPTH} (deeper, Python's "
                                         "stack runs out in the RDF parsers and writers before the limit is reached)")
    return depth


def _usage_errors(args) -> str | None:
    """Flags that would silently do nothing: refused, naming the flag."""
    urdf_robot = (args.robot is not None and is_urdf(args.robot)) or (
        args.emit == "robot" and args.robot is None and is_urdf(args.paths[0]))
    if not args.run:
        given = [flag for flag in RUN_ONLY if getattr(args, flag[2:].replace("-", "_")) not in (None, False)]
        if given == ["--world"] and (urdf_robot or args.emit == "model"):
            given = []  # a URDF robot perceives the world it would run in; a map places object models
        if given:
            return f"{given[0]} only means something with --run"
    for flag, value, writes in (("--snapshot", args.snapshot, PICTURES["--snapshot"]),
                                ("--record", args.record, PICTURES["--record"])):
        if value is not None and os.path.splitext(value)[1].lower() not in writes[0]:
            suffix = os.path.splitext(value)[1] or "a name without a suffix"
            return f"{flag} writes {writes[1]}, not {suffix}"
    if args.dry_run:
        for flag in ("--snapshot", "--record"):
            if getattr(args, flag[2:]) is not None:
                return f"{flag} needs the simulation: the dry run has no scene to show (drop --dry-run)"
    if args.format is not None:
        emitter = EMITTERS.get(args.emit or "tree")
        if args.format not in emitter.formats:
            takes = ", ".join(f"--emit {name}" for name, e in sorted(EMITTERS.items()) if e.formats)
            return f"--format goes with {takes}"
    if args.kb is None:
        for flag in ("--download", "--download-dir"):
            if getattr(args, flag[2:].replace("-", "_")) not in (None, False):
                return f"{flag} needs --kb (where to download from)"
    elif args.download_dir is not None and not args.download:
        return "--download-dir only means something with --download"
    if (problem := store_patience_error(args)) is not None:
        return problem
    if args.download and args.robot is None:
        return "--download needs --robot: it fetches what matching finds the robot lacks"
    if args.paths.count("-") > 1:
        return "standard input (-) can be read only once"
    return None


def _terminate(signum, frame):
    raise Terminated()


def main(argv: list[str] | None = None, cache=None) -> int:
    """Run the command line; `cache` (an ImportCache) lets several in-process
    runs share what they read of imported files, as the tests do."""
    # Process-wide effects belong here and nowhere else: the SIGTERM handler
    # (SIGINT is Python's KeyboardInterrupt already), put back on return.
    try:
        previous = signal.signal(signal.SIGTERM, _terminate)
    except ValueError:  # not the main thread: leave signals alone
        previous = None
    try:
        argv = sys.argv[1:] if argv is None else argv
        if argv[:1] == ["kb"]:  # `recompile kb COMMAND ...`; a file named kb is ./kb
            # Only here: the knowledge base's commands load the store and rdflib, which
            # compiling a file without them never needs.
            from .kb_cli import main as kb_main

            return kb_main(argv[1:])
        if argv[:1] == ["experiment"]:  # `recompile experiment ...`; a file named experiment is ./experiment
            import_pybullet_quietly()  # the experiment simulates
            return experiment_main(argv[1:])
        return _main(argv, cache)
    finally:
        if previous is not None:
            signal.signal(signal.SIGTERM, previous)


def _main(argv: list[str] | None, cache) -> int:
    parser = make_parser()
    args = parser.parse_args(argv)
    # rdflib logs a traceback for every ill-typed literal it meets; the
    # compiler reports those itself (W0004, W0105, with a location), so the
    # command keeps that log quiet. (A program using the library keeps its
    # own logging set-up.)
    term_log = logging.getLogger("rdflib.term")
    term_log.propagate = False
    if not term_log.handlers:
        term_log.addHandler(logging.NullHandler())
    problem = _usage_errors(args)
    if problem is not None:
        parser.error(problem)
    paths = [args.stdin_name if p == "-" else p for p in args.paths]
    data = None
    if "-" in args.paths:
        data = sys.stdin.buffer.read()
        if args.paths[0] != "-":  # only the first FILE is read from bytes in hand
            parser.error("standard input (-) must be the first FILE")
    options = Options.of(paths[0], also=paths[1:], data=data,
                         emit=args.emit or ("none" if args.run else "tree"), output=args.output,
                         search_path=args.search_path, recipe=args.recipe, robot=args.robot, world=args.world,
                         format=args.format or "text", verbose=args.verbose, werror=args.werror, run=args.run,
                         gui=args.gui, snapshot=args.snapshot, record=args.record, dry_run=args.dry_run,
                         kb=args.kb, kb_wait=args.kb_wait, kb_timeout=args.kb_timeout, download=args.download,
                         download_dir=args.download_dir,
                         limits=Limits(max_depth=args.max_depth, max_expansion=args.max_expansion,
                                       max_entity_depth=args.max_entity_depth, max_import_size=args.max_import_size))
    if options.run.enabled and not options.run.dry_run:
        import_pybullet_quietly()
    reporter = Reporter(verbose=args.verbose, werror=args.werror)
    for folder in args.search_path:  # a folder that is not there provides nothing: said, then the compile goes on
        if not os.path.isdir(folder):
            what = "is not a folder" if os.path.exists(folder) else "does not exist"
            reporter.warning("W0007", f"-I {folder}: {what}; imports are not looked for there", Span(folder, 0, 0))
    if data is not None:  # standard input: its lines are shown under its diagnostics
        reporter.remember_source(args.stdin_name, data.decode("utf-8", errors="replace"))
    printer = Printer(sys.stderr.write, verbose=args.verbose, werror=args.werror,
                      color=use_color(args.color, sys.stderr))
    session = Session(options, reporter, import_cache=cache)
    status = 0
    try:
        if options.match.robot and not options.run.enabled and options.output.emit not in NO_MATCH:
            match(session)  # a recipe this robot cannot perform is an error before anything is emitted
        output = emit(session, options.output.emit) if options.output.emit != "none" else None
        if options.run.enabled:
            tree(session)  # the run's tree compiles before anything is printed
        # What compiling gave is printed (or written) before the robot moves,
        # so with --run the summary line stays the last of standard output.
        if output is not None:  # (--emit requirements of an infeasible recipe: the report, and exit 1)
            if options.output.file:
                write_output(options.output.file, output)
            elif isinstance(output, bytes):
                sys.stdout.buffer.write(output)
            else:
                sys.stdout.write(output)
        if options.run.enabled:
            # What compiling found is shown before the robot moves; the run's
            # own diagnostics as they occur.
            sys.stdout.flush()
            printer.flush(reporter)
            reporter.listener = lambda: printer.flush(reporter)
            status = run(session)
            sys.stdout.flush()
    except CompileError:
        status = 1
    except OutputError as exc:
        reporter.error("E0011", str(exc), Span(options.output.file, 0, 0))
        status = 1
    except (KeyboardInterrupt, Terminated, Exception) as exc:
        status = stopped(exc, reporter)
    reporter.listener = None
    return conclude(printer, reporter, status)


def import_pybullet_quietly() -> None:
    """Import PyBullet, which prints its build date from C (past sys.stdout and
    sys.stderr) when first imported, with file descriptors 1 and 2 on the null
    device meanwhile: a process-wide effect, so the command's and never the
    library's. Nothing happens when it is imported already, or not installed
    (the run reports that, E0406)."""
    if "pybullet" in sys.modules:
        return
    sys.stdout.flush()
    sys.stderr.flush()
    try:
        saved = [os.dup(1), os.dup(2)]
        devnull = os.open(os.devnull, os.O_WRONLY)
    except OSError:  # no real file descriptors: nothing to keep clean
        return
    os.dup2(devnull, 1)
    os.dup2(devnull, 2)
    try:
        import pybullet  # noqa: F401
    except ImportError:
        pass
    finally:
        os.dup2(saved[0], 1)
        os.dup2(saved[1], 2)
        for fd in saved + [devnull]:
            os.close(fd)


def entry() -> None:
    raise SystemExit(main())


if __name__ == "__main__":
    entry()
