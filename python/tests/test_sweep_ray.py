"""tools/sweep_ray.py on a local Ray with two workers: the merged learning.json equals the
single-process one for the same seeds (timing aside), and a slice whose worker died is retried
(a tiny grid: 2 learners x 1 run of one open-loop experiment, the test mode)."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

from conftest import REPO, run_cli

pytest.importorskip("ray")

GRID = ["--quick", "--runs", "1", "--fresh-episodes", "1", "--max-experiments", "1",
        "--actions", "open", "--seed", "11"]


def without_timing(path: Path) -> dict:
    data = json.loads(path.read_text())
    data.pop("timing")
    return data


def test_a_ray_sweep_merges_to_the_single_process_result(tmp_path: Path) -> None:
    sweep, single, marker = tmp_path / "sweep", tmp_path / "single", tmp_path / "killed"
    result = subprocess.run(
        [sys.executable, str(REPO / "tools" / "sweep_ray.py"), "--shards", "2",
         "--num-cpus", "2", "--out", str(sweep), "--", *GRID],
        capture_output=True,
        text=True,
        env={**os.environ, "AIBO_NAV_SWEEP_KILL_ONCE": str(marker)},
        timeout=600,
        check=False,
    )
    assert result.returncode == 0, result.stdout + result.stderr
    assert marker.exists(), "slice 1's first worker was killed"
    assert "merged 2 slices" in result.stdout
    run_cli("experiment", "learning", *GRID, "--out", str(single))
    assert without_timing(sweep / "learning.json") == without_timing(single / "learning.json")
    assert not list(sweep.glob("shard-*/learning.json"))


def test_the_sweep_refuses_flags_it_sets_itself(tmp_path: Path) -> None:
    result = subprocess.run(
        [sys.executable, str(REPO / "tools" / "sweep_ray.py"), "--out", str(tmp_path),
         "--", "--shard", "1/2"],
        capture_output=True,
        text=True,
        check=False,
    )
    assert result.returncode == 2
    assert "the sweep sets" in result.stderr
