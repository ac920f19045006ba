"""Bundled worlds: RoboEarth semantic environment maps the simulation can run in.

`hospital_room.owl` is the default world of `recompile RECIPE --run` (see
docs/simulation.md). This file makes the folder a package so the maps ship
with the project as package data.
"""
from pathlib import Path

DEFAULT_WORLD = Path(__file__).resolve().parent / "hospital_room.owl"
