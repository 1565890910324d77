"""render() gives the zenith frame and close() frees the renderer; the Rust side releases the
GIL while it steps (another Python thread runs meanwhile); AsyncVectorEnv under the spawn start
method gives the episodes of single environments."""

from __future__ import annotations

import threading
import time

import gymnasium as gym
import numpy as np

import aibo_nav  # noqa: F401


def test_render_returns_the_zenith_frame_and_close_frees_the_renderer() -> None:
    env = gym.make("AiboNav/TMaze-v0", action_mode="open", render_mode="rgb_array")
    env.reset(seed=0)
    frame = env.render()
    assert frame.shape == (360, 480, 3) and frame.dtype == np.uint8
    assert frame.std() > 10, "a picture, not a blank"
    env.step(0)
    after = env.render()
    assert not np.array_equal(frame, after), "the robot moved"
    core = env.unwrapped._core
    assert core.is_live
    env.close()
    assert not core.is_live
    env.close()  # twice is fine
    obs, _ = env.reset(seed=0)  # and a closed environment can start again
    assert obs.shape == (53,)
    env.close()


def test_other_threads_run_while_rust_steps() -> None:
    core = aibo_nav.AiboNavEnv(action_mode="open")._core
    core.reset(0, 0)
    windows: list[tuple[float, float]] = []
    started = threading.Event()

    def steps() -> None:
        started.set()
        for a in [1, 0, 1, 0, 1, 0]:
            t0 = time.perf_counter()
            core.step(a)
            windows.append((t0, time.perf_counter()))

    worker = threading.Thread(target=steps)
    worker.start()
    started.wait()
    stamps = []
    while worker.is_alive():
        stamps.append(time.perf_counter())
        time.sleep(0.0005)  # gives the GIL back at once: this thread never holds it long
    worker.join()
    core.close()
    # A thread can run Python only while the GIL is free: with the GIL held through a step no
    # stamp could fall inside a step (2 ms margins for the call's own Python-side edges).
    inside = sum(1 for s in stamps for t0, t1 in windows if t0 + 0.002 < s < t1 - 0.002)
    assert inside >= 5, (inside, len(stamps), [round(t1 - t0, 4) for t0, t1 in windows])


def test_async_vector_env_with_spawn_equals_single_environments() -> None:
    actions = [[0, 2], [0, 3], [2, 0]]
    # make_vec sends the environment's spec to the workers: a spawned worker imports the
    # entry point (aibo_nav.env), which registers the environments, without a registry lookup.
    vec = gym.make_vec(
        "AiboNav/TMaze-v0",
        num_envs=2,
        vectorization_mode="async",
        vector_kwargs={"context": "spawn"},
        action_mode="open",
    )
    assert isinstance(vec, gym.vector.AsyncVectorEnv)
    obs, infos = vec.reset(seed=[3, 4])
    got = [obs]
    for a in actions:
        obs, rewards, terminated, truncated, infos = vec.step(np.array(a))
        got.append((obs, rewards))
    vec.close()
    for i, seed in enumerate([3, 4]):
        env = gym.make("AiboNav/TMaze-v0", action_mode="open")
        o, _ = env.reset(seed=seed)
        assert np.array_equal(o, got[0][i])
        for k, a in enumerate(actions):
            o, r, *_ = env.step(a[i])
            assert np.array_equal(o, got[k + 1][0][i]) and r == got[k + 1][1][i]
        env.close()
