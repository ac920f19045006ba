"""The PyBullet simulation: the robot (robot.py), the world and the primitives' backend.

robot.py wraps the mobile manipulator in a PyBullet client (see its docstring);
the world (semantic map -> scene) and the simulation backend live beside it.
"""


def make_backend(session):
    """The PyBullet backend for `--run` (see backend.py); imported lazily so that
    `import runtime.sim` does not load PyBullet."""
    from .backend import make_backend as _make

    return _make(session)


def __getattr__(name):
    if name == "SimBackend":
        from .backend import SimBackend

        return SimBackend
    raise AttributeError(name)
