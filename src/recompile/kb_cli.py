"""`recompile kb COMMAND ...`: the knowledge base's command line.

cli.py hands `recompile kb ...` here (a file named `kb` is `./kb`). One
function per command (`upload`, `get`, `update`, `delete`, `list`), each
taking the parsed arguments, the open store and the reporter and returning
the exit status; `COMMANDS` maps names to (function, how its arguments are
declared, whether it writes). The store is recompile.compiler.kb's; this
module adds what belongs to a process: argv, the default location, the
environment (`$USER`), printing, exit codes. See docs/knowledge-base.md.

Exit status as the rest of the CLI: 0 success, 1 bad input or a store
that cannot be used (diagnostics say why), 2 usage.
"""
from __future__ import annotations

import argparse
import getpass
import os
import re
import sys

from .compiler.diagnostics import Abort, Printer, Reporter, Span
from .compiler.frontend.imports import ImportCache
from .compiler.kb import KBError, default_location, open_kb
from .compiler.kb.attachments import MAX_SIZE, safe_name
from .compiler.kb.entries import valid_identifier
from .compiler.kb.layout import KINDS
from .compiler.kb.prepare import UploadOptions, prepare
from .compiler.limits import Limits
from .output import OutputError, write_output

EPILOG = """\
the knowledge base (--kb):
  a folder            an embedded store (one process at a time; others wait --kb-wait seconds)
  http://HOST:PORT    a SPARQL 1.1 server: oxigraph serve (/query, /update, /store)
  http://HOST:PORT/DS an Apache Jena Fuseki dataset DS (/DS/query, /DS/update, /DS/data)
  default: $RECOMPILE_KB, else {default}
  server credentials: RECOMPILE_KB_USER and RECOMPILE_KB_PASSWORD, or ~/.netrc

exit status: 0 success, 1 bad input or an unusable store, 2 usage error
"""


class _Parser(argparse.ArgumentParser):
    def error(self, message: str):  # usage errors exit 2, in our format
        self.print_usage(sys.stderr)
        sys.stderr.write(f"{self.prog}: error: {message}\n")
        raise SystemExit(2)


def _common() -> argparse.ArgumentParser:
    """The options every command takes."""
    p = argparse.ArgumentParser(add_help=False)
    kb = p.add_argument_group("knowledge base")
    kb.add_argument("--kb", metavar="DIR|URL", help="the store: a folder or a SPARQL 1.1 server's URL "
                    "(default: $RECOMPILE_KB, else the user's data folder)")
    kb.add_argument("--kb-wait", type=float, default=10.0, metavar="SECONDS",
                    help="how long to wait for an embedded store another process holds (default 10)")
    kb.add_argument("--kb-timeout", type=float, default=10.0, metavar="SECONDS",
                    help="how long a server has to answer each request (default 10)")
    kb.add_argument("-v", "--verbose", action="store_true", help="also show notes")
    kb.add_argument("--color", choices=("auto", "always", "never"), default="auto", help="colour the diagnostics")
    return p


def _file_options(p: argparse.ArgumentParser) -> None:
    p.add_argument("--description", metavar="TEXT", help="what `list` shows (default: the entry's rdfs:label)")
    p.add_argument("--attach", nargs="+", default=[], metavar="FILE", help="binary files to store with the entry")
    p.add_argument("--uploader", metavar="NAME", help="who uploads (default: $USER)")
    p.add_argument("-I", dest="search_path", action="append", default=[], metavar="DIR",
                   help="look for the file's imports in DIR too (as `recompile -I`)")
    p.add_argument("--max-attachment-size", type=int, default=MAX_SIZE, metavar="BYTES",
                   help=f"bytes of a stored file or attachment (default {MAX_SIZE:,}: each is held in memory "
                        "and sent in one request)")


def _declare_upload(p):
    p.add_argument("files", nargs="+", metavar="FILE", help="recipe, object model, map, robot or ontology, any syntax")
    p.add_argument("--id", dest="identifier", metavar="CLASS.ID", help="the identifier (one FILE; default: "
                   "its roboearthObjID, else from its class)")
    p.add_argument("--kind", choices=KINDS, help="the kind, instead of detecting it")
    _file_options(p)


def _declare_get(p):
    p.add_argument("ref", metavar="ID[@VERSION]", help="the entry (its latest version, or VERSION)")
    p.add_argument("-o", dest="output", metavar="DIR", help="write the file and its attachments into DIR "
                   "(default: the file to standard output)")


def _declare_update(p):
    p.add_argument("identifier", metavar="ID", help="the entry to add a version to")
    p.add_argument("file", metavar="FILE", help="the new version")
    _file_options(p)


def _declare_delete(p):
    p.add_argument("identifier", metavar="ID", help="the entry to remove, every version")


def _declare_list(p):
    p.add_argument("--kind", choices=KINDS, help="only entries of this kind")


def _uploader(args) -> str:
    if args.uploader:
        return args.uploader
    try:
        return os.environ.get("USER") or getpass.getuser()
    except (OSError, KeyError):  # no user name to be had (a container without passwd entry)
        return ""


def _options(args, identifier=None, kind=None) -> UploadOptions:
    return UploadOptions(search_path=tuple(args.search_path), kind=kind, identifier=identifier,
                         description=args.description, uploader=_uploader(args), attach=tuple(args.attach),
                         max_attachment_size=args.max_attachment_size, limits=Limits())


def upload(args, kb, reporter: Reporter) -> int:
    """Read every FILE first (none is stored unless all can be), then store
    each as its own entry; print each identifier."""
    cache = ImportCache()
    ready = []
    for path in args.files:
        local = Reporter(verbose=reporter.verbose)
        try:
            ready.append(prepare(path, local, _options(args, args.identifier, args.kind), cache))
        except Abort:
            pass
        finally:
            reporter.extend(local.diagnostics)
    if reporter.has_errors:
        return 1
    seen: dict[str, str] = {}
    for path, new in zip(args.files, ready):  # an identifier taken: nothing is stored
        if new.id in seen or kb.entry(new.id) is not None:
            reporter.error("E0808", f"an entry {new.id} is already " + (f"in this upload ({seen[new.id]})" if new.id in seen
                           else f"in the knowledge base {kb.location}") + f": `recompile kb update {new.id} "
                           "FILE` adds a version, --id CLASS.ID names a new entry", Span(path, 0, 0))
        seen.setdefault(new.id, path)
    if reporter.has_errors:
        return 1
    for new in ready:
        kb.upload(new)  # (a writer that took the identifier since is E0808 too: KnowledgeBase.upload)
        sys.stdout.write(f"{new.id}\n")
    return 0


def get(args, kb, reporter: Reporter) -> int:
    identifier, version = _reference(args.ref, reporter)
    stored = kb.get(identifier, version)
    if args.output is None:
        if stored.attachments:
            names = ", ".join(a.name for a in stored.attachments)
            reporter.warning("W0803", f"{identifier} has {len(stored.attachments)} attachment(s) ({names}), "
                             "written only with -o DIR", Span(args.ref, 0, 0))
        sys.stdout.buffer.write(stored.source)
        return 0
    files = [(stored.version.file_name, stored.source)] + [(a.name, a.data or b"") for a in stored.attachments]
    for name, _data in files:  # every name checked before anything is written
        if not safe_name(name):
            reporter.error("E0809", f"{identifier} names a file {name!r} that would leave {args.output}: "
                           "nothing written", Span(args.ref, 0, 0))
            return 1
    try:
        os.makedirs(args.output, exist_ok=True)
        for name, data in files:
            target = os.path.join(args.output, *name.split("/"))
            os.makedirs(os.path.dirname(target), exist_ok=True)
            write_output(target, data)
    except (OutputError, OSError) as exc:
        reporter.error("E0810", f"cannot write {identifier} into {args.output}: "
                       f"{getattr(exc, 'strerror', None) or exc}", Span(args.output, 0, 0))
        return 1
    for name, _data in files:
        sys.stdout.write(os.path.join(args.output, *name.split("/")) + "\n")
    return 0


def update(args, kb, reporter: Reporter) -> int:
    _check_identifier(args.identifier, reporter)
    current = kb.entry(args.identifier)
    if current is None:
        raise KBError("E0803", f"no entry {args.identifier} in the knowledge base {kb.location} "
                      "(`recompile kb upload FILE` adds one)", args.identifier)
    if args.description is None:
        args.description = current.description  # a version keeps the entry's description unless given
    try:
        new = prepare(args.file, reporter, _options(args, args.identifier))
    except Abort:
        return 1
    if new.kind != current.kind:
        raise KBError("E0812", f"{args.identifier} is a {current.kind} entry, and this file holds a {new.kind}",
                      args.file)
    n = kb.update(args.identifier, new)
    sys.stdout.write(f"{args.identifier}@{n}\n")
    return 0


def delete(args, kb, reporter: Reporter) -> int:
    _check_identifier(args.identifier, reporter)
    n = kb.delete(args.identifier)
    sys.stdout.write(f"deleted {args.identifier} ({n} version{'s' if n != 1 else ''})\n")
    return 0


def list_entries(args, kb, reporter: Reporter) -> int:
    rows = [("ID", "KIND", "VERSION", "DESCRIPTION")]
    rows += [(e.id, e.kind, str(e.latest), " ".join(e.description.split())) for e in kb.list(args.kind)]  # one line each
    widths = [max(len(r[i]) for r in rows) for i in range(3)]
    for r in rows:
        sys.stdout.write(f"{r[0]:<{widths[0]}}  {r[1]:<{widths[1]}}  {r[2]:>{widths[2]}}  {r[3]}".rstrip() + "\n")
    return 0


# name -> (function, declare its arguments, help, writes to the store)
COMMANDS = {
    "upload": (upload, _declare_upload, "store files as new entries; prints each identifier", True),
    "get": (get, _declare_get, "an entry as the file it was, and its attachments", False),
    "update": (update, _declare_update, "add a version of an entry (earlier versions stay: ID@N)", True),
    "delete": (delete, _declare_delete, "remove an entry, every version", True),
    "list": (list_entries, _declare_list, "the entries: id, kind, latest version, description", False),
}


def _check_identifier(text: str, reporter: Reporter) -> None:
    if not valid_identifier(text):
        raise KBError("E0804", f"{text!r} is no identifier: class.id, lower case letters, digits, `_` and `-`, "
                      "parts joined by `.` (cabinet.ikeaexpedit2x4)", text)


def _reference(text: str, reporter: Reporter) -> tuple[str, int | None]:
    """ID or ID@N."""
    identifier, at, number = text.partition("@")
    _check_identifier(identifier, reporter)
    if not at:
        return identifier, None
    if not re.fullmatch(r"[1-9][0-9]{0,8}", number):
        raise KBError("E0804", f"{text!r}: a version is a number from 1 (ID@2)", text)
    return identifier, int(number)


def make_parser() -> argparse.ArgumentParser:
    p = _Parser(prog="recompile kb", description="The knowledge base: upload, find and download recipes, object "
                "models, environment maps, robot self-models and ontologies.",
                epilog=EPILOG.format(default=os.path.join("~", ".local", "share", "recompile", "kb")),
                formatter_class=argparse.RawDescriptionHelpFormatter)
    sub = p.add_subparsers(dest="command", metavar="COMMAND", required=True, parser_class=_Parser)
    common = _common()
    for name, (_function, declare, summary, _writes) in COMMANDS.items():
        declare(sub.add_parser(name, help=summary, description=summary, parents=[common]))
    return p


def main(argv: list[str]) -> int:
    """Run `recompile kb ARGV...` (cli.main calls it, with its SIGTERM handler in place)."""
    from .cli import Terminated

    parser = make_parser()
    args = parser.parse_args(argv)
    function, _declare, _summary, writes = COMMANDS[args.command]
    if args.command == "upload" and len(args.files) > 1 and (args.identifier or args.attach):
        parser.error("--id and --attach go with one FILE")
    if args.kb_wait < 0 or args.kb_timeout <= 0:
        parser.error("--kb-wait is 0 or more seconds, --kb-timeout more than 0")
    reporter = Reporter(verbose=args.verbose)
    color = args.color == "always" or (args.color == "auto" and sys.stderr.isatty() and not os.environ.get("NO_COLOR"))
    printer = Printer(sys.stderr.write, verbose=args.verbose, color=color)
    location = args.kb or default_location()
    status = 1
    kb = None
    try:
        kb = open_kb(location, wait=args.kb_wait, timeout=args.kb_timeout, create=writes)
        status = function(args, kb, reporter)
    except KBError as exc:
        reporter.error(exc.code, exc.message, Span(exc.where or location, 0, 0))
    except Abort:
        pass
    except KeyboardInterrupt:
        status = 130
    except Terminated:
        status = 143
    except Exception as exc:  # a bug of ours: say so in one line, never a traceback
        reporter.error("E0000", f"internal error: {type(exc).__name__}: {exc} (please report this)")
    finally:
        if kb is not None:
            kb.close()
    sys.stdout.flush()
    printer.flush(reporter)
    printer.finish(reporter)
    if status == 0 and reporter.has_errors:
        status = 1
    return status
