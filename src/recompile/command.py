"""What the three commands (`recompile`, `recompile kb`, `recompile experiment`)
share: the usage parser, the store's patience options, colour, and how a run
ends. Its own module so that the subcommands need not import cli.py, which
dispatches to them."""
from __future__ import annotations

import argparse
import os
import sys

from .compiler.diagnostics import Printer, Reporter


class UsageParser(argparse.ArgumentParser):
    """Usage errors exit 2, in our format (`recompile kb` uses it too)."""

    def error(self, message: str):
        self.print_usage(sys.stderr)
        sys.stderr.write(f"{self.prog}: error: {message}\n")
        raise SystemExit(2)


def add_store_patience(group) -> None:
    """--kb-wait and --kb-timeout: `recompile` and `recompile kb` take them alike
    (checked by `store_patience_error`)."""
    group.add_argument("--kb-wait", type=float, default=10.0, metavar="SECONDS",
                       help="how long to wait for an embedded store another process holds (default 10)")
    group.add_argument("--kb-timeout", type=float, default=10.0, metavar="SECONDS",
                       help="how long a server has to answer each request (default 10)")


def store_patience_error(args) -> str | None:
    if args.kb_wait < 0 or args.kb_timeout <= 0:
        return "--kb-wait is 0 or more seconds, --kb-timeout more than 0"
    return None


def use_color(choice: str, stream) -> bool:
    if choice != "auto":
        return choice == "always"
    return stream.isatty() and not os.environ.get("NO_COLOR")


class Terminated(BaseException):
    """SIGTERM, as an exception: `-o`'s temporary file is removed on the way out."""


def stopped(exc: BaseException, reporter: Reporter) -> int:
    """The exit status of a run stopped by `exc`: Ctrl-C 130, SIGTERM 143, and
    anything else is a bug of ours, said in one line (E0000), never a traceback."""
    if isinstance(exc, KeyboardInterrupt):
        return 130
    if isinstance(exc, Terminated):
        return 143
    reporter.error("E0000", f"internal error: {type(exc).__name__}: {exc} (please report this)")
    return 1


def conclude(printer: Printer, reporter: Reporter, status: int) -> int:
    """Print what is left of the diagnostics, after the output; the exit status
    (an error reported makes a 0 a 1). `recompile kb` ends the same way."""
    sys.stdout.flush()
    printer.flush(reporter)
    printer.finish(reporter)
    if status == 0 and reporter.has_errors:
        status = 1
    return status
