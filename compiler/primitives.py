"""The primitive registry: which executable primitive performs a recipe step.

A step is grounded through its class hierarchy: the step's own class first,
then its ancestors nearest first (`Step.ancestors`), and the first class the
table knows wins. Some rules carry a condition on the step's designators
(`OpeningSomething` is `open_door` only when what it opens is articulated: a
door, drawer, cabinet...). Classes the table does not know can be grounded by
the ontology itself, the way roboearth.owl annotates `roboearth:Reaching`
with `providedByMotionPrimitive "move_gripper"`: those hints are used only
when no table rule applies, because the table is the reviewed part (the
RoboEarth file gives ClosingAGripper "open_gripper", a known bug).

Everything here is data users extend: `Registry.add_primitive`,
`Registry.add_rule`, `Registry.add_hint`. `PRIMITIVES` declares, once, each
primitive's name, its BehaviorTree.CPP node ID (`MoveBase` for `move_base`),
designator roles and resources, its CPL form and whether the simulation
performs it: the py_trees leaves (compiler/emit/leaves.py), the XML's
TreeNodesModel (emit/btcpp_xml.py), the XML reader (btcpp_reader.py) and
the CPL (emit/cpl.py) read them from here, and the backends
(runtime/dryrun.py, runtime/sim) implement them: a backend receives
`PrimitiveRequest(name=...)` (compiler/backend.py) with exactly these names,
whichever of the recipe or its XML the tree came from, and the simulation
registers each of its activities against one of these names. `ROLES` says what each
designator role is, for the XML's ports (their `type=` and description).

Resources: each primitive occupies robot resources (`base`, `arm`,
`gripper`, `head`) for its whole duration; unordered steps that need the same
resource are serialised by the tree compiler. A step's `deviceUsed` /
`bodyPartsUsed` designator that names a side (`robotRightGripper`) refines
`arm`/`gripper` to `arm:right`/`gripper:right`; an unsided resource conflicts
with every side of it (a one-armed robot's "the arm").
"""
from __future__ import annotations

import re
from dataclasses import dataclass, field
from typing import Callable, Container, Iterable

from .ir import Designator, Step, local_name
from .namespaces import KNOWROB, ROBOEARTH

PREFIXES = {"knowrob": KNOWROB, "roboearth": ROBOEARTH}


@dataclass(frozen=True)
class CplForm:
    """How the CRAM Plan Language writes a primitive (emit/cpl.py): an action
    designator `(to <its name in kebab case>)` that the plan performs;
    `at_location`, a role, says the primitive takes the robot to that
    designator's location, so it and the steps after it in a sequence are
    written `(at-location (loc) ...)`."""

    at_location: str = ""


@dataclass(frozen=True)
class Primitive:
    """A primitive's declaration (what performs it is the backends' business).

    `roles` are the designator roles (local names) it reads, `required` those
    it cannot run without; `resources` what it occupies; `seconds` its nominal
    duration (the dry-run backend's default); `attempts`/`timeout` ask the
    compiler for a Retry / Timeout decorator (timeout in seconds: simulated in
    our runtime, wall-clock when BehaviorTree.CPP runs the XML on a robot).
    `node_id` is its BehaviorTree.CPP node ID (default: the name in CamelCase);
    `cpl` its CPL form; `unavailable_in_simulation`, when set, says why the
    simulation does not perform it (runtime/sim registers an implementation
    against the name of every other one; tests/runtime/test_sim_primitives.py
    checks both ways).
    """

    name: str
    roles: tuple[str, ...]
    required: tuple[str, ...]
    resources: tuple[str, ...]
    seconds: float
    doc: str
    attempts: int = 1
    timeout: float | None = None
    node_id: str = ""
    cpl: CplForm = CplForm()
    unavailable_in_simulation: str = ""

    @property
    def simulated(self) -> bool:
        """Does recompile's simulation perform it? (`--run` without `--dry-run`
        refuses a tree that uses one it does not, before the run: E0408.)"""
        return not self.unavailable_in_simulation

    @property
    def bt_id(self) -> str:
        """The node ID in BehaviorTree.CPP XML: `node_id`, or `move_base` -> `MoveBase`."""
        return self.node_id or "".join(part[:1].upper() + part[1:] for part in self.name.split("_"))


def _p(name, roles, required, resources, seconds, doc, **kw) -> Primitive:
    return Primitive(name, tuple(roles), tuple(required), tuple(resources), seconds, doc, **kw)


# Roles every primitive accepts: what a step uses (refines resources).
COMMON_ROLES = ("deviceUsed", "bodyPartsUsed")


def without_devices(things: Iterable, devices: Container, key: Callable | None = None) -> tuple:
    """Those of `things` (what a step is said to act on) that are not among
    `devices` (what it is said to use, `COMMON_ROLES`), in their order: the
    KnowRob-era serve_drink.owl swaps objectActedOn and deviceUsed on its grasp
    step (the gripper acted on, the bottle used), so a thing used as a device
    is never taken for the object. `key`: what of a thing is compared."""
    return tuple(t for t in things if (key(t) if key is not None else t) not in devices)


@dataclass(frozen=True)
class Role:
    """What a designator role carries, as an XML port: its C++ `type` and a description."""

    type: str
    doc: str


# Designators are names (several joined by ";"); the numeric roles are literals.
ROLES: dict[str, Role] = {
    "toLocation": Role("std::string", "where: a location designator (its name, then `: relation object` facts)"),
    "objectActedOn": Role("std::string", "what: an object designator (an object or a class of objects)"),
    "deviceUsed": Role("std::string", "the device used (a side in its name picks the arm and gripper)"),
    "bodyPartsUsed": Role("std::string", "the body part used (a side in its name picks the arm and gripper)"),
    "duration": Role("double", "seconds"),
    "linearVelocity": Role("double", "m/s"),
    "angularVelocity": Role("double", "rad/s"),
}
UNKNOWN_ROLE = Role("std::string", "")

NOT_SIMULATED = "the simulation does not perform it yet (the dry run does)"

PRIMITIVES: tuple[Primitive, ...] = (
    _p("move_base", ["toLocation"], ["toLocation"], ["base"], 5.0,
       "drive the mobile base to a location", timeout=120.0, cpl=CplForm(at_location="toLocation")),
    _p("reach", ["toLocation", "objectActedOn"], ["toLocation"], ["arm"], 2.0,
       "move the hand to a pose"),
    _p("open_gripper", [], [], ["gripper"], 1.0, "open the gripper"),
    _p("grasp", ["objectActedOn"], ["objectActedOn"], ["gripper"], 1.0,
       "close the gripper until the object is held"),
    _p("release", ["objectActedOn"], [], ["gripper"], 1.0, "open the gripper and let go of the object"),
    _p("open_door", ["objectActedOn"], ["objectActedOn"], ["arm", "gripper", "base"], 6.0,
       "open an articulated object (door, drawer, cabinet)"),
    _p("close_door", ["objectActedOn"], ["objectActedOn"], ["arm", "gripper", "base"], 6.0,
       "close an articulated object"),
    _p("place", ["objectActedOn", "toLocation"], ["objectActedOn", "toLocation"], ["arm", "gripper"], 4.0,
       "put the held object down at a location"),
    _p("hand_over", ["toLocation", "objectActedOn"], ["toLocation"], ["arm", "gripper"], 4.0,
       "hold the object out at a location and let go"),
    _p("lift", ["objectActedOn", "toLocation"], ["objectActedOn"], ["arm"], 2.0, "lift the held object"),
    _p("perceive", ["objectActedOn"], ["objectActedOn"], ["head"], 1.0,
       "look for an object; succeeds when it is found", attempts=3),
    _p("wait", ["duration"], [], [], 1.0, "do nothing for a while"),
    # The corpus recipes need these too; they run on the dry-run backend only.
    _p("drive", ["linearVelocity", "angularVelocity"], [], ["base"], 1.0,
       "command a base velocity", unavailable_in_simulation=NOT_SIMULATED),
    _p("pour", ["objectActedOn", "toLocation"], ["objectActedOn"], ["arm", "gripper"], 3.0,
       "pour from the held container", unavailable_in_simulation=NOT_SIMULATED),
    _p("flip", ["objectActedOn"], ["objectActedOn"], ["arm", "gripper"], 3.0,
       "flip an object over with a tool", unavailable_in_simulation=NOT_SIMULATED),
    _p("mix", ["objectActedOn"], [], ["arm", "gripper"], 5.0, "stir ingredients together",
       unavailable_in_simulation=NOT_SIMULATED),
    _p("crack", ["objectActedOn"], ["objectActedOn"], ["arm", "gripper"], 2.0,
       "crack an egg", unavailable_in_simulation=NOT_SIMULATED),
)

# Timeouts are seconds on whichever clock runs the tree. move_base's 120 s is twice
# the longest drive the simulation allows (runtime/sim gives up after 60 s
# simulated), so it never cuts off a drive the simulation would finish, even when
# BehaviorTree.CPP drives the simulation at half real time; on a robot it is two
# minutes of wall-clock time, generous for crossing a room yet failing a stuck base.

# Objects with joints: what OpeningSomething / ClosingSomething can act on as a door.
ARTICULATED = re.compile(r"Door|Drawer|Cabinet|Cupboard|Refrigerator|Fridge|Oven|Dishwasher|Closet|Container",
                         re.IGNORECASE)


def acts_on_articulated(step: Step) -> bool:
    """True when the step's objectActedOn is (a type of) articulated object."""
    for d in step.parameters:
        if local_name(d.role) == "objectActedOn":
            names = [local_name(d.value), *(local_name(t) for t in d.types)]
            if any(ARTICULATED.search(n) for n in names):
                return True
    return False


@dataclass(frozen=True)
class Rule:
    """`action_class` (IRI) is performed by `primitive`, when `condition`
    (a predicate on the step, described by `when`) holds."""

    action_class: str
    primitive: str
    condition: Callable[[Step], bool] | None = None
    when: str = ""


RULES: tuple[tuple[str, str, Callable[[Step], bool] | None, str], ...] = (
    ("knowrob:Translation-LocationChange", "move_base", None, ""),
    ("knowrob:Reaching", "reach", None, ""),
    ("knowrob:OpeningAGripper", "open_gripper", None, ""),
    ("knowrob:ClosingAGripper", "grasp", None, ""),
    ("knowrob:GraspingSomething", "grasp", None, ""),
    ("knowrob:ReleasingGraspOfSomething", "release", None, ""),
    ("knowrob:OpeningADoor", "open_door", None, ""),
    ("knowrob:OpeningADrawer", "open_door", None, ""),
    ("knowrob:OpeningAContainerArtifact", "open_door", None, ""),
    ("knowrob:OpeningSomething", "open_door", acts_on_articulated, "it acts on an articulated object"),
    ("knowrob:ClosingADoor", "close_door", None, ""),
    ("knowrob:ClosingADrawer", "close_door", None, ""),
    ("knowrob:ClosingAContainerArtifact", "close_door", None, ""),
    ("knowrob:ClosingSomething", "close_door", acts_on_articulated, "it acts on an articulated object"),
    ("knowrob:PuttingDownAnObject", "place", None, ""),
    ("knowrob:PuttingSomethingSomewhere", "place", None, ""),
    ("knowrob:LiftingAnObject", "lift", None, ""),
    ("knowrob:Perceiving", "perceive", None, ""),
    ("knowrob:LookingForSomething", "perceive", None, ""),
    ("knowrob:Waiting", "wait", None, ""),
    ("knowrob:VelocityCommand", "drive", None, ""),
    ("knowrob:Pouring", "pour", None, ""),
    ("knowrob:FlippingAnObject", "flip", None, ""),
    ("knowrob:Mixing", "mix", None, ""),
    ("knowrob:Cracking", "crack", None, ""),
)

# Values of ontology hints (`roboearth:providedByMotionPrimitive`) -> primitive.
HINT_PROPERTIES = ("providedByMotionPrimitive", "primitive")
HINT_VALUES = {"navigate": "move_base", "move_gripper": "reach", "open_gripper": "open_gripper",
               "close_gripper": "grasp"}


def expand(curie: str) -> str:
    """`knowrob:Reaching` -> the full IRI; full IRIs pass through."""
    prefix, sep, rest = curie.partition(":")
    if sep and prefix in PREFIXES and not rest.startswith("//"):
        return PREFIXES[prefix] + rest
    return curie


@dataclass(frozen=True)
class Grounding:
    """How a step is performed: `primitive` (None: abstract), the class that
    decided it (`via`) and where the rule came from ("table" or "ontology");
    `conflict` is an ontology hint that the table overrode."""

    primitive: Primitive | None
    via: str | None = None
    source: str = ""
    conflict: str | None = None


@dataclass
class Registry:
    primitives: dict[str, Primitive] = field(default_factory=dict)
    rules: dict[str, list[Rule]] = field(default_factory=dict)
    hints: dict[str, str] = field(default_factory=dict)
    _memo: dict = field(default_factory=dict, repr=False, compare=False)

    @classmethod
    def default(cls) -> "Registry":
        reg = cls()
        for p in PRIMITIVES:
            reg.add_primitive(p)
        for cls_iri, prim, cond, when in RULES:
            reg.add_rule(cls_iri, prim, cond, when)
        for value, prim in HINT_VALUES.items():
            reg.add_hint(value, prim)
        return reg

    def add_primitive(self, primitive: Primitive) -> None:
        self.primitives[primitive.name] = primitive
        self._memo.clear()

    def by_node_id(self, node_id: str) -> Primitive | None:
        """The primitive whose BehaviorTree.CPP node ID is `node_id`, if any."""
        return next((p for p in self.primitives.values() if p.bt_id == node_id), None)

    def add_rule(self, action_class: str, primitive: str, condition=None, when: str = "") -> None:
        """Ground `action_class` (IRI or `knowrob:`/`roboearth:` CURIE) and its
        subclasses as `primitive`. Conditional rules are tried first."""
        if primitive not in self.primitives:
            raise KeyError(f"unknown primitive {primitive!r}")
        rules = self.rules.setdefault(expand(action_class), [])
        rules.append(Rule(expand(action_class), primitive, condition, when))
        rules.sort(key=lambda r: r.condition is None)
        self._memo.clear()

    def add_hint(self, value: str, primitive: str) -> None:
        """Ontology hint value (e.g. `"navigate"`) -> primitive name."""
        self.hints[value] = primitive
        self._memo.clear()

    def _from_hints(self, step: Step) -> tuple[str, str] | None:
        for prop, value in step.hints:
            if local_name(prop) in HINT_PROPERTIES:
                name = self.hints.get(value, value if value in self.primitives else None)
                if name is not None:
                    return name, value
        return None

    def ground(self, step: Step) -> Grounding:
        """The primitive that performs `step` (nearest class in the table wins;
        ontology hints when the table knows none of its classes)."""
        # Steps of one class ground alike: remember the answer unless a
        # condition on the step's designators decided it.
        key = None if step.iri in self.rules else (step.action_classes, step.ancestors, step.hints)
        if key is not None and key in self._memo:
            return self._memo[key]
        hinted = self._from_hints(step)
        found = Grounding(None)
        if hinted is not None:
            found = Grounding(self.primitives[hinted[0]], None, "ontology")
        for cls in (step.iri, *step.action_classes, *step.ancestors):
            rules = self.rules.get(cls, ())
            for rule in rules:
                if rule.condition is None or rule.condition(step):
                    conflict = None
                    if hinted is not None and hinted[0] != rule.primitive:
                        conflict = hinted[1]
                    found = Grounding(self.primitives[rule.primitive], cls, "table", conflict)
                    break
            else:
                if any(r.condition is not None for r in rules):
                    key = None
                continue
            if rule.condition is not None:
                key = None
            break
        if key is not None:
            self._memo[key] = found
        return found


_WORDS = re.compile(r"[A-Z]?[a-z]+|[A-Z]+(?![a-z])|[0-9]+")
_SIDES = {"l": "left", "left": "left", "r": "right", "right": "right"}


def side_of(*names: str) -> str | None:
    """'left' or 'right' when the words of `names` (local names of an individual
    or its classes: `PR2_r_GripperComposition`, `robotRightGripper`, `LeftHand`)
    name one side only, else None (`pr2_r_gripper_l_finger_joint` names both)."""
    sides = {_SIDES[w.lower()] for n in names for w in _WORDS.findall(n) if w.lower() in _SIDES}
    return sides.pop() if len(sides) == 1 else None


def side_of_designators(designators: tuple[Designator, ...]) -> str | None:
    """"right"/"left" when a deviceUsed/bodyPartsUsed designator names a side
    (by the words of its individual's or its classes' local names)."""
    for d in designators:
        if local_name(d.role) not in COMMON_ROLES:
            continue
        side = side_of(local_name(d.value)) or side_of(*(local_name(t) for t in d.types))
        if side:
            return side
    return None


def resources_for(primitive: Primitive, designators: tuple[Designator, ...]) -> tuple[str, ...]:
    """The primitive's resources, arm/gripper refined by a sided deviceUsed."""
    side = side_of_designators(designators)
    out = []
    for r in primitive.resources:
        out.append(f"{r}:{side}" if side and r in ("arm", "gripper") else r)
    return tuple(sorted(out))


def conflicts(a: tuple[str, ...], b: tuple[str, ...]) -> tuple[str, ...]:
    """The resources two steps would both occupy ("arm" clashes with "arm:right")."""
    out = set()
    for x in a:
        kx, _, sx = x.partition(":")
        for y in b:
            ky, _, sy = y.partition(":")
            if kx == ky and (not sx or not sy or sx == sy):
                out.add(x if len(x) >= len(y) else y)
    return tuple(sorted(out))


DEFAULT = Registry.default()
