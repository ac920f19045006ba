"""The py_trees behaviours a compiled recipe is made of (emit/bt.py builds
them from the Plan; the runtime binds a backend to them and ticks them).

- `PrimitiveAction`: one step performed by a primitive, as compiler/primitives.py
  declares it. It never blocks: it
  asks the backend to start the primitive in `initialise()`, polls the
  activity in `update()` and stops it in `terminate()` when interrupted.
  Its designators reach it through a blackboard client with declared keys
  (`steps/<path>/<role>` in the run's namespace), so an earlier behaviour
  (perception) may refine them at run time; the compiled values are written
  there in `setup()`.
- `SetFlags`, `WaitForFlag`: synchronisation for orders that are not
  series-parallel (the N shape), through blackboard flags: a step others
  wait for is followed by a SetFlags, a waiting step preceded by a
  WaitForFlag. They are the py_trees forms of BT.CPP's builtin `Script` and
  `Precondition else="RUNNING"` (emit/btcpp_xml.py), so both trees are one design.
- `AbstractAction`: a step with neither primitive nor sub-recipe. A tree
  holding one compiles (with a warning) but must not be run.
- `SimTimeout`: a Timeout decorator on the backend's simulated clock
  (py_trees' own Timeout uses the wall clock).

Behaviours learn their backend, progress observer and blackboard namespace
through `setup(backend=..., observer=..., run_namespace=...)` (see `bind`), the
py_trees way of handing resources to a tree, so a compiled tree runs on any
backend that implements compiler/backend.py. py_trees' blackboard is one per
process: each run has a namespace of its own (`/run-<id>`), so two runs of one
recipe at once (two threads, two trees) never see each other's flags or
designators, and `release` removes a run's entries when it ends.
"""
from __future__ import annotations

import uuid
from typing import Callable, Mapping

import py_trees
from py_trees.common import Access, Status

from ..backend import FAILURE, RUNNING, SUCCESS, Backend, PrimitiveRequest
from ..ir import Designator
from ..plan import flag_script
from ..primitives import Primitive

_STATUS = {RUNNING: Status.RUNNING, SUCCESS: Status.SUCCESS, FAILURE: Status.FAILURE}

# observer(event, leaf, reason): event is "started", "success", "failure" or "stopped".
Observer = Callable[[str, "PrimitiveAction", str], None]


# The namespace of a tree set up outside a run (py_trees' own setup(), or a
# leaf ticked before bind): the blackboard's root, as one process-wide run.
ROOT_NAMESPACE = "/"


def _key_part(name: str) -> str:
    # Blackboard keys use "/" for namespaces and "." for attributes.
    return name.replace("/", "_").replace(".", "_")


def run_namespace() -> str:
    """A fresh blackboard namespace for one run of a tree (`/run-<hex>`): unique,
    so no other run, in this thread or another, writes in it."""
    return f"/run-{uuid.uuid4().hex}"


class _BlackboardUser(py_trees.behaviour.Behaviour):
    """A behaviour with one blackboard client whose keys are relative to the
    namespace of the run it is set up for."""

    bb = None  # the client, made in setup(): compiling 10,000 steps need not pay for it
    run = ROOT_NAMESPACE  # the namespace of the run the client is in

    def _attach(self, run: str, keys: Mapping[str, Access], name: str | None = None) -> None:
        """Make the client (called `name`, else the behaviour's name) for `run`
        with `keys` (relative to it), unless it is there."""
        if self.bb is not None and self.run == run:
            return
        self.release()
        self.run = run
        self.bb = self.attach_blackboard_client(name=name or self.name, namespace=run)
        for key, access in keys.items():
            self.bb.register_key(key=key, access=access)

    def release(self) -> None:
        """Unregister the client, removing the entries no other client uses."""
        if self.bb is not None:
            self.bb.unregister(clear=True)
            self.blackboards.remove(self.bb)
            self.bb = None


class PrimitiveAction(_BlackboardUser):
    """Perform one step with a primitive (its declaration: `primitive`; the
    backend is asked for it by name).

    RUNNING while the backend's activity runs; SUCCESS when it succeeded;
    FAILURE when it failed, could not be started, or raised (the exception's
    message is the reason); FAILURE too when no backend was bound by setup().
    """

    def __init__(self, step: str, primitive: Primitive, designators: Mapping[str, tuple[Designator, ...]],
                 resources: tuple[str, ...] = (), path: str | None = None, action_class: str = ""):
        super().__init__(name=step)
        self.step = step
        self.primitive = primitive.name  # what the backend is asked for, and progress lines say
        self.path = path or step
        self.action_class = action_class
        self.resources = tuple(resources)
        self.defaults = {role: tuple(ds) for role, ds in sorted(designators.items())}
        self.roles = tuple(self.defaults)
        self.namespace = "steps/" + "/".join(_key_part(p) for p in self.path.split("/"))  # in the run's
        self.backend: Backend | None = None
        self.observer: Observer | None = None
        self.activity = None
        self.reason = ""

    def setup(self, **kwargs) -> None:
        self.backend = kwargs.get("backend", self.backend)
        self.observer = kwargs.get("observer", self.observer)
        if self.roles:
            self._attach(kwargs.get("run_namespace", self.run),
                         {f"{self.namespace}/{role}": Access.WRITE for role in self.roles}, self.path)
        for role, value in self.defaults.items():
            self.bb.set(f"{self.namespace}/{role}", value, overwrite=True)

    def designators(self) -> dict[str, tuple[Designator, ...]]:
        """The current designators: the blackboard's, else the compiled ones."""
        if self.bb is None:
            return dict(self.defaults)
        out = {}
        for role in self.roles:
            try:
                out[role] = self.bb.get(f"{self.namespace}/{role}")
            except KeyError:  # someone unset it: fall back to what the recipe said
                out[role] = self.defaults[role]
        return out

    def initialise(self) -> None:
        self.activity, self.reason = None, ""
        if self.observer is not None:
            self.observer("started", self, "")
        if self.backend is None:
            self.reason = "no backend bound to the tree (call bind)"
            return
        request = PrimitiveRequest(self.primitive, self.step, self.designators(), self.resources,
                                   {"path": self.path})
        try:
            self.activity = self.backend.start(request)
        except Exception as exc:  # a backend bug or refusal is this step's failure
            self.reason = str(exc) or type(exc).__name__

    def update(self) -> Status:
        if self.activity is None:
            status = FAILURE
        else:
            try:
                status = self.activity.poll()
            except Exception as exc:
                status, self.reason = FAILURE, str(exc) or type(exc).__name__
            else:
                if status == FAILURE:
                    self.reason = getattr(self.activity, "reason", "") or "failed"
        result = _STATUS.get(status, Status.FAILURE)
        if result is not Status.RUNNING and self.observer is not None:
            self.observer("success" if result is Status.SUCCESS else "failure", self, self.reason)
        return result

    def terminate(self, new_status: Status) -> None:
        if new_status is Status.INVALID and self.status is Status.RUNNING and self.activity is not None:
            try:
                self.activity.stop()
            except Exception:  # stopping is best effort; the step is abandoned either way
                pass
            if self.observer is not None:
                self.observer("stopped", self, "interrupted")
            self.activity = None


class SetFlags(_BlackboardUser):
    """Set blackboard flags (`namespace/flag`) to `value`: the py_trees form of
    BT.CPP's `<Script code="done_b := true"/>`. SUCCESS at once.

    With True it follows a step other chains wait for; with False it starts
    a recipe's body, so every run (and every retry) starts with them clear.
    """

    def __init__(self, flags: tuple[str, ...], value: bool, namespace: str):
        super().__init__(name=flag_script(flags, value))
        self.flags = tuple(flags)
        self.value = value
        self.keys = tuple(f"{namespace}/{f}" for f in self.flags)

    def setup(self, **kwargs) -> None:
        self._attach(kwargs.get("run_namespace", self.run), dict.fromkeys(self.keys, Access.WRITE))

    def update(self) -> Status:
        if self.bb is None:
            self.setup()
        for key in self.keys:
            self.bb.set(key, self.value, overwrite=True)
        return Status.SUCCESS


class WaitForFlag(_BlackboardUser):
    """Wait until a blackboard flag is true: the py_trees form of BT.CPP's
    `<Precondition if="done_b" else="RUNNING"><AlwaysSuccess/></Precondition>`.

    RUNNING while the flag is false (or unset); SUCCESS once it is true.
    """

    def __init__(self, flag: str, namespace: str):
        super().__init__(name=f"wait until {flag}")
        self.flag = flag
        self.key = f"{namespace}/{flag}"

    def setup(self, **kwargs) -> None:
        self._attach(kwargs.get("run_namespace", self.run), {self.key: Access.READ})

    def update(self) -> Status:
        if self.bb is None:
            self.setup()
        try:
            done = bool(self.bb.get(self.key))
        except KeyError:
            done = False
        return Status.SUCCESS if done else Status.RUNNING


def flag_namespace(path: str) -> str:
    """The blackboard namespace of the flags of one recipe instance (`path`: the
    top recipe's name, then the sub-recipe steps leading to it), so a sub-recipe
    used twice has its own flags, as a BT.CPP SubTree has its own blackboard.
    Relative: the flags are in the namespace of the run."""
    return "flags/" + "/".join(_key_part(p) for p in path.split("/"))


class AbstractAction(py_trees.behaviour.Behaviour):
    """A step the registry cannot perform and no sub-recipe expands.

    Always FAILURE: running a tree with abstract actions is refused before
    the first tick (runtime/run.py); this is the last line of defence.
    """

    def __init__(self, step: str, action_class: str = "", ancestors: tuple[str, ...] = (), path: str | None = None,
                 span=None):
        super().__init__(name=step)
        self.step = step
        self.span = span  # where the recipe states the step, for diagnostics
        self.path = path or step
        self.action_class = action_class
        self.ancestors = tuple(ancestors)

    def update(self) -> Status:
        self.feedback_message = f"step {self.step} has no primitive"
        return Status.FAILURE


class SimTimeout(py_trees.decorators.Decorator):
    """Fail the decorated step when it runs longer than `seconds` of the
    backend's (simulated) time.

    FAILURE on timeout (the child is stopped) or when the child fails;
    SUCCESS when the child succeeds in time; RUNNING otherwise.
    """

    def __init__(self, name: str, child: py_trees.behaviour.Behaviour, seconds: float, path: str | None = None,
                 primitive: str = "recipe"):
        super().__init__(name=name, child=child)
        self.seconds = float(seconds)
        self.backend: Backend | None = None
        self.observer: Observer | None = None
        self.started = 0.0
        self.reason = ""
        # Progress lines name the step and its primitive ("recipe" for a sub-recipe), as the leaf's do.
        self.path = path or name
        self.primitive = primitive

    def setup(self, **kwargs) -> None:
        self.backend = kwargs.get("backend", self.backend)
        self.observer = kwargs.get("observer", self.observer)

    def initialise(self) -> None:
        self.started = self.backend.time if self.backend is not None else 0.0
        self.reason = ""

    def update(self) -> Status:
        status = self.decorated.status
        if status is Status.RUNNING and self.backend is not None \
                and self.backend.time - self.started > self.seconds:
            self.reason = f"timed out after {self.seconds:g} s"
            self.feedback_message = self.reason
            if self.observer is not None:
                self.observer("failure", self, self.reason)
            return Status.FAILURE
        return status


def bind(root: py_trees.behaviour.Behaviour, backend: Backend, observer: Observer | None = None) -> str:
    """Hand `backend` (and a progress `observer`) to every behaviour of a tree, for
    one run with a blackboard namespace of its own; returns that namespace (the
    run ends with `release`)."""
    namespace = run_namespace()
    for node in root.iterate():
        node.setup(backend=backend, observer=observer, run_namespace=namespace)
    return namespace


def release(root: py_trees.behaviour.Behaviour) -> None:
    """End a run of a tree: every behaviour's blackboard client unregistered and
    the run's entries removed (a later run binds anew)."""
    for node in root.iterate():
        if isinstance(node, _BlackboardUser):
            node.release()


def steps_of(root: py_trees.behaviour.Behaviour):
    """Every PrimitiveAction and AbstractAction under `root`, in tree order."""
    return [n for n in root.iterate() if isinstance(n, (PrimitiveAction, AbstractAction))]
