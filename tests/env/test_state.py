"""The env's indexed fast path agrees with the skill table (domain.attempt_skill), step by step: one semantics."""

from __future__ import annotations

import numpy as np

from langbench.domain import Failure, attempt_skill, parse_skill
from langbench.env.actions import SkillKind, build_actions
from langbench.env.state import SkillState
from langbench.episodes import Episode
from langbench.episodes.symbolic import episode_symbols, initial_facts
from langbench.world import load_catalogue

STEPS = 400


def test_fast_path_matches_the_table_on_random_sequences(env_episodes: list[Episode]) -> None:
    catalogue = load_catalogue()
    actions = [a for a in build_actions(catalogue) if a.kind is not SkillKind.STOP]
    rng = np.random.default_rng(0)
    valid = 0
    for episode in env_episodes:
        symbols = episode_symbols(episode)
        facts = initial = initial_facts(episode)
        start = SkillState(facts, symbols)
        state = start.clone()
        present = {obj.category for obj in episode.objects}
        # Bias picks towards categories in the scene so that sequences go deep, not only fail.
        useful = [a for a in actions if a.kind is not SkillKind.PICK or a.argument in present]
        for _ in range(STEPS):
            pool = useful if rng.random() < 0.9 else actions
            action = pool[int(rng.integers(len(pool)))]
            expected = attempt_skill(facts, action.name, symbols)
            failure = state.apply(action.verb, action.argument)
            assert failure == (expected if isinstance(expected, Failure) else None), (episode.episode_id, action.name)
            if not isinstance(expected, Failure):
                facts = expected
                valid += 1
            assert frozenset(state.facts) == facts, (episode.episode_id, action.name)
        assert frozenset(start.facts) == initial and start.clone().contents == SkillState(initial, symbols).contents
    assert valid > STEPS * len(env_episodes) // 4, "the sequences should mostly exercise valid skills"


def test_pick_takes_the_smallest_id_like_the_table(env_episodes: list[Episode]) -> None:
    for episode in env_episodes:
        symbols = episode_symbols(episode)
        for receptacle in {obj.receptacle for obj in episode.objects}:
            for category in {obj.category for obj in episode.objects if obj.receptacle == receptacle}:
                facts = initial_facts(episode)
                state = SkillState(facts, symbols)
                for skill in (f"nav({receptacle})", f"open({receptacle})", f"pick({category})"):
                    expected = attempt_skill(facts, skill, symbols)
                    assert state.apply(*parse_skill(skill)) == (expected if isinstance(expected, Failure) else None)
                    facts = facts if isinstance(expected, Failure) else expected
                assert frozenset(state.facts) == facts
