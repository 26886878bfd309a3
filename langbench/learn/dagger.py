"""DAgger: the learner acts, the planner labels every state it reaches with the optimal next skill, the data grows.

Round 0 is behaviour cloning on the stored plans. Each later round plays the current policy (sampling
its skills) on random train episodes until `--steps` states are labelled by PlannerExpert from the
state the learner actually reached, adds them to the aggregate and trains on all of it again
(BabyAI's and ALFWorld's expert in the loop, with the learner's share at 1 after round 0). Each
rollout is kept as one episode of its own (numbered from `first`), so the episode policy is trained
along the learner's own trajectories with the state it carried there.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence

import numpy as np

from langbench.env.env import LanguageRearrangementEnv
from langbench.env.wrappers import ObservationEncoder
from langbench.episodes import Episode
from langbench.learn.agent import Actor, Policy
from langbench.learn.expert import PlannerExpert
from langbench.learn.replay import VIEW_KEYS, StepRecorder, Steps
from langbench.world import Catalogue


def learner_rollouts(policy: Policy, encoder: ObservationEncoder, episodes: Sequence[Episode], catalogue: Catalogue, wanted: int,
                     first: int, rng: np.random.Generator, on_step: Callable[[int], None] | None = None) -> tuple[Steps, float]:
    """`wanted` states the learner visits, each labelled with the expert's skill; and the learner's success rate."""
    env = LanguageRearrangementEnv(episodes, privileged=True, catalogue=catalogue)
    expert = PlannerExpert(env)
    index = {name: i for i, name in enumerate(env.action_names)}
    recorder = StepRecorder()
    labelled = played = succeeded = 0
    policy.train(False)
    actor = Actor(policy)
    while labelled < wanted:
        observation, _ = env.reset(options={"episode_index": int(rng.integers(len(episodes)))})
        encoder.reset()
        actor.reset()
        played += 1
        for _ in range(env.domain.budget):
            skill = expert.next_skill()
            if skill is None:
                break
            arrays, mask = encoder.encode(observation), encoder.action_mask(observation)
            recorder.add(first + played - 1, observation, {key: arrays[key] for key in VIEW_KEYS}, mask, index[skill])
            labelled += 1
            if on_step:
                on_step(1)
            action = actor.choose(arrays, mask, greedy=False, rng=rng)
            observation, _, terminated, truncated, info = env.step(action)
            encoder.record(action)
            if terminated or truncated:
                succeeded += bool(info["success"])
                break
    env.close()
    return recorder.steps(encoder), succeeded / played
