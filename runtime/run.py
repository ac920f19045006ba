"""The tick loop of `recompile FILE --run [--dry-run]`: tick a compiled tree to the end.

One progress line per step start and end, on standard output:

    [   2.00 s] GraspBottle/ReachToApproachPose  reach  started
    [   4.00 s] GraspBottle/ReachToApproachPose  reach  success
    [   9.10 s] GraspBottle/CloseGripper  grasp  failure: nothing between the fingers

then a summary, `success: ServeADrink in 43.2 s simulated, 2.1 s wall
(real-time factor 20.6)` or `failure: step PATH (primitive): reason`, and
the exit status (0 success, 1 failure). A tree with abstract actions is
refused before the first tick. The loop calls `backend.advance()` after every
tree tick; it gives up after `MAX_SECONDS` of simulated time. The driver
that compiles, matches and picks the backend is src/recompile/runner.py.
"""
from __future__ import annotations

import sys
import time as wallclock

from py_trees.common import Status

from recompile.compiler.diagnostics import Reporter

from recompile.compiler.emit.leaves import AbstractAction, bind, release, steps_of

MAX_SECONDS = 3600.0


class Progress:
    """The observer the leaves report to: prints lines, remembers the failure."""

    def __init__(self, backend, out=None):
        self.backend = backend
        self.out = out if out is not None else sys.stdout
        self.failure: tuple[str, str, str] | None = None  # path, primitive, reason

    def __call__(self, event: str, leaf, reason: str) -> None:
        detail = f"{event}: {reason}" if event == "failure" and reason else event
        self.out.write(f"[{self.backend.time:8.2f} s] {leaf.path}  {leaf.primitive}  {detail}\n")
        if event == "failure":
            self.failure = (leaf.path, leaf.primitive, reason or "failed")


def refuse_abstract(root, reporter: Reporter) -> bool:
    """Report the abstract actions of a tree; True when there are any."""
    abstract = [n for n in steps_of(root) if isinstance(n, AbstractAction)]
    if abstract:
        names = ", ".join(n.path for n in abstract)
        spans = [n.span for n in abstract if n.span is not None]
        reporter.error("E0404", f"cannot run {root.name}: no primitive performs step"
                       f"{'s' if len(abstract) > 1 else ''} {names}", spans[0] if spans else None,
                       notes=("the warnings W0401 name their classes; add a primitive rule to run them",))
    return bool(abstract)


def _tick(tree, backend, max_seconds: float) -> tuple[Status, str | None]:
    """Tick until the tree ends, the backend fails or the time is up; the root's
    last status and the failure line when the run was cut short (None when not)."""
    name = tree.root.name
    while True:
        tree.tick()
        status = tree.root.status
        if status is not Status.RUNNING:
            return status, None
        try:
            backend.advance()
        except Exception as exc:  # the world broke: the running steps fail with it
            tree.root.stop(Status.INVALID)
            return status, f"failure: the backend failed: {exc}"
        if backend.time > max_seconds:
            tree.root.stop(Status.INVALID)
            return status, f"failure: {name} did not finish within {max_seconds:g} s simulated"


def run_tree(tree, backend, reporter: Reporter, out=None, max_seconds: float = MAX_SECONDS) -> int:
    """Tick `tree` on `backend` until it succeeds or fails; 0 or 1."""
    out = out if out is not None else sys.stdout
    if refuse_abstract(tree.root, reporter):
        return 1
    progress = Progress(backend, out)
    bind(tree.root, backend, progress)
    started = wallclock.perf_counter()
    try:
        status, failure = _tick(tree, backend, max_seconds)
    finally:
        release(tree.root)  # the run's blackboard entries go with it
    name = tree.root.name  # the recipe's
    wall = wallclock.perf_counter() - started
    if failure is None and status is Status.SUCCESS:
        sim = backend.time
        factor = f"{sim / wall:.1f}" if wall > 0 else "inf"
        out.write(f"success: {name} in {sim:.1f} s simulated, {wall:.1f} s wall (real-time factor {factor})\n")
        return 0
    if failure is None:
        if progress.failure is not None:
            path, primitive, reason = progress.failure
            failure = f"failure: step {path} ({primitive}): {reason}"
        else:
            failure = f"failure: {name} failed"
    out.write(failure + "\n")
    return 1
