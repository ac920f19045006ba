"""Bundled worlds: RoboEarth semantic environment maps the simulation can run in.

`hospital_room.owl` is the default world of `recompile RECIPE --run` when the
recipe names no map of its own (compiler/world_choice.py; docs/simulation.md).
`object_classes.omn` is the class table: the physical details of object
classes that maps lack (door hinges, compartments, sizes), chosen once per
class; the session loads it with every world.
This file makes the folder a package so the maps ship as package data.
"""
from importlib.resources import files
from pathlib import Path

DEFAULT_WORLD = Path(str(files(__name__).joinpath("hospital_room.owl")))
OBJECT_CLASSES = Path(str(files(__name__).joinpath("object_classes.omn")))
