"""`recompile kb COMMAND ...`: the knowledge base's command line.

cli.py hands `recompile kb ...` here (a file named `kb` is `./kb`). One
function per command (`upload`, `get`, `update`, `delete`, `list`, `find`,
`query`), each taking the parsed arguments, `store` (call it for the store:
opened on first use) and the reporter and returning the exit status;
`COMMANDS` maps names to (function, how its arguments are
declared, whether it writes). The store is recompile.kb's; this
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

from .command import (Terminated, UsageParser, add_store_patience, conclude, stopped, store_patience_error,
                      use_color)
from .compiler.diagnostics import Abort, Printer, Reporter, Span, a_or_an
from .compiler.frontend.imports import ImportCache
from .kb import KBError, default_location, open_kb
from .kb.attachments import MAX_SIZE, safe_name
from .kb.entries import valid_identifier
from .kb.find import BadCriterion, Criteria, find, find_query, render_found, undefined_classes
from .kb.layout import KINDS
from .kb.prepare import UploadOptions, prepare
from .kb.query import FORMATS, render, syntax_error
from .compiler.limits import Limits
from .output import OutputError, write_files

EPILOG = """\
the knowledge base (--kb):
  a folder            an embedded store (one process at a time; others wait --kb-wait seconds)
  http://HOST:PORT    a SPARQL 1.1 server: oxigraph serve (/query, /update, /store)
  http://HOST:PORT/DS an Apache Jena Fuseki dataset DS (/DS/query, /DS/update, /DS/data)
  default: $RECOMPILE_KB, else {default}
  server credentials: RECOMPILE_KB_USER and RECOMPILE_KB_PASSWORD, or ~/.netrc

exit status: 0 success, 1 bad input or an unusable store, 2 usage error
"""


def _common() -> argparse.ArgumentParser:
    """The options every command takes."""
    p = argparse.ArgumentParser(add_help=False)
    kb = p.add_argument_group("knowledge base")
    kb.add_argument("--kb", metavar="DIR|URL", help="the store: a folder or a SPARQL 1.1 server's URL "
                    "(default: $RECOMPILE_KB, else the user's data folder)")
    add_store_patience(kb)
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


def upload(args, store, reporter: Reporter) -> int:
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
    kb = store()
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


def get(args, store, reporter: Reporter) -> int:
    identifier, version = _reference(args.ref)
    kb = store()
    stored = kb.get(identifier, version)
    if args.output is None:
        if stored.attachments:
            names = ", ".join(a.name for a in stored.attachments)
            reporter.warning("W0803", f"{identifier} has {len(stored.attachments)} attachment(s) ({names}), "
                             "written only with -o DIR", Span(args.ref, 0, 0))
        sys.stdout.buffer.write(stored.source)
        return 0
    files = stored.files()
    for name, _data in files:  # every name checked before anything is written
        if not safe_name(name):
            reporter.error("E0809", f"{identifier} names a file {name!r} that would leave {args.output}: "
                           "nothing written", Span(args.ref, 0, 0))
            return 1
    if os.path.exists(args.output) and not os.path.isdir(args.output):
        reporter.error("E0810", f"cannot write {identifier} into {args.output}: it is not a folder (-o names the "
                       "folder the entry and its attachments are written into)", Span(args.output, 0, 0))
        return 1
    try:
        os.makedirs(args.output, exist_ok=True)
        written = write_files(args.output, files)
    except (OutputError, OSError) as exc:
        reporter.error("E0810", f"cannot write {identifier} into {args.output}: "
                       f"{getattr(exc, 'strerror', None) or exc}", Span(args.output, 0, 0))
        return 1
    for path in written:
        sys.stdout.write(path + "\n")
    return 0


def update(args, store, reporter: Reporter) -> int:
    _check_identifier(args.identifier)
    kb = store()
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
        raise KBError("E0812", f"{args.identifier} is {a_or_an(current.kind)} entry, and this file holds {a_or_an(new.kind)}",
                      args.file)
    n = kb.update(args.identifier, new)
    sys.stdout.write(f"{args.identifier}@{n}\n")
    return 0


def delete(args, store, reporter: Reporter) -> int:
    _check_identifier(args.identifier)
    n = store().delete(args.identifier)
    sys.stdout.write(f"deleted {args.identifier} ({n} version{'s' if n != 1 else ''})\n")
    return 0


def list_entries(args, store, reporter: Reporter) -> int:
    rows = [("ID", "KIND", "VERSION", "DESCRIPTION")]
    rows += [(e.id, e.kind, str(e.latest), " ".join(e.description.split())) for e in store().list(args.kind)]  # one line each
    widths = [max(len(r[i]) for r in rows) for i in range(3)]
    for r in rows:
        sys.stdout.write(f"{r[0]:<{widths[0]}}  {r[1]:<{widths[1]}}  {r[2]:>{widths[2]}}  {r[3]}".rstrip() + "\n")
    return 0


def _declare_find(p):
    p.add_argument("prefix", nargs="?", metavar="ID-PREFIX", help="entries whose identifier starts so")
    p.add_argument("--label", metavar="TEXT", help="the rdfs:label of the entry's recipe, model or map "
                   "(whole label; case and runs of spaces do not matter)")
    p.add_argument("--action", metavar="CLASS", help="recipes for this action class or a specialisation")
    p.add_argument("--object", metavar="CLASS", help="recipes acting on (objectActedOn) this class or a subclass")
    p.add_argument("--model-for", metavar="CLASS", help="object models that providesModelFor this class or a subclass")
    place = p.add_argument_group("maps, by the address of a room they describe")
    place.add_argument("--room", metavar="NUMBER", help="roomNumber")
    place.add_argument("--floor", metavar="NUMBER", help="floorNumber")
    place.add_argument("--street-number", metavar="NUMBER", help="streetNumber")
    place.add_argument("--street", metavar="NAME", help="the street's rdfs:label")
    place.add_argument("--city", metavar="NAME", help="the city's rdfs:label")
    place.add_argument("--room-type", metavar="CLASS", help="the room's class or a superclass of it")
    p.add_argument("--format", choices=("text", "json"), default="text", help="one line per entry, or JSON")
    p.set_defaults(check=_check_criteria)


def _criteria(args) -> Criteria:
    return Criteria(prefix=args.prefix, label=args.label, action=args.action, object=args.object,
                    model_for=args.model_for, room=args.room, floor=args.floor, street_number=args.street_number,
                    street=args.street, city=args.city, room_type=args.room_type)


def _check_criteria(args) -> str | None:
    """A usage error in the criteria (checked before the store is opened)."""
    c = _criteria(args)
    if not c.given():
        return "find needs an ID-PREFIX or a criterion (--label, --action, --object, --model-for, --room, ...)"
    try:
        find_query(c)
    except BadCriterion as exc:
        return str(exc)
    return None


def find_entries(args, store, reporter: Reporter) -> int:
    """Print the entries meeting every criterion; as grep, none is exit 1,
    with a warning (W0831) for each class criterion that no stored ontology
    defines, naming the nearest stored classes."""
    criteria = _criteria(args)
    found = find(store(), criteria)
    sys.stdout.write(render_found(found, args.format))
    if not found:
        where = Span(args.kb or default_location(), 0, 0)
        for flag, name, nearest in undefined_classes(store(), criteria):
            hint = f": did you mean {' or '.join(nearest)}?" if nearest else ""
            reporter.warning("W0831", f"{flag} {name}: no stored ontology defines this class{hint}", where)
    return 0 if found else 1


def _declare_query(p):
    p.add_argument("sparql", nargs="?", metavar="SPARQL", help="the query (or --file)")
    p.add_argument("--file", metavar="Q.rq", help="read the query from this file")
    p.add_argument("--format", choices=FORMATS, default="table",
                   help="a SELECT as an aligned table, SPARQL results JSON or CSV (ASK: true/false or JSON)")
    p.set_defaults(check=lambda args: None if (args.sparql is None) != (args.file is None)
                   else "give the query as SPARQL or --file Q.rq (one of them)")


def query(args, store, reporter: Reporter) -> int:
    """Run a SPARQL query: SELECT as a table/JSON/CSV, ASK true/false,
    CONSTRUCT/DESCRIBE as Turtle; a malformed query is located in its text."""
    where, text = "<query>", args.sparql
    if args.file is not None:
        where = args.file
        try:
            with open(args.file, encoding="utf-8") as f:
                text = f.read()
        except (OSError, UnicodeDecodeError) as exc:
            reporter.error("E0830", f"cannot read the query: {getattr(exc, 'strerror', None) or exc}",
                           Span(args.file, 0, 0))
            return 1
    try:
        result = store().results(text)
    except KBError as exc:
        if exc.code != "E0814":
            raise
        reporter.sources[where] = text.split("\n")  # the excerpt under the diagnostic
        span, what = syntax_error(exc.message, where, text)
        reporter.error("E0814", what, span)
        return 1
    sys.stdout.write(render(result, args.format))
    return 0


# name -> (function, declare its arguments, help, writes to the store)
COMMANDS = {
    "upload": (upload, _declare_upload, "store files as new entries; prints each identifier", True),
    "get": (get, _declare_get, "an entry as the file it was, and its attachments", False),
    "update": (update, _declare_update, "add a version of an entry (earlier versions stay: ID@N)", True),
    "delete": (delete, _declare_delete, "remove an entry, every version", True),
    "list": (list_entries, _declare_list, "the entries: id, kind, latest version, description", False),
    "find": (find_entries, _declare_find, "entries by identifier prefix, label, action and object class, "
             "model, or a map's address", False),
    "query": (query, _declare_query, "run a SPARQL query over the knowledge base", False),
}


class StoreOpener:
    """`store()`: the store, opened on first use and then the same (an
    upload reads its files first, so a rejected file leaves no new store
    behind); `close()` lets it go."""

    def __init__(self, location: str, **options):
        self.location, self.options, self.kb = location, options, None

    def __call__(self):
        if self.kb is None:
            self.kb = open_kb(self.location, **self.options)
        return self.kb

    def close(self) -> None:
        if self.kb is not None:
            self.kb.close()
            self.kb = None


def _check_identifier(text: str) -> None:
    if not valid_identifier(text):
        raise KBError("E0804", f"{text!r} is no identifier: class.id, lower case letters, digits, `_` and `-`, "
                      "parts joined by `.` (cabinet.ikeaexpedit2x4)", text)


def _reference(text: str) -> tuple[str, int | None]:
    """ID or ID@N."""
    identifier, at, number = text.partition("@")
    _check_identifier(identifier)
    if not at:
        return identifier, None
    if not re.fullmatch(r"[1-9][0-9]{0,8}", number):
        raise KBError("E0804", f"{text!r}: a version is a number from 1 (ID@2)", text)
    return identifier, int(number)


def make_parser() -> argparse.ArgumentParser:
    p = UsageParser(prog="recompile kb", description="The knowledge base: upload, find and download recipes, object "
                "models, environment maps, robot self-models and ontologies.",
                epilog=EPILOG.format(default=os.path.join("~", ".local", "share", "recompile", "kb")),
                formatter_class=argparse.RawDescriptionHelpFormatter)
    sub = p.add_subparsers(dest="command", metavar="COMMAND", required=True, parser_class=UsageParser)
    common = _common()
    for name, (_function, declare, summary, _writes) in COMMANDS.items():
        declare(sub.add_parser(name, help=summary, description=summary, parents=[common]))
    p.set_defaults(parsers=sub.choices)  # each command's parser, for its usage errors
    return p


def main(argv: list[str]) -> int:
    """Run `recompile kb ARGV...` (cli.main calls it, with its SIGTERM handler in place)."""
    args, extra = make_parser().parse_known_args(argv)
    parser = args.parsers[args.command]  # a command's usage errors show that command's usage
    if extra:
        parser.error(f"unrecognized arguments: {' '.join(extra)}")
    function, _declare, _summary, writes = COMMANDS[args.command]
    if args.command == "upload" and len(args.files) > 1 and (args.identifier or args.attach):
        parser.error("--id and --attach go with one FILE")
    if (problem := store_patience_error(args)) is not None:
        parser.error(problem)
    problem = getattr(args, "check", lambda _args: None)(args)
    if problem is not None:
        parser.error(problem)
    reporter = Reporter(verbose=args.verbose)
    printer = Printer(sys.stderr.write, verbose=args.verbose, color=use_color(args.color, sys.stderr))
    location = args.kb or default_location()
    status = 1
    store = StoreOpener(location, wait=args.kb_wait, timeout=args.kb_timeout, create=writes)
    try:
        status = function(args, store, reporter)
    except KBError as exc:
        reporter.error(exc.code, exc.message, Span(exc.where or location, 0, 0))
    except Abort:
        pass
    except (KeyboardInterrupt, Terminated, Exception) as exc:
        status = stopped(exc, reporter)
    finally:
        store.close()
    return conclude(printer, reporter, status)
