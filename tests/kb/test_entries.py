"""Kinds and identifiers (kb/entries.py), on the corpus's own
files: RoboEarth's `class.id`, from roboearthObjID or the entry's class."""
from __future__ import annotations

import pytest

EXPECTED = {
    "recipes/serve_a_drink.owl": ("recipe", "servingfoodordrink.serveadrink"),
    "runtime/robots/recompile_mm.owl": ("robot", "robot.recompile_mm_robot1"),
    "runtime/worlds/hospital_room.owl": ("environment", "semanticenvironmentmap.maphospitalroom"),
    "roboearth/re_ontology/owl/cabinet_model.owl": ("object", "cabinet.ikeaexpedit2x4"),
    "roboearth/re_ontology/owl/ias_hospital_room.owl": ("environment",
                                                        "semanticenvironmentmap.semanticenvironmentmap7635"),
    "roboearth/re_ontology/owl/fmi_hospital_room_octomap.owl": ("environment", "octomap.octomap4421"),
    "knowrob/mod_srdl/owl/PR2.owl.in": ("robot", "pr2.pr2robot1"),
    "knowrob@a1773154/knowrob_actions/owl/pancake-making.owl": ("recipe", "preparingfoodordrink.makingpancakes"),
    "knowrob/ias_knowledge_base/owl/knowrob.owl": ("ontology", "ontology.knowrob"),
    "roboearth/re_ontology/owl/environment_map.owl": ("environment", "semanticenvironmentmap.f360-containers-revised-walls"),
    "roboearth/re_ontology/owl/roboearth.owl": ("ontology", "ontology.roboearth"),
}


@pytest.mark.parametrize("relative", sorted(EXPECTED))
def test_kind_and_identifier_of_real_files(corpus_versions, relative):
    (upload,) = [u for u in corpus_versions if str(u.path).endswith("/" + relative)]
    assert (upload.new.kind, upload.derived) == EXPECTED[relative]


def test_a_roboearth_id_that_is_no_identifier_is_a_warning_and_the_class_names_the_entry(corpus_versions):
    (upload,) = [u for u in corpus_versions if str(u.path).endswith("re_ontology/owl/object_model.owl")]
    assert upload.new.kind == "object" and "'2342' is no class.id identifier" in upload.diagnostics
    assert "[W0804]" in upload.diagnostics
