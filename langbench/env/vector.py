"""N copies of the environment held as arrays and stepped in one call: `TokenObservation(LanguageRearrangementEnv)`, batched.

Each copy's state (robot, hand, objects, doors, steps, subgoal progress, the agent's memory) is a
row of arrays; a step of all copies is one compiled loop over integer tables made once per
episode (env/vector_tables.py, env/vector_kernel.py). Observations, rewards, terminated/truncated,
`success`, `disturbed` and `action_masks()` equal the single env's step by step
(tests/env/test_vector.py). Copy i draws its episodes from its own generator, seeded seed + i,
as `reset()` of the single env draws them, so the batch equals a `gymnasium.vector.SyncVectorEnv`
of single envs. Autoreset follows Gymnasium's modes: NEXT_STEP (the default: the step after an end
starts the next episode, ignoring its action) or SAME_STEP (the end's observation goes to
infos["final_obs"], the stable-baselines3 adapter's choice, learn/vecenv.py). The infos hold arrays:
success, invalid, failure (an index of `domain.Failure`, -1 for none), steps, subgoals_reached and
disturbed (how many objects; `disturbed_objects(i)` names them). A skill table with skills the
loop does not know (any row that is not the benchmark's own) steps every copy through the single
env instead: the same results, at the single env's speed.
"""

from __future__ import annotations

import numbers
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np
from gymnasium import spaces
from gymnasium.utils import seeding
from gymnasium.vector import AutoresetMode, VectorEnv
from gymnasium.vector.utils import batch_space

from langbench.domain import DOMAIN, Domain
from langbench.env.actions import SkillKind, build_actions
from langbench.env.dataset import compile_episode, load_episodes
from langbench.env.env import LanguageRearrangementEnv
from langbench.env.observe import TEXT_LENGTH
from langbench.env.vector_kernel import KEEP, advance
from langbench.env.vector_tables import FAILURES, CatalogueTables, EpisodeTables
from langbench.env.wrappers import FEEDBACK_LENGTH, INSTRUCTION_LENGTH, ObservationEncoder, TokenObservation, Tokenizer, Vocabulary, observer_lexicon
from langbench.episodes import Episode
from langbench.episodes.schema import instruction_problem
from langbench.errors import LangbenchError
from langbench.world import Catalogue, load_catalogue

STEP = -1  # new_episode value: step the copy with its action
OBSERVATION_KEYS = ("instruction", "feedback", "location", "holding", "visible", "opened", "left", "right", "visited", "last_action")
STATE_KEYS = ("location", "held", "at", "opened", "episode", "steps", "progress", "visited", "last_action", "counts")
DRAWN = 64  # episode indices each copy draws at once (EpisodeDraws)
INFO_KEYS = ("success", "invalid", "failure", "steps", "subgoals_reached", "disturbed")


class EpisodeDraws:
    """Each copy's generator of episode indices, drawn DRAWN at a time.

    `Generator.integers(n, size=k)` gives exactly the k values (and the end state) of k calls one by one,
    the single env's reset(), at the cost of one call: one call per ended copy had been a third of a step.
    `states()` gives each generator's state as if only the values taken so far had been drawn.
    """

    def __init__(self, generators: list[np.random.Generator], episodes: int) -> None:
        self.generators, self.episodes = generators, episodes
        self.values = np.zeros((len(generators), DRAWN), np.int64)
        self.taken = np.full(len(generators), DRAWN, np.int64)  # all taken: the next take draws again
        self.before: list[dict[str, Any] | None] = [None] * len(generators)  # each generator's state before its values were drawn

    def take(self, copies: np.ndarray) -> np.ndarray:
        for copy in copies[self.taken[copies] == DRAWN]:
            generator = self.generators[copy]
            self.before[copy] = generator.bit_generator.state
            self.values[copy] = generator.integers(self.episodes, size=DRAWN)
            self.taken[copy] = 0
        values = self.values[copies, self.taken[copies]]
        self.taken[copies] += 1
        return values

    def states(self) -> list[dict[str, Any]]:
        states = []
        for copy, generator in enumerate(self.generators):
            before = self.before[copy]
            if before is None or self.taken[copy] == DRAWN:
                states.append(generator.bit_generator.state)
                continue
            replay = np.random.Generator(type(generator.bit_generator)())
            replay.bit_generator.state = before
            replay.integers(self.episodes, size=int(self.taken[copy]))
            states.append(replay.bit_generator.state)
        return states

    @classmethod
    def restore(cls, states: list[dict[str, Any]], episodes: int) -> "EpisodeDraws":
        generators = [seeding.np_random(0)[0] for _ in states]
        for generator, state in zip(generators, states):
            generator.bit_generator.state = state
        return cls(generators, episodes)


class LanguageRearrangementVectorEnv(VectorEnv):  # type: ignore[type-arg]
    """`num_envs` copies of the env with TokenObservation's arrays, stepped at once (see the module docstring)."""

    def __init__(self, data: Path | str | Sequence[Episode], num_envs: int = 1, *, harder: bool = False, vocabulary: Vocabulary | None = None,
                 instruction_tokens: Tokenizer | None = None, instruction_length: int = INSTRUCTION_LENGTH,
                 feedback_length: int = FEEDBACK_LENGTH, catalogue: Catalogue | None = None, domain: Domain = DOMAIN,
                 autoreset_mode: AutoresetMode | str = AutoresetMode.NEXT_STEP, copy: bool = True) -> None:
        if not isinstance(num_envs, numbers.Integral) or isinstance(num_envs, bool) or num_envs < 1:
            raise LangbenchError(f"num_envs must be a whole number of at least 1, not {num_envs!r}")
        mode = AutoresetMode(autoreset_mode)
        if mode is AutoresetMode.DISABLED:
            raise LangbenchError("the batched env autoresets (NextStep or SameStep); step single envs to stop at an end")
        self.catalogue = catalogue or load_catalogue()
        self.episodes = load_episodes(data)
        self.num_envs, self.harder, self.domain, self.copy = int(num_envs), harder, domain, copy
        self.autoreset_mode = mode
        self.metadata = {"autoreset_mode": mode}
        if vocabulary is None:
            vocabulary = Vocabulary.build((episode.instruction for episode in self.episodes), observer_lexicon(self.catalogue))
        self.vocabulary = vocabulary
        self.encoder = ObservationEncoder(self.catalogue, vocabulary, instruction_tokens, instruction_length, feedback_length)
        self.actions = build_actions(self.catalogue, domain)
        self.single_observation_space = self.encoder.space
        self.single_action_space = spaces.Discrete(len(self.actions))
        self.observation_space = batch_space(self.single_observation_space, self.num_envs)
        self.action_space = spaces.MultiDiscrete(np.full(self.num_envs, len(self.actions)))
        fast = {"nav", "pick", "place", "open", "close"}
        self.reference = [] if all(a.kind is SkillKind.STOP or (a.kind is not None and a.verb in domain.standard_skills & fast)
                                   for a in self.actions) else [
            TokenObservation(LanguageRearrangementEnv(self.episodes, harder=harder, catalogue=self.catalogue, domain=domain), vocabulary,
                             self.encoder.instruction_tokens, instruction_length, feedback_length) for _ in range(self.num_envs)]
        if not self.reference:
            self.tables = CatalogueTables(self.encoder.observer, self.actions, vocabulary)
            self.compiled = EpisodeTables(len(self.episodes), self.tables, self.encoder.instruction_tokens, instruction_length)
        n, places, width = self.num_envs, len(self.encoder.observer.receptacle_index), 0 if self.reference else self.compiled.width
        self._state = {"location": np.zeros(n, np.int64), "held": np.full(n, -1, np.int64), "at": np.zeros((n, width), np.int64),
                       "opened": np.zeros((n, places), bool), "episode": np.full(n, -1, np.int64), "steps": np.zeros(n, np.int64),
                       "progress": np.zeros(n, np.int64), "visited": np.zeros((n, places), np.int8),
                       "last_action": np.full(n, len(self.actions), np.int64), "counts": np.zeros((n, self.encoder.observer.categories), np.int64)}
        self._out = {key: np.zeros((n, *space.shape), space.dtype) for key, space in self.single_observation_space.spaces.items()}
        self._masks = np.ones((n, len(self.actions)), bool)
        self._rewards, self._terminated, self._truncated = np.zeros(n), np.zeros(n, bool), np.zeros(n, bool)
        self._success, self._failure, self._disturbed = np.zeros(n, bool), np.full(n, -1, np.int64), np.zeros(n, np.int64)
        self._autoreset = np.zeros(n, bool)
        self._draws: EpisodeDraws | None = None
        self._started = False
        self._arguments: tuple[Any, ...] | None = None
        self.closed = False

    # -- Gymnasium's vector API -------------------------------------------------------------------------------------------------

    def reset(self, *, seed: int | Sequence[int | None] | None = None, options: dict[str, Any] | None = None) -> tuple[dict[str, Any], dict[str, Any]]:
        """Start an episode in every copy; seed seeds copy i with seed + i; options={"episode_index": i or one per copy} chooses them."""
        self._check_open("reset()")
        seeds = [None if seed is None else seed + i for i in range(self.num_envs)] if not isinstance(seed, Sequence) else list(seed)
        if len(seeds) != self.num_envs:
            raise LangbenchError(f"reset(seed=...) needs {self.num_envs} seeds, one per copy, not {len(seeds)}")
        if seed is not None or self._draws is None:
            self._draws = EpisodeDraws([seeding.np_random(s)[0] for s in seeds], len(self.episodes))
        chosen = (options or {}).get("episode_index")
        if chosen is not None:
            chosen = np.broadcast_to(np.asarray(chosen), (self.num_envs,))
            bad = [int(i) for i in chosen if not 0 <= int(i) < len(self.episodes)]
            if bad:
                raise LangbenchError(f"episode_index {bad[0]} out of range: {len(self.episodes)} episodes")
        if self.reference:
            for i, env in enumerate(self.reference):
                observation, _ = env.reset(seed=seeds[i] if seed is not None else None,
                                           options=None if chosen is None else {"episode_index": int(chosen[i])})
                self._write_reference(i, observation, env)
        else:
            new = self._draw(np.arange(self.num_envs)) if chosen is None else self._ready_all(np.array(chosen, np.int64))
            self._advance(np.zeros(self.num_envs, np.int64), new)
        self._autoreset[:] = False
        self._started = True
        return self.observations(), {"episode": self._state["episode"].copy()}

    def step(self, actions: Any) -> tuple[dict[str, Any], np.ndarray, np.ndarray, np.ndarray, dict[str, Any]]:
        self._check_open("step()")
        if not self._started:
            raise LangbenchError("call reset() before step()")
        actions = self._checked(actions)
        stepped = ~self._autoreset if self.autoreset_mode is AutoresetMode.NEXT_STEP else np.ones(self.num_envs, bool)
        new = np.full(self.num_envs, STEP, np.int64)
        rows = np.flatnonzero(~stepped)
        new[rows] = self._draw(rows)
        if self.reference:
            self._step_reference(actions, new)
        else:
            self._advance(actions, new)
        ended = self._terminated | self._truncated
        infos = self._infos(stepped)
        if self.autoreset_mode is AutoresetMode.SAME_STEP and ended.any():
            rows = np.flatnonzero(ended)
            infos["final_obs"] = {key: value[rows].copy() for key, value in self._out.items()}
            infos["final_rows"] = rows
            again = np.full(self.num_envs, KEEP, np.int64)
            again[rows] = self._draw(rows)
            results = [array.copy() for array in self._results()]
            if self.reference:
                self._step_reference(actions, again)
            else:
                self._advance(actions, again)
            for array, kept in zip(self._results(), results):
                array[:] = kept  # the step's results stand; the new episodes' first observations replace the last ones
        else:
            self._autoreset = ended
        return self.observations(), self._rewards.copy(), self._terminated.copy(), self._truncated.copy(), infos

    def action_masks(self) -> np.ndarray:
        """One row per copy: the skills its observation does not prove invalid (TokenObservation.action_masks)."""
        if not self._started:
            raise LangbenchError("call reset() before action_masks()")
        return self._masks.copy() if self.copy else self._masks

    def close_extras(self, **kwargs: Any) -> None:
        for env in self.reference:
            env.close()

    @property
    def episode_index(self) -> np.ndarray:
        """The episode each copy plays (its index in `episodes`)."""
        if self.reference:
            raise LangbenchError("a batched env over a non-standard skill table does not track episode indices (see `reference`)")
        return self._state["episode"].copy()

    def disturbed_objects(self, index: int) -> tuple[str, ...]:
        """The ids of the objects copy `index` has disturbed (the single env's info["disturbed"])."""
        if self.reference:
            return self._reference_disturbed[index]
        e = int(self._state["episode"][index])
        ids = self.compiled.object_ids[e]
        at, start, named = self._state["at"][index], self.compiled.start[e], self.compiled.named[e]
        return tuple(obj for o, obj in enumerate(ids) if not named[o] and at[o] != start[o])

    def facts(self, index: int) -> frozenset[tuple[str, ...]]:
        """The facts that hold now in copy `index` (the single env's facts())."""
        if self.reference:
            return self.reference[index].unwrapped.facts()
        state = self._state
        return self.compiled.facts(int(state["episode"][index]), int(state["location"][index]), int(state["held"][index]),
                                   state["at"][index, : self.compiled.objects[state["episode"][index]]], state["opened"][index])

    def camera_state(self, index: int) -> tuple[str, dict[str, str | None], frozenset[str]]:
        """Where copy `index`'s robot stands, where each object is (None: held) and which containers are open, as the
        single env hands its camera (env/vector_camera.py draws the frames)."""
        if self.reference:
            raise LangbenchError("a batched env over a non-standard skill table does not draw frames (see `reference`)")
        state, places = self._state, self.tables.places
        e = int(state["episode"][index])
        ids, at = self.compiled.object_ids[e], state["at"][index]
        where = {obj: None if at[o] < 0 else places[at[o]] for o, obj in enumerate(ids)}
        opened = frozenset(places[p] for p in np.flatnonzero(state["opened"][index] & self.compiled.container[e]))
        return places[int(state["location"][index])], where, opened

    @property
    def steps(self) -> np.ndarray:
        """The steps each copy has taken in its episode (0 right after it started)."""
        return self._state["steps"].copy()

    # -- resuming ---------------------------------------------------------------------------------------------------------------

    def get_state(self) -> dict[str, Any]:
        """Everything the next step depends on: the copies' arrays, their generators and the pending autoresets."""
        if self.reference:
            raise LangbenchError("a batched env over a non-standard skill table cannot save its state")
        arrays = {**{f"state.{k}": v.copy() for k, v in self._state.items()}, **{f"out.{k}": v.copy() for k, v in self._out.items()},
                  "masks": self._masks.copy(), "autoreset": self._autoreset.copy()}
        if self._draws is None:
            raise LangbenchError("call reset() before get_state()")
        return {"arrays": arrays, "generators": self._draws.states()}

    def set_state(self, saved: dict[str, Any]) -> None:
        """Continue from `get_state()`'s result (of a batched env with as many copies over the same episodes)."""
        arrays = saved["arrays"]
        if len(arrays["state.episode"]) != self.num_envs or len(saved["generators"]) != self.num_envs:
            raise LangbenchError(f"the saved state holds {len(arrays['state.episode'])} copies, this batched env {self.num_envs}")
        if int(arrays["state.episode"].max()) >= len(self.episodes):
            raise LangbenchError(f"the saved state plays episode {int(arrays['state.episode'].max())}; this batched env has {len(self.episodes)}")
        for index in np.unique(arrays["state.episode"]):
            self._ready(int(index))
        for key in self._state:
            self._state[key] = np.array(arrays[f"state.{key}"], self._state[key].dtype)
        while self.compiled.width < self._state["at"].shape[1]:  # the saving env had compiled a fuller episode
            self.compiled.widen()
        for key in self._out:
            self._out[key][:] = arrays[f"out.{key}"]
        self._masks[:] = arrays["masks"]
        self._autoreset[:] = arrays["autoreset"]
        self._disturbed[:] = [len(self.disturbed_objects(i)) for i in range(self.num_envs)]
        self._draws = EpisodeDraws.restore(saved["generators"], len(self.episodes))
        self._widen()
        self._started = True

    # -- inside -----------------------------------------------------------------------------------------------------------------

    def _check_open(self, call: str) -> None:
        if self.closed:
            raise LangbenchError(f"{call} after close(): the environment is closed; make a new one")

    def _checked(self, actions: Any) -> np.ndarray:
        array = np.asarray(actions)
        if array.shape != (self.num_envs,) or array.dtype.kind not in "iu":
            raise LangbenchError(f"actions must be an integer array of shape ({self.num_envs},), not {array.dtype} of shape {array.shape}")
        if array.size and (array.min() < 0 or array.max() >= len(self.actions)):
            raise LangbenchError(f"actions must lie in 0..{len(self.actions) - 1} (Discrete({len(self.actions)})), not {int(array.min())}..{int(array.max())}")
        return array.astype(np.int64, copy=False)

    def _draw(self, copies: np.ndarray) -> np.ndarray:
        """The next episode of each of `copies`: its generator's draw, as the single env's reset() draws it."""
        if self.reference:
            return np.zeros(len(copies), np.int64)  # the single envs draw their own
        assert self._draws is not None
        return self._ready_all(self._draws.take(copies))

    def _ready_all(self, indices: np.ndarray) -> np.ndarray:
        for index in np.unique(indices[~self.compiled.ready[indices]]):
            self._ready(int(index))
        return indices

    def _ready(self, index: int) -> int:
        """Compile episode `index` into the tables the first time it is drawn."""
        if not self.compiled.ready[index]:
            episode = self.episodes[index]
            problem = instruction_problem(episode.instruction)
            if problem is not None:
                raise LangbenchError(f"{problem} (the Text observation holds {TEXT_LENGTH} printable ASCII characters)", episode.episode_id)
            self.compiled.fill(index, compile_episode(episode, self.catalogue, self.domain))
            self._widen()
        return index

    def _widen(self) -> None:
        at = self._state["at"]
        if at.shape[1] < self.compiled.width:
            wider = np.zeros((self.num_envs, self.compiled.width), np.int64)
            wider[:, : at.shape[1]] = at
            self._state["at"] = wider
        self._stack = np.zeros(self.compiled.longest + 1, bool)
        self._arguments = None

    def _advance(self, actions: np.ndarray, new: np.ndarray) -> None:
        if self._arguments is None:  # the tables as the loop takes them; rebuilt when an episode is compiled or the state restored
            tables, compiled = self.tables, self.compiled
            catalogue = (tables.action_kind, tables.action_argument, tables.door_slot, tables.by_name, tables.at, tables.beside,
                         tables.door, tables.nothing, tables.see, tables.and_, tables.thing, tables.holding, tables.failure, tables.bank,
                         tables.phrase_start, tables.phrase_length, tables.masked_rows, tables.pick_row, tables.place_row, tables.open_row,
                         tables.close_row)
            state = tuple(self._state[key] for key in STATE_KEYS)
            out = (*(self._out[key] for key in OBSERVATION_KEYS), self._masks)
            self._arguments = (self.harder, self.domain.budget, catalogue, tuple(compiled.arrays().values()), state, out, self._rewards,
                               self._terminated, self._truncated, self._success, self._failure, self._disturbed, self._stack)
        advance(actions, new, *self._arguments)

    def _results(self) -> tuple[np.ndarray, ...]:
        """What a step reports beside infos; `_disturbed` is not among them: the loop carries it over an episode's steps."""
        return self._rewards, self._terminated, self._truncated, self._success, self._failure

    def observations(self) -> dict[str, np.ndarray]:
        """The copies' observations as the last reset() or step() returned them."""
        return {key: value.copy() for key, value in self._out.items()} if self.copy else dict(self._out)

    def _infos(self, stepped: np.ndarray) -> dict[str, Any]:
        values = {"success": self._success, "invalid": self._failure >= 0, "failure": self._failure, "steps": self._state["steps"],
                  "subgoals_reached": self._state["progress"], "disturbed": self._disturbed}
        infos: dict[str, Any] = {}
        for key in INFO_KEYS:
            infos[key], infos[f"_{key}"] = values[key].copy(), stepped.copy()
        return infos

    # -- the single env, for a skill table the loop does not know ---------------------------------------------------------------

    def _step_reference(self, actions: np.ndarray, new: np.ndarray) -> None:
        if not hasattr(self, "_reference_disturbed"):
            self._reference_disturbed: list[tuple[str, ...]] = [() for _ in self.reference]
        for i, env in enumerate(self.reference):
            if new[i] == KEEP:
                continue
            if new[i] != STEP:
                observation, _ = env.reset()
                self._rewards[i], self._terminated[i], self._truncated[i], self._success[i], self._failure[i] = 0.0, False, False, False, -1
                self._reference_disturbed[i] = ()
            else:
                observation, reward, terminated, truncated, info = env.step(int(actions[i]))
                self._rewards[i], self._terminated[i], self._truncated[i] = reward, terminated, truncated
                self._success[i], self._failure[i] = info["success"], -1 if info["failure"] is None else FAILURES.index(info["failure"])
                self._state["steps"][i], self._state["progress"][i] = info["steps"], info["subgoals_reached"]
                self._reference_disturbed[i] = info["disturbed"]
            self._disturbed[i] = len(self._reference_disturbed[i])
            self._write_reference(i, observation, env)

    def _write_reference(self, i: int, observation: dict[str, Any], env: TokenObservation) -> None:
        for key, value in observation.items():
            self._out[key][i] = value
        mask = env.action_masks()
        self._masks[i] = True
        self._masks[i, : len(mask)] = mask
