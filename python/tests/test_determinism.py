"""Two environments with the same seed give the same observations, rewards and infos; another
seed gives another episode; reset() without a seed goes on to the run's next experiment."""

from __future__ import annotations

import gymnasium as gym
import numpy as np

import aibo_nav  # noqa: F401

ACTIONS = [0, 2, 0, 3, 0, 1, 0, 0]


def episode(env: gym.Env, seed: int, actions: list[int]) -> list[tuple]:
    obs, info = env.reset(seed=seed)
    out = [(obs, None, info)]
    for a in actions:
        obs, reward, terminated, truncated, info = env.step(a)
        out.append((obs, reward, info))
        if terminated or truncated:
            break
    return out


def same(a: list[tuple], b: list[tuple]) -> bool:
    if len(a) != len(b):
        return False
    for (oa, ra, ia), (ob, rb, ib) in zip(a, b):
        if isinstance(oa, dict):
            if not all(np.array_equal(oa[k], ob[k]) for k in oa):
                return False
        elif not np.array_equal(oa, ob):
            return False
        if ra != rb or ia != ib:
            return False
    return True


def test_same_seed_gives_identical_observations_rewards_and_infos() -> None:
    for obs_mode in ["state", "image"]:
        one = gym.make("AiboNav/TMaze-v0", obs_mode=obs_mode, action_mode="open")
        two = gym.make("AiboNav/TMaze-v0", obs_mode=obs_mode, action_mode="open")
        a, b = episode(one, 5, ACTIONS), episode(two, 5, ACTIONS)
        assert len(a) > 2
        assert same(a, b), obs_mode
        assert a[1][2]["true_x_m"] is not None, "the simulator's ground truth is in info"
        assert a[1][2]["action_outcome"] in {"completed", "vetoed", "timed_out", "lost_lock"}
        assert a[0][2]["action_outcome"] is None
        one.close()
        two.close()


def test_another_seed_another_episode_and_reset_continues_the_run() -> None:
    env = gym.make("AiboNav/TMaze-v0", action_mode="open")
    _, seed5 = env.reset(seed=5)
    _, seed6 = env.reset(seed=6)
    assert (seed5["true_x_m"], seed5["true_y_m"]) != (seed6["true_x_m"], seed6["true_y_m"])
    assert (seed6["seed"], seed6["experiment"]) == (6, 0)
    _, next_one = env.reset()
    assert (next_one["seed"], next_one["experiment"]) == (6, 1)
    _, picked = env.reset(seed=6, options={"experiment": 1})
    assert picked == next_one
    env.close()
