"""`--emit json`: the checked recipe IR (schema in compiler/ir.py and docs/ir.md)."""
from ..ir import Recipe, to_json


def emit_json(recipe: Recipe) -> str:
    """`--emit json`."""
    return to_json(recipe)
