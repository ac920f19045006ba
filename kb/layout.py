"""How the knowledge base lays out its entries in an RDF dataset.

This is the one contract between the store (writing entries), the finders
(querying them) and any other program reading the same server, so it is
plain data: names, no behaviour.

- An *entry* is a recipe, an object model, an environment map, a robot
  self-model or a plain ontology, identified as RoboEarth identified them:
  `class.id`, lower case, no spaces (`cabinet.ikeaexpedit2x4`).
- Every *version* of an entry is one named graph, `version_graph(kind, id, n)`,
  holding the front end's graph of the uploaded file (one vocabulary: the
  `ias.cs.tum.edu` names already normalised to `knowrob.org`).
- The metadata graph `META` describes entries and versions with the `KB`
  vocabulary below; an entry's `kb:current` is the graph finders read.
- `CLASSES` holds the subclass edges of all current versions together, with
  the classes' local names, for `find`'s subclass reasoning (index.py); the
  index facts `find` reads are on each version in `META`.
- Attachments (binary files an entry links to) live in `ATTACHMENTS`, one node
  per content hash, so one server holds everything.
"""
from __future__ import annotations

import re

KINDS = ("recipe", "object", "environment", "robot", "ontology")

BASE = "urn:recompile:kb:"
KB = BASE + "vocab#"                 # the metadata vocabulary
META = BASE + "meta"                 # graph: entries and their versions
ATTACHMENTS = BASE + "attachments"   # graph: attachment contents by hash
CLASSES = BASE + "classes"           # graph: the current versions' subclass edges (index.py)

# Metadata terms (in KB):
#   ENTRY   a kb:Entry ; kb:kind "recipe" ; kb:id "serve.drink" ;
#           kb:current VERSION ; kb:latest 3
#   VERSION a kb:Version ; kb:entry ENTRY ; kb:version 3 ;
#           kb:sha256 "hex of the file's bytes" ; kb:fileName "serve_drink.owl" ;
#           kb:syntax "xml" ; kb:source "base64 of the file's bytes"^^xsd:base64Binary ;
#           kb:ontology <ontology IRI it declares> (0..n) ;
#           kb:description "..." ; kb:uploader "..." ; kb:uploaded "..."^^xsd:dateTime ;
#           kb:write "a random token of the write that stored it" ;
#           kb:attachment [ kb:name "bottle.stl" ; kb:content CONTENT ]
#   CONTENT (in ATTACHMENTS) kb:sha256 "hex" ; kb:size 1234 ;
#           kb:bytes "base64"^^xsd:base64Binary

IDENTIFIER = re.compile(r"[a-z0-9_\-]+(\.[a-z0-9_\-]+)+")


def entry_iri(kind: str, identifier: str) -> str:
    return f"{BASE}{kind}/{identifier}"


def version_graph(kind: str, identifier: str, version: int) -> str:
    return f"{BASE}{kind}/{identifier}/v{version}"


def content_iri(sha256: str) -> str:
    return f"{BASE}attachment/{sha256}"
