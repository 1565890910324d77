"""The wheel's prebuilt dictionaries are current (each named as the cache names the default
dictionary of its world on the adapter they were built on: rebuild them with
tools/ship_dictionaries.py after changing a world), and on that adapter a fresh cache is seeded
with them, so Python and the CLI read the same file."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

import aibo_nav
from aibo_nav import _core

SHIPPED = Path(aibo_nav.__file__).resolve().parent / "data" / "dictionaries"


def manifest() -> dict:
    return json.loads((SHIPPED / "manifest.json").read_text())


def test_every_registered_world_ships_a_current_dictionary() -> None:
    m = manifest()
    assert set(m["files"]) == set(aibo_nav.ENVIRONMENTS.values())
    for world, name in m["files"].items():
        assert (SHIPPED / name).is_file(), name
        assert _core.dictionary_cache_name(world, m["adapter"]) == name, (
            f"{world}: the shipped dictionary is stale; run tools/ship_dictionaries.py"
        )


def test_a_fresh_cache_is_seeded_from_the_wheel_on_the_same_adapter(cache_dir: Path) -> None:
    env = aibo_nav.AiboNavEnv(world="tmaze", action_mode="open")
    env.reset(seed=0)
    adapter, used = env.unwrapped._core.adapter, Path(env.dictionary_path)
    env.close()
    if adapter != manifest()["adapter"]:
        pytest.skip(f"another adapter ({adapter}): the cache builds its own dictionary")
    assert used.parent == cache_dir / "aibo-nav"
    assert used.read_bytes() == (SHIPPED / manifest()["files"]["tmaze"]).read_bytes()
