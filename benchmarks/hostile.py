"""Hostile inputs: time and peak memory of each shape at three sizes.

    python3 benchmarks/hostile.py [--timeout 60] [--only NAME]

A knowledge base accepts other robots' files, so every syntax must stay
linear in its input. Each row runs `recompile` in a fresh process on a file
generated here (a few kilobytes each) and reports the wall time, the peak
resident memory of the process (from wait4), the exit status and the first
diagnostic. A run over `--timeout` seconds is killed and shown as such.
Growth is linear when time and memory grow with the size column.
"""
from __future__ import annotations

import argparse
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
RECIPE = ROOT / "recipes" / "serve_a_drink.owl"

RDF_HEAD = ('<?xml version="1.0"?>\n{doctype}<rdf:RDF xmlns:rdf="http://www.w3.org/1999/02/22-rdf-syntax-ns#"\n'
            '  xmlns:rdfs="http://www.w3.org/2000/01/rdf-schema#" xmlns:owl="http://www.w3.org/2002/07/owl#"\n'
            '  xml:base="http://example.org/h.owl">\n')


def laughs(levels: int) -> tuple[str, str, list[str]]:
    """The "billion laughs": `levels` entities of ten references each, expanded in element text."""
    ents = ['<!ENTITY l0 "lol">'] + [f'<!ENTITY l{i} "{("&l%d;" % (i - 1)) * 10}">' for i in range(1, levels + 1)]
    doctype = "<!DOCTYPE rdf:RDF [\n" + "\n".join(ents) + "\n]>\n"
    body = f'<owl:Class rdf:about="#A"><rdfs:label>&l{levels};</rdfs:label></owl:Class>\n</rdf:RDF>\n'
    return "laughs.owl", RDF_HEAD.format(doctype=doctype) + body, ["--emit", "json"]


def look_alike(n: int) -> tuple[str, str, list[str]]:
    """`B and B and ... B`: n look-alike anonymous nodes, printed as Turtle."""
    text = ("Prefix: : <http://example.org/h#>\nOntology: <http://example.org/h>\nClass: B\nClass: A\n"
            "  SubClassOf: " + " and ".join(["(p some B)"] * n) + "\nObjectProperty: p\n")
    return "alike.omn", text, ["--emit", "turtle"]


def rdf_nesting(depth: int) -> tuple[str, str, list[str]]:
    """An RDF/XML class expression nested `depth` restrictions deep, printed as Turtle."""
    open_ = '<owl:Restriction><owl:onProperty rdf:resource="#p"/><owl:someValuesFrom>'
    close = "</owl:someValuesFrom></owl:Restriction>"
    body = ('<owl:Class rdf:about="#A"><rdfs:subClassOf>' + open_ * depth + '<owl:Class rdf:about="#B"/>'
            + close * depth + "</rdfs:subClassOf></owl:Class>\n</rdf:RDF>\n")
    return "nested.owl", RDF_HEAD.format(doctype="") + body, ["--emit", "turtle"]


def parentheses(depth: int) -> tuple[str, str, list[str]]:
    """A Manchester class expression in `depth` nested parentheses."""
    text = ("Prefix: : <http://example.org/h#>\nOntology: <http://example.org/h>\nClass: B\nClass: A\n"
            "  SubClassOf: " + "(" * depth + "B" + ")" * depth + "\n")
    return "parens.omn", text, ["--emit", "json"]


def some_chain(depth: int) -> tuple[str, str, list[str]]:
    """`p some (p some (... B))`, `depth` deep."""
    text = ("Prefix: : <http://example.org/h#>\nOntology: <http://example.org/h>\nObjectProperty: p\nClass: B\n"
            "Class: A\n  SubClassOf: " + "p some (" * depth + "B" + ")" * depth + "\n")
    return "chain.omn", text, ["--emit", "json"]


def turtle_nesting(depth: int) -> tuple[str, str, list[str]]:
    """A Turtle class expression in `depth` nested `[ ]`."""
    text = ("@prefix : <http://example.org/h#> .\n@prefix owl: <http://www.w3.org/2002/07/owl#> .\n"
            ":A owl:equivalentClass " + "[ owl:onProperty :p ; owl:someValuesFrom " * depth + ":B" + " ]" * depth + " .\n")
    return "nested.ttl", text, ["--emit", "json"]


def turtle_list(n: int) -> tuple[str, str, list[str]]:
    """A Turtle RDF list of n elements."""
    items = " ".join(f":e{i}" for i in range(n))
    text = f"@prefix : <http://example.org/h#> .\n@prefix owl: <http://www.w3.org/2002/07/owl#> .\n:A owl:oneOf ( {items} ) .\n"
    return "list.ttl", text, ["--emit", "json"]


def long_name_sibling(n: int) -> tuple[str, str, list[str]]:
    """A Turtle file whose one line is an n-character name, beside the bundled recipe."""
    text = "@prefix : <http://example.org/h#> .\n:" + "a" * n + " :b :c .\n"
    return "sibling.ttl", text, ["--emit", "json", "--recipe-beside"]


def long_line_sibling(n: int) -> tuple[str, str, list[str]]:
    """A Turtle file with one n-character line beside the bundled recipe (the import search reads it)."""
    text = "@prefix : <http://example.org/h#> .\n:a :b \"" + "x" * n + "\" .\n"
    return "sibling.ttl", text, ["--emit", "json", "--recipe-beside"]


SHAPES = {
    "entity expansion in element text": (laughs, (5, 6, 7)),
    "look-alike anonymous nodes, --emit turtle": (look_alike, (500, 1000, 2500)),
    "RDF/XML nesting, --emit turtle": (rdf_nesting, (300, 1000, 2500)),
    "Manchester parentheses": (parentheses, (5000, 10000, 20000)),
    "Manchester `p some (`": (some_chain, (1000, 2500, 5000)),
    "Turtle `[ ]` nesting": (turtle_nesting, (300, 1000, 2500)),
    "Turtle list": (turtle_list, (10000, 30000, 100000)),
    "long-line sibling of a recipe": (long_line_sibling, (15000, 30000, 60000)),
    "long-name sibling of a recipe": (long_name_sibling, (15000, 30000, 60000)),
}


def run(cmd: list[str], timeout: float) -> tuple[float, float, str, str]:
    """(wall s, peak RSS MB, exit, first stderr line) of one process, killed after `timeout`."""
    err = tempfile.TemporaryFile()  # a file, not a pipe: a long diagnostic would fill a pipe and stall the run
    start = time.perf_counter()
    proc = subprocess.Popen(cmd, cwd=ROOT, stdout=subprocess.DEVNULL, stderr=err)
    deadline = start + timeout
    status = None
    while status is None:
        pid, raw, usage = os.wait4(proc.pid, os.WNOHANG)
        if pid:
            status = os.waitstatus_to_exitcode(raw)
            break
        if time.perf_counter() > deadline:
            proc.kill()
            _, raw, usage = os.wait4(proc.pid, 0)
            proc.returncode = -9
            return time.perf_counter() - start, usage.ru_maxrss / 1024, "killed", f"over {timeout:.0f} s"
        time.sleep(0.01)
    wall = time.perf_counter() - start
    err.seek(0)
    first = err.read().decode("utf-8", "replace").strip().splitlines()
    err.close()
    proc.returncode = status
    return wall, usage.ru_maxrss / 1024, str(status), (first[0][:90] if first else "")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--timeout", type=float, default=60.0)
    ap.add_argument("--only", help="run the shapes whose name contains this")
    opts = ap.parse_args()
    print("| shape | size | bytes | wall (s) | peak RSS (MB) | exit | first diagnostic |")
    print("|---|---:|---:|---:|---:|---:|---|")
    with tempfile.TemporaryDirectory() as tmp:
        for label, (make, sizes) in SHAPES.items():
            if opts.only and opts.only not in label:
                continue
            for size in sizes:
                name, text, args = make(size)
                folder = Path(tmp) / f"{make.__name__}-{size}"
                folder.mkdir()
                path = folder / name
                path.write_text(text, encoding="utf-8")
                if "--recipe-beside" in args:  # the recipe is compiled; the generated file only sits beside it
                    args = [a for a in args if a != "--recipe-beside"]
                    (folder / "recipe.owl").write_text(RECIPE.read_text(encoding="utf-8"), encoding="utf-8")
                    path = folder / "recipe.owl"
                wall, rss, status, first = run([sys.executable, "-m", "recompile.cli", str(path), *args], opts.timeout)
                first = first.replace(str(folder) + "/", "").replace("|", "\\|")
                print(f"| {label} | {size:,} | {len(text.encode()):,} | {wall:.2f} | {rss:.0f} | {status} | {first} |",
                      flush=True)


if __name__ == "__main__":
    main()
