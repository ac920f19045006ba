"""The compiler: files -> graph -> recipe IR -> checked IR -> plan -> outputs.

One module (or package) a phase: frontend/ (files -> one rdflib graph),
extract/ (graph -> recipe IR), checks.py (ordering, parameters), srdl/
(requirements vs. a robot's self-model), emit/ (behaviour trees, BT.CPP XML,
CPL, pictures, RDF). Nothing here imports recompile.runtime.
"""
