"""The Language Rearrangement environment: an episode from a shard, the fixed skill actions, the paper's reward.

reward = 10 * success + 5 * (new subgoals) - 0.1 * invalid - 0.01 per step. Subgoals are the
states along the stored optimal plan and are reached in order: step i of the plan makes
subgoal i true, and each pays once, the first time it holds after all earlier ones did.
The standard variant ends on success; invalid skills are no-ops. The harder variant ends on the
first invalid skill and succeeds only on STOP with the goal true and nothing disturbed: no object the
goal does not name may be left off the receptacle it started on (`domain.disturbed_objects`; every
step's info lists them under "disturbed"). Both truncate after 32 steps.

After the end (terminated or truncated) the episode is absorbing: step() changes nothing, pays 0.0,
keeps `steps` where it ended (never past 32) and returns the same terminated and truncated flags,
until reset(). An action outside Discrete(N), render() before reset() and any call after close()
raise LangbenchError.
"""

from __future__ import annotations

import numbers
from collections import OrderedDict
from collections.abc import Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from langbench.domain import DOMAIN, Domain, disturbed_objects
from langbench.env.actions import SkillKind, build_actions
from langbench.env.dataset import CompiledEpisode, compile_episode, load_episodes
from langbench.env.observe import TEXT_LENGTH, Observer
from langbench.env.state import SkillState
from langbench.episodes import Episode
from langbench.episodes.schema import instruction_problem
from langbench.errors import LangbenchError
from langbench.logic import Fact
from langbench.logic.evaluate import holds
from langbench.world import Catalogue, load_catalogue

SUCCESS_REWARD = 10.0
SUBGOAL_REWARD = 5.0
INVALID_PENALTY = 0.1
STEP_PENALTY = 0.01
IMAGE_SIZE = 336  # default rgb_size: the frame side the vision-language protocol sends (learned policies may ask for 128)
MIN_IMAGE_SIZE = 16
MAX_IMAGE_SIZE = 4096  # a 48 MiB frame, as large as `render --size` draws; the side is squared, so it needs a bound
COMPILED_CACHE = 1024  # compiled episodes kept (about 80 KB each); an evaluation split fits whole

if TYPE_CHECKING:
    from langbench.scenes.camera import Frame

Observation = dict[str, Any]


class LanguageRearrangementEnv(gym.Env[Observation, np.int64]):
    """Rearrange objects in a house as an English instruction asks, one high-level skill per step.

    `data` is a split directory, a dataset root (all its splits) or a sequence of episodes.
    reset(options={"episode_index": i}) plays episode i; otherwise `np_random` draws one.
    Every info carries the feedback line and the reset info the action names (`skills`), so an agent
    needs no private knowledge of the action space. Only with `privileged=True` (oracles, imitation
    learning) does the reset info also carry the solution: the stored `plan`, `goal` and `subgoals`.
    With `rgb=True` the observation holds the robot's camera overview, `rgb_size` pixels square (336 by
    default; 128 suits a learned policy); `views()` gives it with the close-ups a vision-language model
    is sent. `list_objects=False` leaves the objects seen out of the feedback line, so they must be
    found in the pictures. `domain` is the skill table the actions and transitions come from (the
    standard one unless a researcher adds a skill).
    """

    metadata = {"render_modes": ["ansi", "rgb_array"], "render_fps": 2}

    def __init__(
        self,
        data: Path | str | Sequence[Episode],
        *,
        harder: bool = False,
        rgb: bool = False,
        render_mode: str | None = None,
        catalogue: Catalogue | None = None,
        privileged: bool = False,
        rgb_size: int = IMAGE_SIZE,
        list_objects: bool = True,
        domain: Domain = DOMAIN,
    ) -> None:
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise LangbenchError(f"render_mode {render_mode!r} is not one of {self.metadata['render_modes']}")
        if not isinstance(rgb_size, int) or isinstance(rgb_size, bool) or not MIN_IMAGE_SIZE <= rgb_size <= MAX_IMAGE_SIZE:
            raise LangbenchError(f"rgb_size must be an integer from {MIN_IMAGE_SIZE} to {MAX_IMAGE_SIZE} pixels, not {rgb_size!r}")
        self.catalogue = catalogue or load_catalogue()
        self.rgb_size = rgb_size
        self.list_objects = list_objects
        self.episodes = load_episodes(data)
        self.harder = harder
        self.privileged = privileged
        self.rgb = rgb
        self.render_mode = render_mode
        self.domain = domain
        self.actions = build_actions(self.catalogue, domain)
        self.action_names = tuple(action.name for action in self.actions)
        self.action_space = spaces.Discrete(len(self.actions))
        self.observer = Observer(self.catalogue)
        observation = self.observer.space()
        if rgb:
            observation["rgb"] = spaces.Box(0, 255, (rgb_size, rgb_size, 3), np.uint8)
        self.observation_space = spaces.Dict(observation)
        self._compiled: OrderedDict[int, CompiledEpisode] = OrderedDict()
        self.cache_size = COMPILED_CACHE
        self._camera: Any = None
        self._current: CompiledEpisode | None = None
        self._state: SkillState | None = None
        self._steps = 0
        self._progress = 0
        self._feedback = ""
        self._image: np.ndarray | None = None  # the last overview; None when the state changed since
        self._views: tuple[Frame, ...] | None = None  # the last views; None when the state changed since
        self._ended: tuple[bool, bool, dict[str, Any]] | None = None  # (terminated, truncated, info) once the episode is over
        self._closed = False

    def _episode(self, index: int) -> CompiledEpisode:
        compiled = self._compiled.get(index)
        if compiled is not None:
            self._compiled.move_to_end(index)
            return compiled
        episode = self.episodes[index]
        problem = instruction_problem(episode.instruction)
        if problem is not None:
            raise LangbenchError(f"{problem} (the Text observation holds {TEXT_LENGTH} printable ASCII characters)", episode.episode_id)
        compiled = self._compiled[index] = compile_episode(episode, self.catalogue, self.domain)
        if len(self._compiled) > self.cache_size:
            self._compiled.popitem(last=False)
        return compiled

    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None) -> tuple[Observation, dict[str, Any]]:
        self._check_open("reset()")
        super().reset(seed=seed)
        options = options or {}
        if "episode_index" in options:
            index = int(options["episode_index"])
            if not 0 <= index < len(self.episodes):
                raise LangbenchError(f"episode_index {index} out of range: {len(self.episodes)} episodes")
        else:
            index = int(self.np_random.integers(len(self.episodes)))
        current = self._current = self._episode(index)
        self._state = current.start.clone()
        self._steps = 0
        self._progress = 0
        self._ended = None
        self._feedback = self.observer.describe(self._state, current.layout, self.list_objects)
        self._image = self._views = None
        if self._camera is not None or self.rgb or self.render_mode == "rgb_array":
            self._load_camera(current.episode)
        episode = current.episode
        info: dict[str, Any] = {"episode_id": episode.episode_id, "split": episode.split, "skills": self.action_names, "feedback": self._feedback}
        if self.privileged:
            info.update(plan=tuple(episode.plan), goal=episode.goal, subgoals=tuple(tuple(step) for step in episode.subgoals))
        return self._observe(), info

    @property
    def episode(self) -> Episode:
        """The episode being played (after reset)."""
        if self._current is None:
            raise LangbenchError("call reset() before reading the episode")
        return self._current.episode

    @property
    def compiled(self) -> CompiledEpisode:
        """The episode being played with its grounded goal, start facts and symbols (after reset)."""
        if self._current is None:
            raise LangbenchError("call reset() before reading the episode")
        return self._current

    def facts(self) -> frozenset[Fact]:
        """The facts that hold now (a copy; after reset)."""
        if self._state is None:
            raise LangbenchError("call reset() before reading the state")
        return frozenset(self._state.facts)

    def step(self, action: np.int64 | int) -> tuple[Observation, float, bool, bool, dict[str, Any]]:
        self._check_open("step()")
        state, current = self._state, self._current
        if state is None or current is None:
            raise LangbenchError("call reset() before step()")
        act = self.actions[self.action_index(action)]
        if self._ended is not None:
            terminated, truncated, info = self._ended
            return self._observe(), 0.0, terminated, truncated, dict(info)
        self._steps += 1
        reward = -STEP_PENALTY
        failure = None
        success = terminated = False
        if act.kind is SkillKind.STOP:
            terminated = True
        else:
            failure = state.apply(act.verb, act.argument)
            if failure is not None:
                reward -= INVALID_PENALTY
                terminated = self.harder
            else:
                reward += SUBGOAL_REWARD * self._advance(current, state)
                if not self.harder and holds(current.goal, state.facts):
                    success = terminated = True
        disturbed = disturbed_objects(current.initial, state.facts, current.named)  # once a step: the info, and the harder STOP
        if act.kind is SkillKind.STOP:
            success = self.harder and holds(current.goal, state.facts) and not disturbed
        if success:
            reward += SUCCESS_REWARD
        truncated = not terminated and self._steps >= self.domain.budget
        feedback = self.observer.describe(state, current.layout, self.list_objects)
        if failure is not None:
            feedback = f"{feedback} {self.observer.failure(act, failure, state)}"
        self._feedback = feedback
        if failure is None and act.kind is not SkillKind.STOP:
            self._image = self._views = None
        info = {"success": success, "invalid": failure is not None, "failure": failure, "steps": self._steps, "subgoals_reached": self._progress, "feedback": feedback,
                "disturbed": disturbed}
        if terminated or truncated:
            self._ended = (terminated, truncated, {**info, "invalid": False, "failure": None})
        return self._observe(), reward, terminated, truncated, info

    def action_index(self, action: Any) -> int:
        """The index of an action of Discrete(N): an integer 0..N-1 (a Python or numpy integer, or a 0-d integer array)."""
        value = action.item() if isinstance(action, np.ndarray) and action.shape == () else action
        if isinstance(value, numbers.Integral) and not isinstance(value, (bool, np.bool_)) and 0 <= int(value) < len(self.actions):
            return int(value)
        raise LangbenchError(f"action {action!r} is not in the action space: an integer 0..{len(self.actions) - 1} (Discrete({len(self.actions)}))")

    def _check_open(self, call: str) -> None:
        if self._closed:
            raise LangbenchError(f"{call} after close(): the environment is closed; make a new one")

    def _advance(self, current: CompiledEpisode, state: SkillState) -> int:
        """Count the subgoals newly reached, in plan order."""
        reached = 0
        subgoals, facts = current.subgoals, state.facts
        while self._progress < len(subgoals) and subgoals[self._progress] <= facts:
            self._progress += 1
            reached += 1
        return reached

    def _observe(self) -> Observation:
        assert self._state is not None and self._current is not None
        observation = {"instruction": self._current.episode.instruction, "feedback": self._feedback, **self.observer.symbolic(self._state, self._current.layout)}
        if self.rgb:
            observation["rgb"] = self._frame()
        return observation

    def _load_camera(self, episode: Episode) -> None:
        from langbench.scenes.camera import HouseCamera

        if self._camera is None:
            self._camera = HouseCamera(self.catalogue, self.rgb_size)
        self._camera.load(episode.receptacles, episode.objects)

    def _frame(self) -> np.ndarray:
        """The current overview; invalid skills and STOP change nothing, so their frame is the last one, copied."""
        if self._image is None:
            self._image = self._views[0].rgb if self._views is not None else self._camera.render(*self._camera_state())
        return self._image.copy()

    def views(self) -> tuple[Frame, ...]:
        """Every view of the current state, what a vision-language agent is sent (scenes/views.py), `rgb_size` pixels square.

        The overview (the `rgb` observation) comes first, then close-ups of the objects it draws
        under 150 px at 336 px, at most MAX_VIEWS in all; each Frame has its picture (`rgb`) and
        says what it shows (`label`). The views depend on the state, never on `rgb_size`.
        """
        self._check_open("views()")
        if self._current is None:
            raise LangbenchError("call reset() before views()")
        if self._camera is None:
            self._load_camera(self._current.episode)
        if self._views is None:
            self._views = self._camera.frames(*self._camera_state())
            self._image = self._views[0].rgb  # the overview: the `rgb` observation of this state, drawn once
        return self._views

    def _camera_state(self) -> tuple[str, dict[str, str | None], frozenset[str]]:
        """Where the robot stands, where each object is (None: held) and which containers are open."""
        state = self._state
        assert state is not None
        where: dict[str, str | None] = {obj: receptacle for receptacle, shelf in state.contents.items() for ids in shelf.values() for obj in ids}
        if state.held is not None:
            where[state.held] = None
        return state.location, where, frozenset(state.opened)

    def render(self) -> str | np.ndarray | None:
        self._check_open("render()")
        if self._current is None and self.render_mode is not None:
            raise LangbenchError("call reset() before render()")
        if self.render_mode == "ansi":
            return self._feedback + "\n"
        if self.render_mode == "rgb_array":
            return self._frame()
        return None

    def close(self) -> None:
        if self._camera is not None:
            self._camera.close()
            self._camera = None
        self._closed = True
        super().close()
