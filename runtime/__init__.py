"""recompile runtime: executes compiled behaviour trees.

The leaves of a compiled tree call a backend through the contract declared on
the compiler side (recompile.compiler.backend); this package implements it:
the dry-run backend (dryrun.py) and the PyBullet simulation (sim/), and runs
the tick loop (run.py). It reads no files of the user's: the compiler hands
it the world and robot descriptions as data.
"""
