"""The batched env is the single env: TokenObservation(LanguageRearrangementEnv) copies stepped alongside it, step by step.

Every observation array, mask, reward, end flag, `success`, `disturbed`, failure and fact set is
compared, for random (masked and unmasked), oracle and hypothesis-drawn action sequences, in both
variants, over episodes whose goals use every form the splits use, and over a skill table with a
skill the batched loop does not know.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import numpy as np
import pytest
from gymnasium.vector import AutoresetMode
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from langbench.domain import DOMAIN, Domain
from langbench.env import LanguageRearrangementEnv
from langbench.env.dataset import EpisodeStore
from langbench.env.vector import LanguageRearrangementVectorEnv
from langbench.env.vector_tables import FAILURES
from langbench.env.wrappers import TokenObservation
from langbench.episodes import Episode
from langbench.episodes.splits import load_splits
from langbench.episodes.symbolic import episode_goal
from langbench.errors import LangbenchError
from langbench.logic.expr import And, Exists, ForAll, Not, Or
from langbench.pipeline.generate import GenerateSettings, generate_split


@pytest.fixture(scope="module")
def forms_episodes(tmp_path_factory: pytest.TempPathFactory, env_episodes: list[Episode], all_x_root: Path) -> list[Episode]:
    """Train episodes (exists, conjunction, negation), "all the X" (forall) and conditional instructions (or of ands)."""
    root = tmp_path_factory.mktemp("forms")
    generate_split(GenerateSettings(load_splits()["conditional_instructions"], episodes=6, seed=3, workers=1, shard_size=6),
                   root / "conditional_instructions")
    generate_split(GenerateSettings(load_splits()["train"], episodes=16, seed=2, workers=1, shard_size=16), root / "train")
    return [*EpisodeStore([root / "train"]), *env_episodes, *EpisodeStore([all_x_root / "multiple_objects"]),
            *EpisodeStore([root / "conditional_instructions"])]


def _forms(expr: object, found: set[type]) -> set[type]:
    found.add(type(expr))
    for child in getattr(expr, "children", ()) or [getattr(expr, name) for name in ("child", "body") if hasattr(expr, name)]:
        _forms(child, found)
    return found


def test_the_episodes_use_every_goal_form(forms_episodes: list[Episode]) -> None:
    forms: set[type] = set()
    for episode in forms_episodes:
        _forms(episode_goal(episode), forms)
    assert {And, Or, Not, Exists, ForAll} <= forms


class Lockstep:
    """A batched env and one single env per copy, reset alike and stepped alike; every step compared."""

    def __init__(self, episodes: Sequence[Episode], copies: int, harder: bool, seed: int, domain: Domain = DOMAIN,
                 mode: AutoresetMode = AutoresetMode.NEXT_STEP) -> None:
        self.batch = LanguageRearrangementVectorEnv(episodes, copies, harder=harder, domain=domain, autoreset_mode=mode)
        self.singles = [TokenObservation(LanguageRearrangementEnv(episodes, harder=harder, domain=domain), self.batch.vocabulary)
                        for _ in range(copies)]
        self.mode = mode
        self.observations, _ = self.batch.reset(seed=seed)
        self.expected = [single.reset(seed=seed + i)[0] for i, single in enumerate(self.singles)]
        self.pending = [False] * copies
        self.steps = self.successes = self.invalid = 0
        self.compare()

    def compare(self) -> None:
        masks = self.batch.action_masks()
        for i, single in enumerate(self.singles):
            for key, value in self.expected[i].items():
                assert np.array_equal(self.observations[key][i], np.asarray(value)), (key, i, self.observations[key][i], value)
                assert self.observations[key].dtype == self.batch.single_observation_space[key].dtype
            single_mask = single.action_masks()
            assert np.array_equal(masks[i, : len(single_mask)], single_mask) and masks[i, len(single_mask):].all()
            if not self.pending[i]:
                assert self.batch.facts(i) == single.unwrapped.facts()

    def step(self, actions: np.ndarray) -> None:
        observations, rewards, terminated, truncated, infos = self.batch.step(actions)
        self.infos = infos
        for i, single in enumerate(self.singles):
            if self.pending[i]:
                self.expected[i], _ = single.reset()
                self.pending[i] = False
                assert not infos["_success"][i] and rewards[i] == 0.0
                continue
            expected, reward, ended, cut, info = single.step(int(actions[i]))
            assert (rewards[i], terminated[i], truncated[i]) == (reward, ended, cut)
            assert infos["success"][i] == info["success"] and infos["invalid"][i] == info["invalid"]
            assert infos["failure"][i] == (-1 if info["failure"] is None else FAILURES.index(info["failure"]))
            assert (infos["steps"][i], infos["subgoals_reached"][i]) == (info["steps"], info["subgoals_reached"])
            assert infos["disturbed"][i] == len(info["disturbed"])
            if self.mode is AutoresetMode.NEXT_STEP or not (ended or cut):  # after a same-step reset the copy holds its next episode
                assert self.batch.disturbed_objects(i) == info["disturbed"]
            self.steps, self.successes, self.invalid = self.steps + 1, self.successes + info["success"], self.invalid + info["invalid"]
            if ended or cut:
                if self.mode is AutoresetMode.SAME_STEP:
                    row = list(infos["final_rows"]).index(i)
                    for key, value in expected.items():
                        assert np.array_equal(infos["final_obs"][key][row], np.asarray(value))
                    expected, _ = single.reset()
                else:
                    self.pending[i] = True
            self.expected[i] = expected
        self.observations = observations
        self.compare()


def _random_actions(lockstep: Lockstep, rng: np.random.Generator, masked: float) -> np.ndarray:
    masks = lockstep.batch.action_masks()
    return np.array([rng.choice(np.flatnonzero(mask)) if rng.random() < masked else rng.integers(len(mask)) for mask in masks])


@pytest.mark.parametrize("harder", [False, True])
def test_random_actions_give_the_single_envs_steps(forms_episodes: list[Episode], harder: bool) -> None:
    lockstep = Lockstep(forms_episodes, 6, harder, seed=4)
    rng = np.random.default_rng(5)
    for _ in range(150):
        lockstep.step(_random_actions(lockstep, rng, masked=0.7))
    assert lockstep.invalid > 20  # unmasked actions reached the failure lines


@pytest.mark.parametrize("harder", [False, True])
def test_the_oracle_plans_succeed_alike(forms_episodes: list[Episode], harder: bool) -> None:
    """Each copy plays its episode's stored plan (then STOP): every episode succeeds, in the batch as in the single env."""
    copies = 5
    lockstep = Lockstep(forms_episodes, copies, harder, seed=9)
    position = [0] * copies
    finished = 0
    names = {name: i for i, name in enumerate(lockstep.batch.actions[i].name for i in range(len(lockstep.batch.actions)))}
    for _ in range(120):
        episode = lockstep.batch.episode_index
        plans = [forms_episodes[e].plan for e in episode]
        ended = [p >= len(plan) for p, plan in zip(position, plans)]
        actions = np.array([names["STOP"] if done else names[plan[p]] for p, plan, done in zip(position, plans, ended)])
        pending = list(lockstep.pending)
        lockstep.step(actions)
        for i in range(copies):
            position[i] = 0 if pending[i] else position[i] + 1
            if not pending[i] and lockstep.pending[i]:
                finished += 1
    assert finished >= 15 and lockstep.successes == finished


def test_one_copy_is_the_single_env(forms_episodes: list[Episode]) -> None:
    lockstep = Lockstep(forms_episodes, 1, False, seed=0)
    rng = np.random.default_rng(1)
    for _ in range(80):
        lockstep.step(_random_actions(lockstep, rng, masked=0.5))


def test_same_step_autoreset_reports_the_last_observation(forms_episodes: list[Episode]) -> None:
    lockstep = Lockstep(forms_episodes, 4, True, seed=2, mode=AutoresetMode.SAME_STEP)
    rng = np.random.default_rng(3)
    for _ in range(80):
        lockstep.step(_random_actions(lockstep, rng, masked=0.6))


def test_autoreset_draws_the_next_episode_as_reset_does(forms_episodes: list[Episode]) -> None:
    """Copy i's episodes are the draws of a generator seeded seed + i, as the single env's reset() draws them."""
    batch = LanguageRearrangementVectorEnv(forms_episodes, 3)
    batch.reset(seed=12)
    stop = np.full(3, len(batch.actions) - 1)
    drawn = [list(batch.episode_index)]
    for _ in range(4):
        batch.step(stop)  # STOP ends every episode
        batch.step(stop)  # the next step starts the next one
        drawn.append(list(batch.episode_index))
    for i in range(3):
        single = LanguageRearrangementEnv(forms_episodes)
        single.reset(seed=12 + i)
        expected = [int(single.np_random.integers(len(forms_episodes))) for _ in range(4)]
        generator = np.random.default_rng(np.random.SeedSequence(12 + i))
        first = int(generator.integers(len(forms_episodes)))
        assert [row[i] for row in drawn] == [first, *expected]


def test_an_action_outside_the_mask_gives_the_single_envs_failure_line(forms_episodes: list[Episode]) -> None:
    lockstep = Lockstep(forms_episodes, 2, False, seed=6)
    masks = lockstep.batch.action_masks()
    refused = np.array([int(np.flatnonzero(~mask)[0]) for mask in masks])  # at the start pose: a pick
    lockstep.step(refused)  # the lockstep compares every feedback token with the single env's
    assert lockstep.infos["invalid"].all() and (lockstep.infos["failure"] >= 0).all()
    feedback = lockstep.observations["feedback"]
    failed = lockstep.batch.vocabulary.index["failed"]
    assert all(failed in row for row in feedback)


@settings(max_examples=8, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture, HealthCheck.too_slow])
@given(seed=st.integers(0, 2**31), harder=st.booleans(), copies=st.integers(1, 4),
       actions=st.lists(st.lists(st.integers(0, 61), min_size=4, max_size=4), min_size=1, max_size=40))
def test_hypothesis_action_sequences_give_the_single_envs_steps(forms_episodes: list[Episode], seed: int, harder: bool, copies: int,
                                                                actions: list[list[int]]) -> None:
    lockstep = Lockstep(forms_episodes, copies, harder, seed)
    for row in actions:
        lockstep.step(np.array(row[:copies]))


def test_a_skill_table_with_a_new_skill_steps_the_single_env(forms_episodes: list[Episode]) -> None:
    from tests.domain.test_new_skill import WITH_WIPE

    lockstep = Lockstep(forms_episodes[:6], 2, False, seed=1, domain=WITH_WIPE)
    assert lockstep.batch.reference and lockstep.batch.single_action_space.n == len(LanguageRearrangementEnv(forms_episodes, domain=WITH_WIPE).actions)
    rng = np.random.default_rng(2)
    for _ in range(40):
        lockstep.step(rng.integers(lockstep.batch.single_action_space.n, size=2))
    assert lockstep.invalid > 0


def test_a_saved_state_continues_as_the_run_would(forms_episodes: list[Episode]) -> None:
    rng = np.random.default_rng(8)
    batch = LanguageRearrangementVectorEnv(forms_episodes, 4)
    batch.reset(seed=3)
    for _ in range(10):
        batch.step(rng.integers(62, size=4))
    saved = batch.get_state()
    actions = rng.integers(62, size=(30, 4))
    runs = []
    for env in (batch, LanguageRearrangementVectorEnv(forms_episodes, 4)):
        if env is not batch:
            env.set_state(saved)
        runs.append([env.step(row) for row in actions])
    for (o1, r1, t1, u1, i1), (o2, r2, t2, u2, i2) in zip(*runs):
        assert all(np.array_equal(o1[key], o2[key]) for key in o1) and np.array_equal(r1, r2) and np.array_equal(t1, t2) and np.array_equal(u1, u2)
        assert all(np.array_equal(i1[key], i2[key]) for key in i1)  # disturbed too, which the loop carries from step to step
    with pytest.raises(LangbenchError, match="holds 4 copies"):
        LanguageRearrangementVectorEnv(forms_episodes, 3).set_state(saved)
    with pytest.raises(LangbenchError, match="call reset"):
        LanguageRearrangementVectorEnv(forms_episodes, 4).get_state()


def test_episode_draws_are_the_one_by_one_draws_and_save_the_one_by_one_state() -> None:
    """Drawn DRAWN at a time, yet the values and the saved generator states of draws made one by one (the single env's reset)."""
    from gymnasium.utils import seeding

    from langbench.env.vector import DRAWN, EpisodeDraws

    draws = EpisodeDraws([seeding.np_random(s)[0] for s in (4, 5, 6)], 1000)
    one_by_one = [seeding.np_random(s)[0] for s in (4, 5, 6)]
    rng, draws_made = np.random.default_rng(0), [0, 0, 0]
    for round_ in range(3 * DRAWN):
        copies = np.flatnonzero(rng.random(3) < 0.7)
        for c in copies:
            draws_made[c] += 1
        assert draws.take(copies).tolist() == [int(one_by_one[c].integers(1000)) for c in copies]
        if round_ % 37 == 0 or round_ == 3 * DRAWN - 1:
            assert draws.states() == [g.bit_generator.state for g in one_by_one]
            resumed = EpisodeDraws.restore(draws.states(), 1000)
            assert resumed.take(np.arange(3)).tolist() == draws.take(np.arange(3)).tolist()
            for generator in one_by_one:
                generator.integers(1000)
    assert min(draws_made) > DRAWN  # every copy refilled its values at least once


@pytest.mark.parametrize("copies", [0, -1, 2.5, True])
def test_a_bad_number_of_copies_is_refused(env_episodes: list[Episode], copies: object) -> None:
    with pytest.raises(LangbenchError, match="num_envs must be a whole number of at least 1"):
        LanguageRearrangementVectorEnv(env_episodes, copies)  # type: ignore[arg-type]


def test_data_without_episodes_is_refused(tmp_path: Path) -> None:
    with pytest.raises(LangbenchError):
        LanguageRearrangementVectorEnv(tmp_path, 2)
    with pytest.raises(LangbenchError, match="no episodes"):
        LanguageRearrangementVectorEnv([], 2)


@pytest.mark.parametrize("actions", [np.zeros(3, np.int64), np.zeros((2, 1), np.int64), np.zeros(2, np.float64), np.array([0, 99]),
                                     np.array([True, False]), [0, -1]])
def test_actions_of_the_wrong_shape_dtype_or_range_are_refused(env_episodes: list[Episode], actions: object) -> None:
    batch = LanguageRearrangementVectorEnv(env_episodes, 2)
    batch.reset(seed=0)
    with pytest.raises(LangbenchError, match="actions must"):
        batch.step(actions)


def test_step_before_reset_and_any_call_after_close_are_refused(env_episodes: list[Episode]) -> None:
    batch = LanguageRearrangementVectorEnv(env_episodes, 2)
    with pytest.raises(LangbenchError, match="call reset"):
        batch.step(np.zeros(2, np.int64))
    with pytest.raises(LangbenchError, match="call reset"):
        batch.action_masks()
    batch.reset(seed=0)
    batch.close()
    with pytest.raises(LangbenchError, match="after close"):
        batch.step(np.zeros(2, np.int64))
