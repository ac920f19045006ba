"""Which stored map a robot takes among several (kb/maps.py choose_map),
on both stores: the semantic environment map, by its kind and class and the
objects it poses; the others passed over with the reason; the same answer
whatever order the candidates come in. And `--download` of a map through it
(src/recompile/downloads.py look_elsewhere): one map is fetched, note N0844 names the others."""
from __future__ import annotations

from support import ROOT, run_cli

from recompile.kb import open_kb
from recompile.kb.find import Criteria, find
from recompile.kb.maps import choose_map

SHIPPED = ROOT / "recipes" / "corpus"
BUNDLED_WORLD = ROOT / "runtime" / "worlds" / "hospital_room.owl"
ROOM = """@prefix knowrob: <http://knowrob.org/kb/knowrob.owl#> .
@prefix roboearth: <http://www.roboearth.org/kb/roboearth.owl#> .
@prefix : <http://example.org/{name}#> .
<http://example.org/{name}> a <http://www.w3.org/2002/07/owl#Ontology> .
:room a knowrob:HospitalRoom ; knowrob:roomNumber "3001" ; knowrob:describedInMap :map .
:map a {cls} .
"""


def upload(kb_location, path) -> str:
    told = run_cli("kb", "upload", str(path), "--kb", kb_location, "-I", str(SHIPPED))
    assert told.status == 0, told.err
    return told.out.split()[0]


def stored_rooms(kb_location, tmp_path) -> dict[str, str]:
    """Five entries describing room 3001 and one recipe: name -> identifier."""
    files = {"ias": SHIPPED / "ias_hospital_room.owl", "bundled": BUNDLED_WORLD,
             "recipe": ROOT / "recipes" / "serve_a_drink.owl"}
    for name, cls in (("grid", "roboearth:OccupancyGridMap"), ("bare", "knowrob:SemanticEnvironmentMap"),
                      ("nothing", "knowrob:HospitalRoom")):
        path = tmp_path / f"{name}.ttl"
        path.write_text(ROOM.format(name=name, cls=cls), encoding="utf-8")
        files[name] = path
    upload(kb_location, SHIPPED / "roboearth.owl")
    return {name: upload(kb_location, path) for name, path in files.items()}


def test_the_semantic_map_is_chosen_and_the_others_are_passed_over_with_why(kb_location, tmp_path):
    ids = stored_rooms(kb_location, tmp_path)
    with open_kb(kb_location) as kb:
        found = [f.id for f in find(kb, Criteria(room="3001"))]
        assert sorted(found) == sorted(i for name, i in ids.items() if name != "recipe")
        choice = choose_map(kb, found + [ids["recipe"]])
        # Both real maps pass; the bundled world poses more objects (9 to 6).
        assert choice.chosen == ids["bundled"]
        why = dict(choice.passed_over)
        assert set(why) == {ids[n] for n in ("ias", "grid", "bare", "nothing", "recipe")}
        assert why[ids["grid"]] == "an OccupancyGridMap, not a semantic environment map"
        assert why[ids["bare"]].startswith("a semantic environment map posing no object")
        assert why[ids["nothing"]] == "a HospitalRoom, not a semantic environment map"
        assert why[ids["recipe"]] == "a recipe, not a map"
        assert why[ids["ias"]] == f"a semantic environment map too, posing 6 objects to {ids['bundled']}'s 9"
        assert [i for i, _ in choice.passed_over] == sorted(why)  # by identifier
        assert ids["grid"] in choice.note() and choice.note().startswith("passed over ")


def test_the_choice_is_the_same_whatever_the_order_and_a_preference_or_the_objects_asked_for_come_first(
        kb_location, tmp_path):
    ids = stored_rooms(kb_location, tmp_path)
    candidates = [ids[n] for n in ("ias", "bundled", "grid", "bare", "nothing")]
    with open_kb(kb_location) as kb:
        assert choose_map(kb, candidates) == choose_map(kb, list(reversed(candidates))) == \
            choose_map(kb, candidates + candidates)
        preferred = choose_map(kb, candidates, prefer={ids["ias"]}, preferred_because="the one shared")
        assert preferred.chosen == ids["ias"]
        assert dict(preferred.passed_over)[ids["bundled"]] == f"a semantic environment map too; {ids['ias']} is " \
                                                              "the one shared"
        # The objects asked for outrank the number of objects: the IAS map poses its own bottle1
        # (the front end reads the paper-era ias.cs.tum.edu IRIs as knowrob.org ones).
        asked = choose_map(kb, candidates, objects=["http://knowrob.org/kb/ias_hospital_room.owl#bottle1"])
        assert asked.chosen == ids["ias"]
        assert dict(asked.passed_over)[ids["bundled"]] == ("a semantic environment map too, posing 0 of the "
                                                           f"objects asked for to {ids['ias']}'s 1")
        preferred_grid = choose_map(kb, candidates, prefer={ids["grid"]})  # preferring a non-map changes nothing
        assert preferred_grid.chosen == ids["bundled"]


def test_no_semantic_map_among_the_candidates_chooses_none(kb_location, tmp_path):
    ids = stored_rooms(kb_location, tmp_path)
    with open_kb(kb_location) as kb:
        choice = choose_map(kb, [ids["grid"], ids["bare"], "no.such-entry"])
        assert choice.chosen is None
        assert dict(choice.passed_over)["no.such-entry"] == "not in the knowledge base"
        assert choose_map(kb, []) == choose_map(kb, ()) and choose_map(kb, []).chosen is None
        assert choose_map(kb, []).note() is None


def test_download_of_a_map_fetches_the_semantic_map_the_recipe_names(kb_location, tmp_path):
    """The PR2-like's self-model has no map: the recipe needs one of
    map_hospital_room.owl; of the five maps of room 3001 the store offers,
    only the bundled world poses the recipe's objects, and only it is fetched."""
    ids = stored_rooms(kb_location, tmp_path)
    downloads = tmp_path / "downloads"
    args = (str(ROOT / "recipes" / "serve_a_drink.owl"), "--robot", str(ROOT / "runtime" / "robots" / "pr2_like.owl"),
            "--kb", kb_location, "--emit", "requirements", "-v")
    told = run_cli(*args)
    assert f"would supply it: {ids['bundled']}@1 (environment)" in told.err, told.err
    assert "[N0844]" in told.err and f"took {ids['bundled']}" in told.err
    assert f"{ids['grid']} (an OccupancyGridMap, not a semantic environment map)" in told.err
    fetched = run_cli(*args, "--download", "--download-dir", str(downloads))
    maps = sorted(p.name for p in downloads.iterdir() if p.name.split("@")[0] in ids.values())
    assert maps == [f"{ids['bundled']}@1"], fetched.err
    assert "needs an environment map" not in fetched.err
