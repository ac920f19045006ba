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
(recipes/models/). The corpus is not part of the package: its folder is
given (`--corpus`), and needed only while the store lacks these entries.
"""
from __future__ import annotations

from dataclasses import dataclass
from importlib.resources import files
from pathlib import Path

RECIPES = Path(str(files("recompile.recipes")))
ROBOTS = Path(str(files("recompile.runtime.robots")))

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
    """A file another robot shared: bundled (`path` absolute) or in the corpus (`path` relative to it)."""

    what: str
    path: Path
    in_corpus: bool

    def where(self, corpus: Path | None) -> Path | None:
        if not self.in_corpus:
            return self.path
        return None if corpus is None else corpus / self.path


SHARED = (
    Shared("the recipe", RECIPES / "serve_a_drink.owl", False),
    Shared("the map of room 3001 (IAS)", Path(MAPS) / "ias_hospital_room.owl", True),
    Shared("the map of room 03.07.011 (FMI)", Path(MAPS) / "fmi_hospital_room.owl", True),
    Shared("the cabinet's object model (no articulation model)", Path(MAPS) / "cabinet_model.owl", True),
    Shared("the RoboEarth ontology the maps import", Path(MAPS) / "roboearth.owl", True),
    Shared("a recognition model for the bottle", RECIPES / "models" / "drinking_bottle.owl", False),
    Shared("a recognition model for the bed", RECIPES / "models" / "bed.owl", False),
)
