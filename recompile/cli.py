"""`recompile FILE [options]`: argument parsing and exit codes, on the public API.

The compilation itself is recompile's public API (recompile/__init__.py);
this module adds what belongs to a process: parsing argv, colour on a
terminal, writing the output, the exit status.

Exit status: 0 success, 1 bad input / infeasible recipe / failed run, 2 usage.
Output is written only when the whole compilation succeeded; how `-o FILE`
is written (atomically, or in place for a device) is output.py's.
"""
from __future__ import annotations

import argparse
import logging
import signal
import sys

from . import CompileError, emit, match, run
from .compiler.diagnostics import Reporter, Span
from .compiler.emit import EMITTERS
from .output import OutputError, write_output
from .compiler.limits import Limits
from .session import Options, Session


# Formats that print a file or a robot as it is: nothing to match.
NO_MATCH = frozenset(fmt for fmt, emitter in EMITTERS.items() if not emitter.matches)


class _Parser(argparse.ArgumentParser):
    def error(self, message: str):  # usage errors exit 2, in our format
        self.print_usage(sys.stderr)
        sys.stderr.write(f"recompile: error: {message}\n")
        raise SystemExit(2)


def make_parser() -> argparse.ArgumentParser:
    p = _Parser(prog="recompile", description="Compile RoboEarth OWL action recipes into behaviour trees.")
    p.add_argument("path", metavar="FILE", help="recipe, ontology or robot model (Manchester, RDF/XML, Turtle), "
                   "or a BehaviorTree.CPP v4 XML tree to run")
    p.add_argument("--emit", choices=sorted(EMITTERS), default=None,
                   help="what to print (default: tree; with --run: nothing)")
    p.add_argument("-o", "--output", metavar="FILE", help="write the output to FILE instead of standard output")
    p.add_argument("-I", dest="search_path", action="append", default=[], metavar="DIR",
                   help="look for imported ontologies in DIR (repeatable)")
    p.add_argument("--recipe", metavar="NAME", help="the recipe to compile when the file has several")
    p.add_argument("--robot", metavar="FILE", help="robot self-model (SRDL) to match the recipe against")
    p.add_argument("--world", metavar="FILE", help="semantic environment map to run in (with --run)")
    p.add_argument("--format", choices=("text", "json"), default="text", help="format of --emit requirements")
    p.add_argument("-v", "--verbose", action="store_true", help="also show notes (redundant constraints, ...)")
    p.add_argument("--run", action="store_true", help="run the recipe in the PyBullet simulation")
    p.add_argument("--dry-run", action="store_true", help="with --run: run on the dry-run backend, no physics")
    p.add_argument("--gui", action="store_true", help="with --run: open PyBullet's window")
    p.add_argument("--snapshot", metavar="PNG", help="with --run: save the final scene")
    p.add_argument("--record", metavar="GIF", help="with --run: record the run (.gif or .mp4)")
    limits = Limits()
    p.add_argument("--max-depth", type=int, default=limits.max_depth, metavar="N",
                   help=f"input limit: how deeply anonymous expressions may nest (default {limits.max_depth})")
    p.add_argument("--max-expansion", type=int, default=limits.max_expansion, metavar="N",
                   help=f"input limit: characters XML entities may expand to (default {limits.max_expansion:,})")
    p.add_argument("--max-entity-depth", type=int, default=limits.max_entity_depth, metavar="N",
                   help=f"input limit: how deeply XML entities may refer to entities (default {limits.max_entity_depth})")
    p.add_argument("--max-import-size", type=int, default=limits.max_import_size, metavar="BYTES",
                   help=f"input limit: bytes of an imported file (default {limits.max_import_size:,})")
    return p


class Terminated(BaseException):
    """SIGTERM, as an exception: `-o`'s temporary file is removed on the way out."""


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
        return _main(argv, cache)
    finally:
        if previous is not None:
            signal.signal(signal.SIGTERM, previous)


def _main(argv: list[str] | None, cache) -> int:
    args = make_parser().parse_args(argv)
    # rdflib logs a traceback for every ill-typed literal it meets; the
    # compiler reports those itself (W0004, W0105, with a location), so the
    # command keeps that log quiet. (A program using the library keeps its
    # own logging set-up.)
    term_log = logging.getLogger("rdflib.term")
    term_log.propagate = False
    if not term_log.handlers:
        term_log.addHandler(logging.NullHandler())
    options = Options(path=args.path, emit=args.emit or ("none" if args.run else "tree"), output=args.output,
                      search_path=args.search_path, recipe=args.recipe, robot=args.robot, world=args.world,
                      format=args.format, verbose=args.verbose, run=args.run, gui=args.gui,
                      snapshot=args.snapshot, record=args.record, dry_run=args.dry_run,
                      limits=Limits(max_depth=args.max_depth, max_expansion=args.max_expansion,
                                    max_entity_depth=args.max_entity_depth, max_import_size=args.max_import_size))
    reporter = Reporter(verbose=args.verbose)
    session = Session(options, reporter, import_cache=cache)
    status = 0
    try:
        if options.robot and not options.run and options.emit not in NO_MATCH:
            match(session)  # a recipe this robot cannot perform is an error before anything is emitted
        data = emit(session, options.emit) if options.emit != "none" else None
        if options.run:
            status = run(session)
        if data is not None:
            if options.output:
                write_output(options.output, data)
            elif isinstance(data, bytes):
                sys.stdout.buffer.write(data)
            else:
                sys.stdout.write(data)
    except CompileError:
        status = 1
    except OutputError as exc:
        reporter.error("E0011", str(exc), Span(options.output, 0, 0))
        status = 1
    except KeyboardInterrupt:
        status = 130
    except Terminated:
        status = 143
    except Exception as exc:  # a bug of ours: say so in one line, never a traceback
        reporter.error("E0000", f"internal error: {type(exc).__name__}: {exc} (please report this)")
        status = 1
    sys.stdout.flush()
    sys.stderr.write(reporter.render(color=sys.stderr.isatty()))
    if status == 0 and reporter.has_errors:
        status = 1
    return status


def entry() -> None:
    raise SystemExit(main())


if __name__ == "__main__":
    entry()
