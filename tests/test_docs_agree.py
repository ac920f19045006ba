"""What the documentation says of the command line is what it does: each test
reads the claim from the document and checks the behaviour against it."""
from __future__ import annotations

import re
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
RECIPE = str(ROOT / "recipes" / "serve_a_drink.owl")
NUMBERS = {"two": 2, "three": 3, "four": 4, "five": 5, "six": 6, "seven": 7, "eight": 8}


def doc(name: str) -> str:
    """A document's text with its lines joined (a claim may wrap)."""
    return " ".join((ROOT / name).read_text(encoding="utf-8").split())


def test_help_has_the_groups_docs_cli_counts():
    from recompile.cli import make_parser

    claim = re.search(r"`recompile --help` lists the options in (\w+) groups \(([^)]*)\)", doc("docs/cli.md"))
    assert claim, "docs/cli.md no longer says how many groups --help has"
    named = [part.strip() for part in re.split(r",| and ", claim.group(2)) if part.strip()]
    groups = [g.title for g in make_parser()._action_groups if g._group_actions and g.title != "options"]
    assert NUMBERS[claim.group(1)] == len(named) == len(groups), (claim.group(0), groups)
    for name, title in zip(named, groups):
        assert title.startswith(name), (named, groups)


def test_help_lists_the_commands_with_a_line_each(cli):
    out = cli("--help").out
    assert "the commands `kb` and `experiment` with one line each" in doc("docs/cli.md")
    for command in ("kb", "experiment"):
        lines = [line for line in out.splitlines() if line.strip().startswith(f"recompile {command} ")]
        assert len(lines) == 1, (command, lines)
        assert f"({command} --help)" in lines[0]


def test_run_with_emit_prints_the_output_before_the_summary(cli, tmp_path):
    assert "with `--run` and `--emit`, the output is printed before the run starts" in doc("docs/cli.md")
    result = cli(RECIPE, "--run", "--dry-run", "--emit", "xml")
    assert result.status == 0, result.err
    out = result.out
    assert out.startswith("<?xml") and out.index("</root>") < out.index("started")
    assert out.rstrip("\n").splitlines()[-1].startswith("success: ServeADrink")


def test_a_run_prints_two_lines_per_step_as_the_readme_says(cli):
    assert "printing a line as each step starts and one as it ends, then a summary" in doc("README.md")
    assert "two lines per step, one as it starts and one as it ends" in doc("docs/simulation.md")
    lines = cli(RECIPE, "--run", "--dry-run").out.splitlines()
    started = [line for line in lines if line.endswith(" started")]
    assert started and len(lines) == 2 * len(started) + 1, lines
    assert lines[-1].startswith("success:")


def test_a_whole_file_error_is_placed_at_the_files_start(cli, tmp_path):
    claim = "`PATH:1:1: error: ...` (so an editor jumps to the file)"
    assert claim in " ".join(doc("docs/cli.md").split())
    missing = tmp_path / "nothere.owl"
    result = cli(str(missing))
    assert result.status == 1
    assert result.err.startswith(f"{missing}:1:1: error: cannot read file: No such file or directory [E0002]"), result.err
    (tmp_path / "empty.owl").write_text("")
    assert cli(str(tmp_path / "empty.owl")).err.startswith(f"{tmp_path / 'empty.owl'}:1:1: error: empty file")


def test_an_xml_prints_as_the_formats_e0407_and_the_docs_name(cli, tmp_path):
    from recompile.session import XML_FORMATS

    tree = tmp_path / "tree.xml"
    assert cli(RECIPE, "--emit", "xml", "-o", str(tree)).status == 0
    text = doc("docs/behaviour-trees.md")
    assert "prints it (" + ", ".join(f"`--emit {XML_FORMATS[0]}`" if i == 0 else f"`{f}`"
                                     for i, f in enumerate(XML_FORMATS[:-1])) + f" and `{XML_FORMATS[-1]}`)" in text
    from recompile.compiler.emit import EMITTERS

    for fmt in sorted(EMITTERS):
        if fmt in ("robot", "model", "svg"):  # a robot, object models, a picture: other messages or programs
            continue
        if fmt == "requirements":  # matched as the recipe its plan reads back as (docs/behaviour-trees.md)
            continue
        result = cli(str(tree), "--emit", fmt)
        if fmt in XML_FORMATS:
            assert result.status == 0 and result.out, (fmt, result.err)
        else:
            assert result.status == 1 and "[E0407]" in result.err, (fmt, result.err)
            said = ", ".join(XML_FORMATS[:-1]) + f" or {XML_FORMATS[-1]}"
            assert f"(--emit {said})" in result.err, result.err
