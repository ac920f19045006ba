"""`--emit json`: the checked recipe IR (schema in compiler/ir.py and docs/ir.md)."""
from ..ir import to_json


def emit_json(session) -> str:
    return to_json(session.recipe)
