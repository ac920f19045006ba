"""`Options` in groups (src/recompile/session.py), and the flat keywords of the
command line and the public API they are built from."""
from __future__ import annotations

import dataclasses

import pytest

from recompile.session import InputOptions, KBOptions, MatchOptions, Options, OutputOptions, RunOptions


def test_the_flat_keywords_go_into_their_groups():
    o = Options.of("r.owl", robot="pr2.owl", world="map.owl", run=True, dry_run=True, kb="store", kb_wait=1.0,
                   download=True, emit="xml", output="out.xml", format="json", werror=True, search_path=["d"])
    assert o.input == InputOptions(path="r.owl", search_path=["d"])
    assert o.match == MatchOptions(robot="pr2.owl", world="map.owl")
    assert o.run == RunOptions(enabled=True, dry_run=True)
    assert o.kb == KBOptions(location="store", wait=1.0, download=True)
    assert o.output == OutputOptions(emit="xml", file="out.xml", format="json", werror=True)


def test_defaults_and_frozen_groups():
    o = Options.of("r.owl")
    assert (o.output.emit, o.output.format, o.kb.location, o.run.enabled) == ("tree", "text", None, False)
    with pytest.raises(dataclasses.FrozenInstanceError):
        o.match.robot = "x"  # type: ignore[misc]


def test_an_unknown_keyword_is_refused():
    with pytest.raises(TypeError, match="robto"):
        Options.of("r.owl", robto="pr2.owl")
