"""`recompile experiment`: the command line of the paper's experiment (recompile/experiment/).

cli.py hands `recompile experiment ...` here (a file named `experiment` is
`./experiment`). The log goes to standard output as it happens; the exit
status is 0 when both robots served the drink, 1 when one did not or the
scenario could not start (the reason on standard error), 2 on usage errors.
"""
from __future__ import annotations

import argparse
import sys

from .command import Terminated, UsageParser, add_store_patience, stopped, store_patience_error
from .compiler.diagnostics import Reporter

EPILOG = """\
the knowledge base (--kb): a folder (an embedded store) or a SPARQL 1.1 server's URL,
as for `recompile kb`; default: a new store in a temporary folder, removed afterwards.
A store that does not hold the shared files yet gets them: the recipe and recognition
models are the project's; the two hospital maps, the cabinet model and roboearth.owl are
RoboEarth's, whose unmodified copies ship with recompile (default), or are read from
--corpus DIR, a RoboEarth corpus laid out as DIR/roboearth/re_ontology/owl/ (a checkout
of github.com/vitalijs/roboearth at 652a8caf named DIR/roboearth; docs/experiment.md).

exit status: 0 both robots served the drink, 1 otherwise, 2 usage error
"""


def make_parser() -> UsageParser:
    p = UsageParser(prog="recompile experiment", formatter_class=argparse.RawDescriptionHelpFormatter,
                    description="The RoboEarth paper's experiment in simulation: two robots, two hospital rooms, "
                                "one recipe, an articulation model learned by one and used by the other.",
                    epilog=EPILOG)
    p.add_argument("--kb", metavar="DIR|URL", help="the knowledge base the robots share")
    add_store_patience(p)
    p.add_argument("--record", metavar="DIR", help="save a video of each robot's run in DIR (robotN-roomR.mp4) and a "
                   "picture of its end (robotN-roomR.png)")
    p.add_argument("--corpus", metavar="DIR", help="the RoboEarth corpus, to seed a store that lacks the shared "
                   "files from (default: the copies shipped with recompile)")
    p.add_argument("--work", metavar="DIR", help="keep the robots' downloads and what they learned in DIR "
                   "(default: a temporary folder)")
    p.add_argument("--learn", action="store_true", help="a robot that can open doors compliantly learns the "
                   "door's joint again, though the object model it downloaded holds one (the learned hinge "
                   "replaces the model's; an unchanged model makes no new version)")
    return p


def main(argv: list[str]) -> int:
    # The experiment's store, rdflib and simulation: cli.py imports this module on every start.
    from .experiment import ExperimentError, ExperimentOptions, run_experiment

    parser = make_parser()
    args = parser.parse_args(argv)
    problem = store_patience_error(args)
    if problem is not None:
        parser.error(problem)
    options = ExperimentOptions(kb=args.kb, record=args.record, corpus=args.corpus,
                                work=args.work, kb_wait=args.kb_wait, kb_timeout=args.kb_timeout,
                                learn=args.learn)

    def log(line: str) -> None:
        sys.stdout.write(line + "\n")
        sys.stdout.flush()

    try:
        status, _ = run_experiment(options, log)
        return status
    except ExperimentError as exc:
        sys.stdout.flush()
        sys.stderr.write(f"recompile experiment: error: {exc}\n")
        return 1
    except (KeyboardInterrupt, Terminated) as exc:
        return stopped(exc, Reporter())
    except Exception as exc:  # noqa: BLE001 - a bug of ours: one line, never a traceback
        sys.stdout.flush()
        sys.stderr.write(f"recompile experiment: error: internal error: {type(exc).__name__}: {exc} "
                         "(please report this)\n")
        return 1
