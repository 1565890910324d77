"""A random agent in the simulated T-maze (closed-loop actions, ~0.4 s each on a CPU)."""
import gymnasium as gym
import aibo_nav  # noqa: F401  (registers AiboNav/TMaze-v0)

env = gym.make("AiboNav/TMaze-v0", render_mode="rgb_array")
obs, info = env.reset(seed=0)
for t in range(100):
    obs, reward, terminated, truncated, info = env.step(env.action_space.sample())
    print(f"{t}: reward {reward:+.3f} {info['track_status']} {info['action_outcome']}")
    if terminated or truncated:
        break
env.close()
