"""The leaf<->backend contract under its old name.

It is declared on the compiler side (compiler/backend.py), where the compiled
leaves call it, and the runtime's backends import it from there; this module
only keeps `recompile.runtime.backend` imports working.
"""
from recompile.compiler.backend import FAILURE, RUNNING, SUCCESS, Activity, Backend, PrimitiveRequest

__all__ = ["FAILURE", "RUNNING", "SUCCESS", "Activity", "Backend", "PrimitiveRequest"]
