"""Helpers of the knowledge base tests (tests/kb/) and benchmarks/kb.py:
small distinct entries (a recipe in Turtle whose classes, label and
ontology carry a tag, so every one is its own entry and its content can be
checked after storing), and a real `oxigraph serve` on a free port."""
from __future__ import annotations

import os
import shutil
import socket
import subprocess
import sys
import time
import urllib.request
from pathlib import Path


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


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def oxigraph_binary() -> str | None:
    """The `oxigraph` of this interpreter's environment (the test extra installs it), else PATH's."""
    return shutil.which("oxigraph", path=os.path.dirname(sys.executable) + os.pathsep + os.environ.get("PATH", ""))


def start_server(folder: Path, patience: float = 30.0) -> tuple[subprocess.Popen, str]:
    """`oxigraph serve` on a free port of 127.0.0.1 storing into `folder`,
    once it answers (within `patience` seconds: a big store takes a while
    to open): (the process, its URL). The caller stops it."""
    binary = oxigraph_binary()
    if binary is None:
        raise FileNotFoundError("the oxigraph server is not installed (pip install '.[test]')")
    port = free_port()
    log = folder.parent / f"{folder.name}.log"  # a file, not a pipe nobody reads (a full pipe would stall it)
    with open(log, "wb") as sink:
        proc = subprocess.Popen([binary, "serve", "--location", str(folder), "--bind", f"127.0.0.1:{port}"],
                                stdout=sink, stderr=subprocess.STDOUT)
    url = f"http://127.0.0.1:{port}"
    deadline = time.monotonic() + patience
    while True:
        try:
            with urllib.request.urlopen(f"{url}/query?query=ASK%7B%7D", timeout=2):
                return proc, url
        except OSError:
            if proc.poll() is not None or time.monotonic() > deadline:
                proc.kill()
                raise RuntimeError(f"oxigraph serve did not start: {log.read_text(errors='replace')[-500:]}")
            time.sleep(0.1)
