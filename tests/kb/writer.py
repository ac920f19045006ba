"""A writer process of the concurrency tests: `python writer.py LOCATION
WRITER COUNT BATCH FOLDER` uploads COUNT small recipes tagged `wWRITERnN`
(kb_support.recipe_text), BATCH per opening of the store (an embedded
store is held for a batch, then let go for the other writers), printing
each identifier once it is stored."""
from __future__ import annotations

import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))  # kb_support

from kb_support import recipe_text  # noqa: E402

from recompile.compiler.diagnostics import Reporter  # noqa: E402
from recompile.compiler.frontend.imports import ImportCache  # noqa: E402
from recompile.kb import open_kb  # noqa: E402
from recompile.kb.prepare import UploadOptions, prepare  # noqa: E402


def main(location: str, writer: int, count: int, batch: int, folder: str) -> None:
    cache = ImportCache()
    for start in range(0, count, batch):
        with open_kb(location, wait=120, timeout=60) as kb:
            for n in range(start, min(start + batch, count)):
                tag = f"w{writer}n{n}"
                path = Path(folder) / f"{tag}.ttl"
                path.write_text(recipe_text(tag), encoding="utf-8")
                new = prepare(str(path), Reporter(), UploadOptions(uploader=f"writer{writer}"), cache)
                kb.upload(new)
                print(new.id, flush=True)


if __name__ == "__main__":
    main(sys.argv[1], int(sys.argv[2]), int(sys.argv[3]), int(sys.argv[4]), sys.argv[5])
