"""DOT string literals, shared by the recipe drawing (emit/dot.py) and the
tree drawing beside it (emit/tree_dot.py), which dot.py itself imports."""
from __future__ import annotations


def quote(text: str) -> str:
    """A DOT string literal."""
    return '"' + text.replace("\\", "\\\\").replace('"', '\\"').replace("\n", "\\n") + '"'
