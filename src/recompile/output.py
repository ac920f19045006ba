"""Writing `-o FILE`: all of the output or nothing, and never a clobbered device.

A regular file (or a new one) is written to a temporary file beside it and
renamed over it, so a reader never sees half an output and a failed run
leaves the old file as it was. Anything else that already exists (a
character device such as /dev/null, a FIFO, a terminal) is written in place:
renaming over it would replace the device node with a regular file.

Temporaries are named `.recompile-PID-XXXX`. A run that is killed with
SIGKILL cannot remove its own; the next run writing to the same folder
removes those whose process is gone. (SIGTERM and SIGINT are turned into
exceptions by `cli.main`, so the `finally` below removes the file.)
"""
from __future__ import annotations

import os
import stat
import tempfile

PREFIX = ".recompile-"


class OutputError(Exception):
    """The output cannot be written where the user asked (the message says why)."""


def write_output(path: str, data: str | bytes) -> None:
    """Write `data` to `path` (see the module docstring); raises OutputError."""
    payload = data.encode("utf-8") if isinstance(data, str) else data
    try:
        st = os.stat(path)
    except FileNotFoundError:
        st = None
    except OSError as exc:
        raise OutputError(f"cannot write the output to {path}: {exc.strerror}") from None
    if st is not None and stat.S_ISDIR(st.st_mode):
        raise OutputError(f"cannot write the output to {path}: it is a directory")
    if st is not None and not stat.S_ISREG(st.st_mode):
        _write_in_place(path, payload)
        return
    directory = os.path.dirname(os.path.abspath(path))
    if not os.path.isdir(directory):
        raise OutputError(f"cannot write the output to {path}: the folder {directory} does not exist")
    remove_stale_temporaries(directory)
    try:
        fd, tmp = tempfile.mkstemp(dir=directory, prefix=f"{PREFIX}{os.getpid()}-")
    except OSError as exc:  # the file is written beside its target, then renamed over it
        raise OutputError(f"cannot write the output to {path}: no new file can be made in {directory} to write "
                          f"it whole and rename it into place ({exc.strerror})") from None
    try:
        with os.fdopen(fd, "wb") as f:
            f.write(payload)
        # mkstemp makes 0600; a replaced file keeps its mode, a new one gets the usual one
        mode = stat.S_IMODE(st.st_mode) if st is not None else 0o666 & ~_umask()
        os.chmod(tmp, mode)
        os.replace(tmp, path)
        tmp = None
    except OSError as exc:
        raise OutputError(f"cannot write the output to {path}: {exc.strerror}") from None
    finally:
        if tmp is not None:
            try:
                os.unlink(tmp)
            except OSError:
                pass


def write_files(folder: str, files: list[tuple[str, bytes]]) -> list[str]:
    """Write each (name, bytes) under `folder` (a name is a relative path with
    `/`, already checked not to leave it), each file whole as `write_output`
    writes it; returns the paths written. Raises OutputError, or OSError
    when a folder cannot be made."""
    paths = []
    for name, data in files:
        target = os.path.join(folder, *name.split("/"))
        os.makedirs(os.path.dirname(target), exist_ok=True)
        write_output(target, data)
        paths.append(target)
    return paths


def write_entry(folder: str, stored) -> str | None:
    """A stored entry's version (kb `Stored`) written into folder/ID@N/ as
    `recompile kb get ID -o DIR` writes it: the path of the entry's own file, or
    None, writing nothing, when one of its names would leave that folder."""
    from recompile.kb.attachments import safe_name  # the store and rdflib: only for an entry's files

    files = stored.files()
    if not all(safe_name(name) for name, _ in files):
        return None
    v = stored.version
    return write_files(os.path.join(folder, f"{v.id}@{v.version}"), files)[0]


def _write_in_place(path: str, payload: bytes) -> None:
    try:
        with open(path, "wb") as f:
            f.write(payload)
    except OSError as exc:
        raise OutputError(f"cannot write the output to {path}: {exc.strerror}") from None


def _umask() -> int:
    # Reading the umask means setting it; both calls are immediate, and the
    # value is put back at once.
    mask = os.umask(0o022)
    os.umask(mask)
    return mask


def remove_stale_temporaries(directory: str) -> None:
    """Remove `.recompile-PID-*` files in `directory` whose process no longer runs."""
    try:
        names = os.listdir(directory)
    except OSError:
        return
    for name in names:
        if not name.startswith(PREFIX):
            continue
        pid_text = name[len(PREFIX):].split("-", 1)[0]
        if not pid_text.isdigit() or _alive(int(pid_text)):
            continue
        try:
            os.unlink(os.path.join(directory, name))
        except OSError:
            pass


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:  # someone else's process: alive
        return True
    return True
