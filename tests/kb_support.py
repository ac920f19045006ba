"""Helpers of the knowledge base tests (tests/kb/) and benchmarks/kb.py: small distinct entries,
a recipe in Turtle whose classes, label and ontology carry a tag, so every
one is its own entry and its content can be checked after storing."""
from __future__ import annotations

TEMPLATE = """\
@prefix owl: <http://www.w3.org/2002/07/owl#> .
@prefix rdfs: <http://www.w3.org/2000/01/rdf-schema#> .
@prefix knowrob: <http://knowrob.org/kb/knowrob.owl#> .
@prefix roboearth: <http://www.roboearth.org/kb/roboearth.owl#> .
@prefix : <http://example.org/kbtest/{tag}.owl#> .

<http://example.org/kbtest/{tag}.owl> a owl:Ontology .
:Serve{tag} a owl:Class ;
    rdfs:label "serve number {tag}" ;
    rdfs:subClassOf knowrob:ServingFoodOrDrink ,
        [ a owl:Restriction ; owl:onProperty knowrob:subAction ; owl:someValuesFrom :Fetch{tag} ] ,
        [ a owl:Restriction ; owl:onProperty knowrob:subAction ; owl:someValuesFrom :Give{tag} ] .
:Fetch{tag} a owl:Class ; rdfs:subClassOf knowrob:Reaching .
:Give{tag} a owl:Class ; rdfs:subClassOf knowrob:Reaching .
"""


def recipe_text(tag: str) -> str:
    return TEMPLATE.format(tag=tag)


def recipe_identifier(tag: str) -> str:
    return f"servingfoodordrink.serve{tag.lower()}"
