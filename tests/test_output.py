"""`-o FILE` (src/recompile/output.py): whole or nothing, devices written in place,
located errors, no temporary left behind."""
from __future__ import annotations

import os
import signal
import stat
import subprocess
import sys
import threading
import time
from pathlib import Path

import pytest

from recompile import output
from recompile.cli import Terminated

ROOT = Path(__file__).resolve().parent.parent
RECIPE = str(ROOT / "recipes" / "serve_a_drink.owl")


def test_a_character_device_is_written_in_place_not_replaced(cli, tmp_path):
    dev = tmp_path / "null"
    try:
        os.mknod(dev, 0o666 | stat.S_IFCHR, os.makedev(1, 3))  # the null device, in our own folder
    except PermissionError:
        pytest.skip("mknod needs root")
    result = cli(RECIPE, "--emit", "xml", "-o", str(dev))
    assert result.status == 0, result.err
    assert stat.S_ISCHR(dev.stat().st_mode), "the device node was replaced by a regular file"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["null"]


def test_a_fifo_receives_the_whole_output_and_stays_a_fifo(cli, tmp_path):
    fifo = tmp_path / "pipe"
    os.mkfifo(fifo)
    received = []
    reader = threading.Thread(target=lambda: received.append(fifo.read_bytes()))
    reader.start()
    result = cli(RECIPE, "--emit", "xml", "-o", str(fifo))
    reader.join(timeout=30)
    assert result.status == 0, result.err
    assert received and received[0].startswith(b"<?xml") and received[0].rstrip().endswith(b"</root>")
    assert stat.S_ISFIFO(fifo.stat().st_mode)


def test_a_missing_folder_is_a_located_error_naming_it(cli, tmp_path):
    target = tmp_path / "no" / "such" / "tree.xml"
    result = cli(RECIPE, "--emit", "xml", "-o", str(target))
    assert result.status == 1
    assert result.err.startswith(f"{target}: error: ") and "[E0011]" in result.err
    assert f"the folder {target.parent} does not exist" in result.err
    assert "internal error" not in result.err and "Traceback" not in result.err
    assert list(tmp_path.iterdir()) == []


def test_a_directory_is_a_located_error(cli, tmp_path):
    result = cli(RECIPE, "--emit", "xml", "-o", str(tmp_path))
    assert result.status == 1 and "it is a directory [E0011]" in result.err
    assert list(tmp_path.iterdir()) == []


def test_a_replaced_file_keeps_its_mode(cli, tmp_path):
    out = tmp_path / "tree.xml"
    out.write_text("old", encoding="utf-8")
    out.chmod(0o640)
    assert cli(RECIPE, "--emit", "xml", "-o", str(out)).status == 0
    assert stat.S_IMODE(out.stat().st_mode) == 0o640 and out.read_text(encoding="utf-8").startswith("<?xml")


def test_stale_temporaries_of_dead_runs_are_removed_and_live_ones_kept(cli, tmp_path):
    dead = subprocess.run([sys.executable, "-c", "import os; print(os.getpid())"], capture_output=True, text=True)
    stale = tmp_path / f".recompile-{dead.stdout.strip()}-abcd1234"
    live = tmp_path / f".recompile-{os.getpid()}-efgh5678"
    stale.write_text("half", encoding="utf-8")
    live.write_text("being written", encoding="utf-8")
    assert cli(RECIPE, "--emit", "xml", "-o", str(tmp_path / "tree.xml")).status == 0
    assert sorted(p.name for p in tmp_path.iterdir()) == [live.name, "tree.xml"]


def test_a_signal_while_writing_removes_the_temporary_and_keeps_the_old_file(tmp_path, monkeypatch):
    out = tmp_path / "tree.xml"
    out.write_text("previous", encoding="utf-8")

    def interrupted(src, dst):
        raise Terminated()  # SIGTERM arriving between the write and the rename

    monkeypatch.setattr(output.os, "replace", interrupted)
    with pytest.raises(Terminated):
        output.write_output(str(out), "new contents")
    assert out.read_text(encoding="utf-8") == "previous"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["tree.xml"]


def _wait_until_blocked_on_the_fifo(proc, guard: float = 60.0) -> None:
    """Until the command sleeps in the kernel waiting for the FIFO's reader
    (Linux: /proc/PID/wchan), however long start-up and compiling take here;
    elsewhere a generous pause. The guard only ends a hang."""
    wchan = Path(f"/proc/{proc.pid}/wchan")
    if not wchan.exists():
        time.sleep(10)
        return
    deadline = time.monotonic() + guard
    while time.monotonic() < deadline and proc.poll() is None:
        if wchan.read_text().strip() == "wait_for_partner":
            return
        time.sleep(0.05)
    raise AssertionError("the command never reached the FIFO")


@pytest.mark.timeout(120)
def test_sigterm_ends_the_command_with_status_143_and_no_traceback(tmp_path):
    # A FIFO nobody reads: the command compiles, then blocks opening it, and is
    # terminated there (a deterministic place to be; the temporary-file path is
    # covered above).
    fifo = tmp_path / "pipe"
    os.mkfifo(fifo)
    proc = subprocess.Popen([sys.executable, "-m", "recompile.cli", RECIPE, "--emit", "xml", "-o", str(fifo)],
                            cwd=ROOT, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    _wait_until_blocked_on_the_fifo(proc)
    proc.send_signal(signal.SIGTERM)
    out, err = proc.communicate(timeout=60)
    assert proc.returncode == 143, (out, err)
    assert "Traceback" not in err
    assert sorted(p.name for p in tmp_path.iterdir()) == ["pipe"]


def test_messages_put_the_article_a_reader_expects():
    from recompile.compiler.diagnostics import a_or_an

    assert [a_or_an(w) for w in ("object", "IKArmController", "recipe", "UrdfLink", "environment")] == [
        "an object", "an IKArmController", "a recipe", "a UrdfLink", "an environment"]
