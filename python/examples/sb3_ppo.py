"""Stable-Baselines3's PPO on AiboNav/TMaze-v0, beside the thesis's Natural Actor-Critic.

SB3 and PyTorch are not dependencies of aibo_nav (nor installed by the tests); install them
into the same virtual environment first:

    pip install "stable-baselines3>=2.3"          # pulls PyTorch (CPU wheels: add
                                                  #   --extra-index-url https://download.pytorch.org/whl/cpu)
    python python/examples/sb3_ppo.py --timesteps 2000 --out out/sb3-ppo

It trains on the 53-value state (as NAC does), closed-loop actions (the learning; about 0.4 s
each on a CPU, so 2,000 timesteps take about 15 minutes), two environments in subprocesses, and
then scores 20 greedy episodes on evaluation seeds disjoint from training's (as `aibo-nav
experiment learning` scores NAC's fresh episodes, by ground truth: the goal reached). Writes
DIR/ppo.zip and DIR/sb3_ppo.json. `--actions open` is the smoke test of the script, not a result.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
from pathlib import Path

import gymnasium as gym

import aibo_nav  # noqa: F401

try:
    from stable_baselines3 import PPO
    from stable_baselines3.common.env_util import make_vec_env
    from stable_baselines3.common.vec_env import SubprocVecEnv
except ImportError:
    sys.exit(
        "sb3_ppo.py needs Stable-Baselines3 (and PyTorch): pip install 'stable-baselines3>=2.3'"
    )

# Training episodes use run seeds from TRAIN_SEED up (experiment k of run seed TRAIN_SEED + i);
# evaluation uses EVALUATION_SEED, as the learning experiment's fresh episodes (offset 1e6).
TRAIN_SEED = 10_000
EVALUATION_SEED = 1_000_000 + TRAIN_SEED


def wilson(k: int, n: int, z: float = 1.959963984540054) -> list[float]:
    if n == 0:
        return [0.0, 1.0]
    p = k / n
    denom = 1 + z * z / n
    centre = (p + z * z / (2 * n)) / denom
    half = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / denom
    return [round(max(0.0, centre - half), 4), round(min(1.0, centre + half), 4)]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--timesteps", type=int, default=2000)
    parser.add_argument("--episodes", type=int, default=20, help="evaluation episodes")
    parser.add_argument("--actions", choices=["closed", "open"], default="closed")
    parser.add_argument("--envs", type=int, default=2)
    parser.add_argument("--out", type=Path, default=Path("out/sb3-ppo"))
    args = parser.parse_args()
    args.out.mkdir(parents=True, exist_ok=True)
    kwargs = {"action_mode": args.actions}
    vec = make_vec_env(
        "AiboNav/TMaze-v0",
        n_envs=args.envs,
        seed=TRAIN_SEED,
        env_kwargs=kwargs,
        vec_env_cls=SubprocVecEnv,
        vec_env_kwargs={"start_method": "spawn"},
    )
    model = PPO("MlpPolicy", vec, n_steps=128, batch_size=64, seed=0, verbose=1)
    model.learn(total_timesteps=args.timesteps)
    model.save(args.out / "ppo.zip")
    vec.close()

    env = gym.make("AiboNav/TMaze-v0", **kwargs)
    goals = 0
    for k in range(args.episodes):
        obs, info = env.reset(seed=EVALUATION_SEED, options={"experiment": k})
        done = False
        while not done:
            action, _ = model.predict(obs, deterministic=True)
            obs, _, terminated, truncated, info = env.step(int(action))
            done = terminated or truncated
        goals += bool(info["goal_reached"])
    env.close()
    result = {
        "learner": "sb3_ppo",
        "timesteps": args.timesteps,
        "actions": args.actions,
        "fresh_episodes": args.episodes,
        "fresh_success_rate": round(goals / args.episodes, 4),
        "fresh_success_rate_ci95": wilson(goals, args.episodes),
        "evaluation_seed": EVALUATION_SEED,
        "note": "goal_reached by the tracker (the reward's); NAC's table scores by ground truth",
    }
    (args.out / "sb3_ppo.json").write_text(json.dumps(result, indent=2) + "\n")
    print(json.dumps(result, indent=2))


if __name__ == "__main__":
    main()
