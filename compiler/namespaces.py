"""The namespaces of the RoboEarth/KnowRob vocabulary, as plain strings.

KnowRob's IRIs are written in their current form (`http://knowrob.org/kb/`);
the front end rewrites the old `http://ias.cs.tum.edu/kb/` on load
(frontend/vocab.py), so every later stage can compare against these.
No rdflib here: the IR side of the pipeline imports this module too.
"""
KB = "http://knowrob.org/kb/"
KNOWROB = KB + "knowrob.owl#"
SRDL2 = KB + "srdl2.owl#"
SRDL2_COMP = KB + "srdl2-comp.owl#"
SRDL2_CAP = KB + "srdl2-cap.owl#"
ROBOEARTH = "http://www.roboearth.org/kb/roboearth.owl#"
OWL = "http://www.w3.org/2002/07/owl#"
