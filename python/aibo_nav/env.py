"""The Gymnasium environment over the Rust simulator (``aibo_nav._core.SimEnv``).

One *episode* is one *experiment* of the thesis: it ends at the goal or out of the workspace
(``terminated``), when the tracker loses the robot three actions in a row (``truncated``), or at
the time limit of 100 actions (``truncated``, by Gymnasium's ``TimeLimit`` from the
registration's ``max_episode_steps``).

Seeds. ``reset(seed=S)`` starts experiment 0 of the run seed S, exactly as
``aibo-nav episode --seed S`` and ``aibo-nav train --seed S`` do; each later ``reset()``
without a seed starts the next experiment of that run (1, 2, ...), as a training run does.
``options={"experiment": E}`` picks experiment E. Without any seed, the run seed is 0: the
environment never draws from the operating system's entropy. The same seed and actions give
the same observations, rewards and infos, from Python and from the CLI.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium import spaces
from gymnasium.error import ResetNeeded

from . import _core

#: The actions, by index (the Rust API's ``Action``).
ACTIONS = ("FORWARD", "BACKWARD", "LEFT", "RIGHT")
#: The thesis's maxIterations: actions per experiment (the registration's TimeLimit).
MAX_EPISODE_STEPS = 100
#: Observation modes.
OBS_MODES = ("state", "image")
#: Action modes: closed loop by vision (the learning) or open loop (tests and smoke runs only).
ACTION_MODES = ("closed", "open")

_SHIPPED_DICTIONARIES = Path(__file__).resolve().parent / "data" / "dictionaries"


class AiboNavEnv(gym.Env):
    """The simulated Aibo in a maze (see the module docs).

    Args:
        world: a world file (RON) or a built-in world's name (``tmaze``, ``tmaze-mirrored``,
            ``empty``). A file of that name in the working folder wins, as in the CLI.
        obs_mode: ``"state"`` (default): the Bag-of-Visual-Words state,
            ``Box(0, 1, (53,), float32)`` (50-word histogram and the three IR readings,
            L2-normalised, CONVENTIONS.md "Learning"); ``"image"``: a ``Dict`` with
            ``camera``, the robot camera's grey frame ``Box(0, 255, (160, 208, 1), uint8)``,
            and ``ir``, the near, far and chest IR distances in mm, each within its sensor's
            range.
        action_mode: ``"closed"`` (default): each action closed loop by vision, as the
            learning runs (about 0.4 s per action on a CPU); ``"open"``: open loop, for tests and
            smoke runs only (about 10-50 ms per action), labelled so in ``info``.
        render_mode: ``None`` or ``"rgb_array"``: ``render()`` returns the zenith camera's frame
            of the last reset or step, ``(360, 480, 3)`` uint8 (480 wide, 360 high, sRGB).
        dictionary: a dictionary file (``aibo-nav dictionary --out FILE``); default: the world's
            default dictionary from the cache the CLI uses (``$XDG_CACHE_HOME/aibo-nav``),
            seeded from the wheel's prebuilt one where it was built on this graphics adapter,
            else built there on first use (about a minute on a CPU).
        gamma: the discount the reward's potential-based shaping uses (default 0.95, the
            ``robust`` preset's).

    Nothing is simulated or rendered, and no graphics device is opened, before the first
    ``reset``; ``close()`` frees the renderer. The Rust side releases the GIL while it works.
    """

    metadata = {"render_modes": ["rgb_array"], "render_fps": 2}

    def __init__(
        self,
        world: str | Path = "tmaze",
        obs_mode: str = "state",
        action_mode: str = "closed",
        render_mode: str | None = None,
        dictionary: str | Path | None = None,
        gamma: float = 0.95,
    ) -> None:
        if obs_mode not in OBS_MODES:
            raise ValueError(f"obs_mode {obs_mode!r}: expected one of {OBS_MODES}")
        if action_mode not in ACTION_MODES:
            raise ValueError(
                f"action_mode {action_mode!r}: expected 'closed' (by vision, the learning) "
                "or 'open' (open loop: tests and smoke runs only)"
            )
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ValueError(
                f"render_mode {render_mode!r}: expected None or one of {self.metadata['render_modes']}"
            )
        self.render_mode = render_mode
        self.obs_mode = obs_mode
        self.action_mode = action_mode
        self._core = _core.SimEnv(
            str(world),
            action_mode,
            None if dictionary is None else str(dictionary),
            float(gamma),
            str(_SHIPPED_DICTIONARIES),
        )
        self.action_space = spaces.Discrete(len(ACTIONS))
        if obs_mode == "state":
            self.observation_space = spaces.Box(
                0.0, 1.0, (self._core.state_len,), dtype=np.float32
            )
        else:
            width, height = self._core.camera_size
            ranges = np.array(self._core.ir_ranges_mm, dtype=np.float32)
            self.observation_space = spaces.Dict(
                {
                    "camera": spaces.Box(0, 255, (height, width, 1), dtype=np.uint8),
                    "ir": spaces.Box(ranges[:, 0], ranges[:, 1], (3,), dtype=np.float32),
                }
            )
        self._run_seed: int | None = None
        self._experiment = 0
        self._running = False

    @property
    def world_name(self) -> str:
        """The world's name (its file's ``name``)."""
        return self._core.world_name

    @property
    def dictionary_path(self) -> str | None:
        """The dictionary file in use (None before the first reset)."""
        return self._core.dictionary_path

    def reset(
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[Any, dict[str, Any]]:
        super().reset(seed=seed)
        options = dict(options or {})
        experiment = options.pop("experiment", None)
        if options:
            raise ValueError(
                f"reset options {sorted(options)}: the only option is 'experiment' (an int >= 0)"
            )
        if seed is not None:
            if int(seed) < 0:
                raise ValueError(f"seed {seed}: expected an int >= 0")
            self._run_seed, self._experiment = int(seed), 0
        elif self._run_seed is None:
            self._run_seed, self._experiment = 0, 0
        else:
            self._experiment += 1
        if experiment is not None:
            if int(experiment) < 0:
                raise ValueError(f"experiment {experiment}: expected an int >= 0")
            self._experiment = int(experiment)
        state, info = self._core.reset(self._run_seed, self._experiment)
        self._running = True
        return self._observation(state), self._info(info)

    def step(self, action: Any) -> tuple[Any, float, bool, bool, dict[str, Any]]:
        if not self.action_space.contains(action):
            raise ValueError(
                f"action {action!r} is not in Discrete(4): 0 FORWARD, 1 BACKWARD, 2 LEFT, 3 RIGHT"
            )
        if not self._running:
            raise ResetNeeded(
                "step() before reset(), or after the episode ended: call reset() first"
            )
        state, reward, terminated, truncated, info = self._core.step(int(action))
        self._running = not (terminated or truncated)
        return self._observation(state), float(reward), terminated, truncated, self._info(info)

    def render(self) -> np.ndarray | None:
        if self.render_mode is None:
            gym.logger.warn(
                "render() without a render_mode: make the environment with render_mode='rgb_array'"
            )
            return None
        frame = self._core.zenith()
        if frame is None:
            raise ResetNeeded("render() before reset(): call reset() first")
        width, height = self._core.zenith_size
        return np.frombuffer(frame, dtype=np.uint8).reshape(height, width, 3).copy()

    def close(self) -> None:
        self._core.close()
        self._running = False

    def _observation(self, state: bytes) -> Any:
        if self.obs_mode == "state":
            x = np.frombuffer(state, dtype="<f4").astype(np.float32)
            # The L2 normalisation can round a lone component to 1 + 1 ulp.
            return np.clip(x, 0.0, 1.0, out=x)
        camera = self._core.camera()
        if camera is None:
            raise RuntimeError("the simulator gave no camera frame with the state")
        width, height = self._core.camera_size
        return {
            "camera": np.frombuffer(camera, dtype=np.uint8).reshape(height, width, 1).copy(),
            "ir": np.array(self._core.ir_mm(), dtype=np.float32),
        }

    def _info(self, info: dict[str, Any]) -> dict[str, Any]:
        info["seed"] = self._run_seed
        info["experiment"] = self._experiment
        info["action_mode"] = self.action_mode
        return info

    def __repr__(self) -> str:
        return (
            f"AiboNavEnv(world={self.world_name!r}, obs_mode={self.obs_mode!r}, "
            f"action_mode={self.action_mode!r})"
        )
