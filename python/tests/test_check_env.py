"""Gymnasium's own checker passes on both environments in both observation modes, with no
warning (the actions open loop, the test mode)."""

from __future__ import annotations

import warnings

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import aibo_nav  # noqa: F401  (registers the environments)


@pytest.mark.parametrize("env_id", ["AiboNav/TMaze-v0", "AiboNav/TMazeMirrored-v0"])
@pytest.mark.parametrize("obs_mode", ["state", "image"])
def test_check_env_passes_without_warnings(env_id: str, obs_mode: str) -> None:
    env = gym.make(env_id, obs_mode=obs_mode, action_mode="open", render_mode="rgb_array")
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        check_env(env.unwrapped)
    env.close()
    messages = [f"{w.category.__name__}: {w.message}" for w in caught]
    assert messages == [], messages


def test_the_spaces_are_the_documented_ones() -> None:
    state = gym.make("AiboNav/TMaze-v0", action_mode="open")
    assert state.observation_space == gym.spaces.Box(0, 1, (53,), np.float32)
    assert state.action_space == gym.spaces.Discrete(4)
    assert state.spec.max_episode_steps == 100
    image = gym.make("AiboNav/TMaze-v0", obs_mode="image", action_mode="open")
    camera = image.observation_space["camera"]
    assert (camera.shape, camera.dtype, camera.low.min(), camera.high.max()) == (
        (160, 208, 1),
        np.uint8,
        0,
        255,
    )
    ir = image.observation_space["ir"]
    assert ir.shape == (3,) and ir.dtype == np.float32
    assert list(ir.low) == [50, 200, 100] and list(ir.high) == [500, 1500, 900]
    # Making an environment opens no graphics device: the first reset does.
    assert not state.unwrapped._core.is_live
    state.close()
    image.close()
