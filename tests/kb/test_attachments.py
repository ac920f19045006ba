"""Which names may be written under `get -o DIR` (kb/attachments.py)."""
from __future__ import annotations

import pytest

from recompile.kb.attachments import safe_name


@pytest.mark.parametrize("name", ["bottle.stl", "models/bottle.stl", "a b.kmz", "Küche.png", "x..y"])
def test_plain_relative_names_are_safe(name):
    assert safe_name(name)


@pytest.mark.parametrize("name", ["", "..", "../x", "a/../../x", "/etc/passwd", "C:/x", "a\\b", "a\x00b", "a\nb",
                                  "./x", "a//b", "a/"])
def test_names_that_could_leave_the_folder_are_not(name):
    assert not safe_name(name)
