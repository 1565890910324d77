"""An episode driven from Python equals the same actions replayed by ``aibo-nav episode
--actions ...`` with the same seed and world: every row of the CLI's log.csv, and its
summary.json (open loop, the test mode, and one closed-loop action)."""

from __future__ import annotations

import json
from pathlib import Path

import gymnasium as gym
import pytest

import aibo_nav  # noqa: F401

from conftest import REPO, run_cli


def opt(value: float | None, decimals: int) -> str:
    return "" if value is None else f"{value:.{decimals}f}"


def log_row(step: int, action: int, reward: float, ret: float, terminated: bool,
            truncated: bool, info: dict) -> str:
    """A row of log.csv (CONVENTIONS.md, "Learning"), as the Rust side formats it."""
    return ",".join(
        [
            "0",
            str(step),
            str(action),
            f"{reward:.6f}",
            f"{ret:.6f}",
            info["track_status"],
            opt(info["robot_x_m"], 4),
            opt(info["robot_y_m"], 4),
            opt(info["robot_heading_deg"], 2),
            opt(info["distance_m"], 4),
            opt(info["phi_deg"], 2),
            info["action_outcome"] or "",
            str(int(terminated)),
            str(int(truncated)),
            opt(info["true_x_m"], 4),
            opt(info["true_y_m"], 4),
            opt(info["true_yaw_deg"], 2),
        ]
    )


def python_episode(env_kwargs: dict, seed: int, actions: list[int]) -> tuple[list[str], dict]:
    env = gym.make(**env_kwargs)
    _, info = env.reset(seed=seed)
    rows, ret, taken = [], 0.0, []
    terminated = truncated = False
    for k, a in enumerate(actions):
        _, reward, terminated, truncated, info = env.step(a)
        ret += reward
        taken.append(a)
        rows.append(log_row(k, a, reward, ret, terminated, truncated, info))
        if terminated or truncated:
            break
    env.close()
    summary = {
        "actions": taken,
        "return": round(ret, 6),
        "terminated": terminated,
        "truncated": truncated,
        "goal_reached": info["goal_reached"],
        "final_track_status": info["track_status"],
    }
    return rows, summary


def cli_episode(tmp: Path, world: str, seed: int, actions: list[int], open_loop: bool):
    args = ["episode", "--world", world, "--seed", str(seed), "--json", "--out", str(tmp)]
    args += ["--actions", ",".join(map(str, actions))]
    if open_loop:
        args.append("--open-loop")
    summary = json.loads(run_cli(*args, cwd=REPO).stdout)
    header, *lines = (tmp / "log.csv").read_text().splitlines()
    # An episode's log.csv is the training log's columns, then π(a | state) of each action
    # (CONVENTIONS.md allows extra columns after the header); an action list has no policy,
    # so those are empty.
    columns = header.split(",")
    assert columns[-4:] == PROBABILITY_COLUMNS
    n = len(columns) - len(PROBABILITY_COLUMNS)
    rows = []
    for line in lines:
        fields = line.split(",")
        assert len(fields) == len(columns) and fields[n:] == [""] * len(PROBABILITY_COLUMNS)
        rows.append(",".join(fields[:n]))
    return rows, {k: summary[k] for k in
                  ["actions", "return", "terminated", "truncated", "goal_reached",
                   "final_track_status"]}


PROBABILITY_COLUMNS = ["p_forward", "p_backward", "p_left", "p_right"]

# Down the stem and left into the goal arm: terminated at the goal after 11 actions (seed 0).
TO_THE_GOAL = [0, 0, 0, 0, 0, 0, 0, 0, 2, 0, 0, 0]


@pytest.mark.parametrize(
    ("env_id", "world", "seed", "actions"),
    [
        ("AiboNav/TMaze-v0", "tmaze", 0, TO_THE_GOAL),
        ("AiboNav/TMazeMirrored-v0", "tmaze-mirrored", 4, [0, 0, 3, 1, 2, 0]),
    ],
)
def test_an_open_loop_episode_equals_the_clis(tmp_path: Path, env_id, world, seed, actions):
    rows, summary = python_episode(
        {"id": env_id, "action_mode": "open"}, seed, actions
    )
    cli_rows, cli_summary = cli_episode(tmp_path, world, seed, actions, open_loop=True)
    assert rows == cli_rows
    assert summary == cli_summary
    if world == "tmaze":
        assert summary["goal_reached"] and len(rows) == 11


def test_a_world_file_and_a_closed_loop_action_equal_the_clis(tmp_path: Path) -> None:
    world = str(REPO / "worlds" / "tmaze.ron")
    rows, summary = python_episode({"id": "AiboNav/TMaze-v0", "world": world}, 3, [2])
    cli_rows, cli_summary = cli_episode(tmp_path, world, 3, [2], open_loop=False)
    assert rows == cli_rows
    assert summary == cli_summary
