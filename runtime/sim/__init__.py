"""The PyBullet simulation: the robot (robot.py), the world and the primitives' backend.

robot.py wraps the mobile manipulator in a PyBullet client (see its docstring);
the world (world description -> scene, world.py) and the simulation backend
(backend.py) live beside it. `import recompile.runtime.sim` does not load
PyBullet: the backend is imported on first use.
"""


def __getattr__(name):
    if name in ("SimBackend", "make_backend", "prepare"):
        from . import backend

        return getattr(backend, name)
    raise AttributeError(name)
