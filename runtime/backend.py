"""The leaf<->backend contract, as the runtime's backends implement it.

It is declared on the compiler side (compiler/backend.py), where the
compiled leaves call it; this module names it for the runtime.
"""
from recompile.compiler.backend import FAILURE, RUNNING, SUCCESS, Activity, Backend, PrimitiveRequest

__all__ = ["FAILURE", "RUNNING", "SUCCESS", "Activity", "Backend", "PrimitiveRequest"]
