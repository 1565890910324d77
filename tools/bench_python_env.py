#!/usr/bin/env python3
"""Steps per second of the Python environment against the same loop in Rust
(``examples/env_steps.rs``), and of ``AsyncVectorEnv`` with N environments (spawn).

    python tools/bench_python_env.py [open|closed] [STEPS] [--vector N]

Run it in a venv with the package (``make python``); compare with
``cargo run --release --example env_steps -- open STEPS`` on the same machine, one after the
other (the same build profile: the wheel is a release build).
"""

from __future__ import annotations

import argparse
import time

import gymnasium as gym
import numpy as np

import aibo_nav  # noqa: F401

CYCLE = [2, 3, 0, 1]  # LEFT, RIGHT, FORWARD, BACKWARD: the episode goes on near the start


def single(mode: str, steps: int) -> float:
    env = gym.make("AiboNav/TMaze-v0", action_mode=mode)
    core = env.unwrapped._core
    env.reset(seed=0)
    stepping, in_rust, resets = 0.0, 0.0, 0
    for k in range(steps):
        started = time.perf_counter()
        _, _, terminated, truncated, _ = env.step(CYCLE[k % 4])
        stepping += time.perf_counter() - started
        in_rust += core.last_step_s
        if terminated or truncated:
            resets += 1
            env.reset()
    env.close()
    binding = stepping - in_rust
    print(f"python: {steps} {mode} steps in {stepping:.2f} s: {steps / stepping:.1f} steps/s "
          f"({resets} resets); rl::Env::step {in_rust:.2f} s of it, the binding and Gymnasium's "
          f"wrappers {binding * 1e3 / steps:.3f} ms a step ({100 * binding / stepping:.2f} %)")
    return steps / stepping


def vector(mode: str, steps: int, n: int) -> float:
    vec = gym.make_vec(
        "AiboNav/TMaze-v0",
        num_envs=n,
        vectorization_mode="async",
        vector_kwargs={"context": "spawn"},
        action_mode=mode,
    )
    vec.reset(seed=list(range(n)))
    vec.step(np.array([CYCLE[0]] * n))  # every worker built and warm
    started = time.perf_counter()
    for k in range(1, steps + 1):
        vec.step(np.array([CYCLE[k % 4]] * n))
    elapsed = time.perf_counter() - started
    vec.close()
    total = steps * n
    print(f"AsyncVectorEnv({n}, spawn): {total} {mode} steps in {elapsed:.2f} s: "
          f"{total / elapsed:.1f} steps/s")
    return total / elapsed


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("mode", nargs="?", default="open", choices=["open", "closed"])
    parser.add_argument("steps", nargs="?", type=int, default=200)
    parser.add_argument("--vector", type=int, default=0, help="also N environments in AsyncVectorEnv")
    args = parser.parse_args()
    single(args.mode, args.steps)
    if args.vector:
        vector(args.mode, args.steps // args.vector, args.vector)


if __name__ == "__main__":
    main()
