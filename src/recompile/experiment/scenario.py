"""What the experiment is made of: the two robots, their rooms, and what other robots shared.

The paper's Section X: a PR2 in room 3001 of the IAS hospital map and an
Amigo in room 03.07.011 of the FMI one, one recipe, the same cabinet class
(IkeaExpedit2x4) in both rooms. Here they are the project's PR2-like and
Amigo-like robots (runtime/robots/, docs/robot.md); the first has a wrist
force-torque sensor and a compliant arm controller, the second has not.

The knowledge base starts with what other robots shared (uploaded when the
store does not have it yet): the serve-a-drink recipe (recipes/), the two
hospital maps and the cabinet's object model from the RoboEarth corpus
(their real files, without any articulation model), the ontology they
import (roboearth.owl), and recognition models for the bottle and the bed
(recipes/models/). The four RoboEarth files ship with the package as
unmodified copies (recipes/corpus/, SOURCES.md there: repository, commit,
path, licence), so the experiment needs nothing but an install; `--corpus
DIR` reads them from a corpus folder instead, laid out as the repository is
(DIR/roboearth/re_ontology/owl/).
"""
from __future__ import annotations

from dataclasses import dataclass
from importlib.resources import files
from pathlib import Path

RECIPES = Path(str(files("recompile.recipes")))
SHIPPED = Path(str(files("recompile.recipes.corpus")))  # the RoboEarth files the package ships
ROBOTS = Path(str(files("recompile.runtime.robots")))

RECIPE = RECIPES / "serve_a_drink.owl"  # the recipe the robots share, and look for by its label
MAPS = "roboearth/re_ontology/owl"
RECIPE_LABEL = "serve a drink"
CABINET = "cabinet.ikeaexpedit2x4"  # the corpus's roboearthObjID of the cabinet model


@dataclass(frozen=True)
class Robot:
    """One robot of the experiment, in the room it works in."""

    number: int
    name: str
    urdf: Path
    self_model: Path  # generated from the URDF (compiler/srdl/urdf.py), world-independent
    room: str  # its room number, as the map's roomNumber states it


ROBOTS_IN_ROOMS = (
    Robot(1, "PR2-like", ROBOTS / "pr2_like.urdf", ROBOTS / "pr2_like.owl", "3001"),
    Robot(2, "Amigo-like", ROBOTS / "amigo_like.urdf", ROBOTS / "amigo_like.owl", "03.07.011"),
)


@dataclass(frozen=True)
class Shared:
    """A file another robot shared: the project's own (`path` absolute), or
    a RoboEarth file (`path` relative to a corpus folder; the package ships
    a copy under its name in recipes/corpus/)."""

    what: str
    path: Path
    in_corpus: bool
    # The robots look for it (the recipe by label, a map by room) and take the one
    # shared for the experiment: stored beside another file holding its identifier.
    looked_for: bool = False

    def where(self, corpus: Path | None) -> Path:
        """The file to read: the project's own; of a RoboEarth file, the
        corpus's when a corpus folder is given, else the shipped copy."""
        if not self.in_corpus:
            return self.path
        return SHIPPED / self.path.name if corpus is None else corpus / self.path


SHARED = (
    Shared("the recipe", RECIPE, False, looked_for=True),
    Shared("the map of room 3001 (IAS)", Path(MAPS) / "ias_hospital_room.owl", True, looked_for=True),
    Shared("the map of room 03.07.011 (FMI)", Path(MAPS) / "fmi_hospital_room.owl", True, looked_for=True),
    Shared("the cabinet's object model (no articulation model)", Path(MAPS) / "cabinet_model.owl", True),
    Shared("the RoboEarth ontology the maps import", Path(MAPS) / "roboearth.owl", True),
    Shared("a recognition model for the bottle", RECIPES / "models" / "drinking_bottle.owl", False),
    Shared("a recognition model for the bed", RECIPES / "models" / "bed.owl", False),
)
