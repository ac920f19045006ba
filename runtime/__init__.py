"""recompile runtime: executes compiled behaviour trees.

backend.py is the contract between tree leaves and whatever performs them:
the dry-run backend (dryrun.py) or the PyBullet simulation (sim/).
"""
