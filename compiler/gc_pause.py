"""The cyclic garbage collector, paused while a stage allocates.

Loading and extraction allocate millions of small acyclic objects (tokens,
nodes, terms, spans, index dicts, IR values) and keep most of them: the
cyclic collector would rescan them again and again for nothing. Afterwards
they are all in the youngest generation, and the first collections after
the pause would walk all of them two or three times (a second each for a
10 MB file); freeze + unfreeze moves every tracked object to the oldest
generation without walking it (garbage among them is collected at the next
full collection as usual).
"""
from __future__ import annotations

import contextlib
import gc


@contextlib.contextmanager
def paused_gc():
    """Pause the collector for the `with` block; survivors go to the oldest
    generation. Nests: the outer pause decides when collection resumes."""
    enabled = gc.isenabled()
    gc.disable()
    try:
        yield
    finally:
        if not gc.get_freeze_count():  # never unfreeze what someone else froze
            gc.freeze()
            gc.unfreeze()
        if enabled:
            gc.enable()
