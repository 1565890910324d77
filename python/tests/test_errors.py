"""Bad arguments from Python raise Python exceptions with clear messages, never a crash of the
interpreter: an unknown world file, a world file that does not parse, an action outside 0-3,
step before reset, an unknown option."""

from __future__ import annotations

from pathlib import Path

import gymnasium as gym
import pytest
from gymnasium.error import ResetNeeded

import aibo_nav
from aibo_nav import AiboNavEnv


def test_an_unknown_world_file_is_named() -> None:
    with pytest.raises(FileNotFoundError, match="no-such-maze.ron"):
        gym.make("AiboNav/TMaze-v0", world="no-such-maze.ron")


def test_a_broken_world_file_names_the_file_and_the_place(tmp_path: Path) -> None:
    bad = tmp_path / "broken.ron"
    bad.write_text("(name: \"broken\", seed: oops)\n")
    with pytest.raises(ValueError, match="broken.ron"):
        AiboNavEnv(world=bad)


def test_bad_modes_are_refused_with_the_choices() -> None:
    with pytest.raises(ValueError, match="obs_mode 'pixels'"):
        AiboNavEnv(obs_mode="pixels")
    with pytest.raises(ValueError, match="action_mode 'fast'.*'closed'"):
        AiboNavEnv(action_mode="fast")
    with pytest.raises(ValueError, match="render_mode 'human'"):
        AiboNavEnv(render_mode="human")
    with pytest.raises(ValueError, match="action_mode"):
        aibo_nav._core.SimEnv("tmaze", "fast")


def test_step_before_reset_and_bad_actions_raise() -> None:
    env = AiboNavEnv(action_mode="open")
    with pytest.raises(ResetNeeded, match="call reset"):
        env.step(0)
    with pytest.raises(ResetNeeded):
        gym.make("AiboNav/TMaze-v0", action_mode="open").step(0)
    core = aibo_nav._core.SimEnv("tmaze", "open")
    with pytest.raises(RuntimeError, match="before reset"):
        core.step(0)
    with pytest.raises(ValueError, match="action 7"):
        core.step(7)
    env.reset(seed=0)
    for bad in (4, -1, 1.5, "LEFT"):
        with pytest.raises(ValueError, match="not in Discrete"):
            env.step(bad)
    with pytest.raises(ValueError, match="action -1"):
        env.unwrapped._core.step(-1)
    with pytest.raises(ValueError, match="'experiment'"):
        env.reset(options={"speed": 2})
    env.close()


def test_an_ended_episode_must_be_reset() -> None:
    env = AiboNavEnv(action_mode="open")
    env.reset(seed=0)
    for a in [0, 0, 0, 0, 0, 0, 0, 0, 2, 0, 0]:
        _, _, terminated, truncated, _ = env.step(a)
    assert terminated, "the goal"
    with pytest.raises(ResetNeeded, match="ended"):
        env.step(0)
    env.close()
