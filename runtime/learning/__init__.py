"""What a robot learns while it acts: articulation models of the things it
opens (articulation.py), from the handle positions it observed."""
