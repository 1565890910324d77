"""aibo_nav: Gymnasium environments of the aibo-nav T-maze.

A simulated Sony Aibo ERS-7 learns to find the exit of a T-maze from its camera (a
Bag-of-Visual-Words state of 53 values) with the reward of an overhead tracker. The Rust core
(`aibo_nav._core`) simulates, renders and tracks; this package is the thin Gymnasium layer.

Importing the package registers the environments (and opens no graphics device):

    AiboNav/TMaze-v0           the built-in T-maze (worlds/tmaze.ron)
    AiboNav/TMazeMirrored-v0   its mirror image (worlds/tmaze-mirrored.ron)

Both take ``world=PATH`` (any world file), ``obs_mode="state" | "image"``,
``action_mode="closed" | "open"`` (open loop: tests and smoke runs only),
``render_mode="rgb_array"`` and ``dictionary=FILE``; see :class:`aibo_nav.env.AiboNavEnv`.
"""

from __future__ import annotations

import os

# Mesa's Vulkan device-selection layer prints an error at every instance when XDG_RUNTIME_DIR
# is unset; the Rust side picks the adapter itself (as the CLI's main does). Set before the
# extension starts any thread.
if "NODEVICE_SELECT" not in os.environ and "MESA_VK_DEVICE_SELECT" not in os.environ:
    os.environ["NODEVICE_SELECT"] = "1"

from gymnasium.envs.registration import register, registry

from . import _core
from ._core import __version__
from .env import ACTIONS, MAX_EPISODE_STEPS, AiboNavEnv

__all__ = ["ACTIONS", "MAX_EPISODE_STEPS", "AiboNavEnv", "__version__", "cli", "register_envs"]

#: The registered environments and their worlds (built-in names).
ENVIRONMENTS = {
    "AiboNav/TMaze-v0": "tmaze",
    "AiboNav/TMazeMirrored-v0": "tmaze-mirrored",
}


def cli(*args: str) -> int:
    """Runs the ``aibo-nav`` command line in this process: ``cli("episode", "--actions", "0,2",
    "--out", "out/ep")``. Returns the exit status (0 success, 1 an error printed on stderr, 2 a
    usage error)."""
    return _core.cli([str(a) for a in args])


def register_envs() -> None:
    """Registers the environments with Gymnasium (done at import; idempotent)."""
    for env_id, world in ENVIRONMENTS.items():
        if env_id in registry:
            continue
        register(
            id=env_id,
            entry_point="aibo_nav.env:AiboNavEnv",
            # The thesis's maxIterations: Gymnasium's TimeLimit truncates the experiment.
            max_episode_steps=MAX_EPISODE_STEPS,
            kwargs={"world": world},
            nondeterministic=False,
        )


register_envs()
