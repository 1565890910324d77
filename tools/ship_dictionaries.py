#!/usr/bin/env python3
"""Rebuilds the dictionaries the Python wheel ships (python/aibo_nav/data/dictionaries/): the
default dictionary of each registered world, built on this machine's graphics adapter into a
fresh cache, copied under its cache name, with manifest.json naming the adapter.

    .venv/bin/python tools/ship_dictionaries.py      (after `make python`)

An installed package copies a shipped file into the user's cache when the cache lacks it and the
file's name is the cache's name for the world on the user's adapter (same world files, build
parameters and adapter), so the CLI and Python read the same dictionary; on another adapter the
cache builds its own on first use, as the CLI does. Run this after changing a shipped world or
the dictionary's build; python/tests/test_shipped_dictionaries.py fails until then.
"""

from __future__ import annotations

import json
import os
import shutil
import sys
import tempfile
from pathlib import Path

OUT = Path(__file__).resolve().parents[1] / "python" / "aibo_nav" / "data" / "dictionaries"


def main() -> int:
    cache = tempfile.mkdtemp(prefix="aibo-nav-ship-")
    os.environ["XDG_CACHE_HOME"] = cache
    import aibo_nav
    from aibo_nav import _core

    for old in OUT.glob("*.bovw"):
        old.unlink()
    files, adapter = {}, None
    for world in aibo_nav.ENVIRONMENTS.values():
        env = _core.SimEnv(world, "open")
        env.reset(0, 0)
        adapter = env.adapter
        path = Path(env.dictionary_path)
        shutil.copy(path, OUT / path.name)
        files[world] = path.name
        env.close()
    manifest = {"adapter": adapter, "files": files}
    (OUT / "manifest.json").write_text(json.dumps(manifest, indent=2) + "\n")
    print(json.dumps(manifest, indent=2))
    shutil.rmtree(cache)
    return 0


if __name__ == "__main__":
    sys.exit(main())
