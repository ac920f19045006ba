"""recompile: RoboEarth OWL action recipes to behaviour trees.

The pipeline, one module (or package) a phase:
frontend/ (files -> one rdflib graph) -> extract (graph -> recipe IR) ->
checks (ordering, parameters) -> srdl (requirements vs. self-model) ->
emit/ (behaviour trees, BT.CPP XML, CPL, pictures, RDF).  runtime/ runs trees.
"""
__version__ = "0.1.0"
