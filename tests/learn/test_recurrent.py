"""The episode policy: its GRU state carries what it saw, resets with each episode, and acting matches training."""

from __future__ import annotations

import numpy as np
import pytest
import torch

from langbench.env.wrappers import ObservationEncoder, Vocabulary
from langbench.learn import bc
from langbench.learn.policy import PolicySpec
from langbench.learn.recurrent import EpisodePolicy
from langbench.learn.replay import VIEW_KEYS, Steps
from langbench.learn.schedule import Hyperparameters
from langbench.world import load_catalogue

CATALOGUE = load_catalogue()
ENCODER = ObservationEncoder(CATALOGUE, Vocabulary(("find", "it")))
SMALL = dict(embed=8, hidden=8, core=32, head=32, dropout=0.0, learning_rate=1e-2)


def remembering_task(episodes: int, rng: np.random.Generator) -> Steps:
    """Three receptacles an episode: an object of one of four categories is in view at the first only; the label at the
    third is the skill numbered by that category, so only a policy that remembers two receptacles back gets it right."""
    space, rows = ENCODER.space, 3 * episodes
    view = {key: np.zeros((rows, *space[key].shape), space[key].dtype if space[key].shape else np.int16) for key in VIEW_KEYS}
    view["opened"][:] = 2  # doors unknown
    view["last_action"][:] = len(ENCODER.actions)
    label = np.zeros(rows, np.int16)
    for episode in range(episodes):
        category, first = int(rng.integers(4)), 3 * episode
        view["location"][first : first + 3] = (1, 2, 3)
        view["visible"][first, category] = 1
        view["last_action"][first + 1 : first + 3] = (4, 5)
        label[first : first + 3] = (4, 5, category)
    return Steps(np.repeat(np.arange(episodes, dtype=np.int32), 3), np.zeros(rows, np.int32), np.ones(rows, np.int32), view,
                 np.ones((rows, len(ENCODER.actions)), bool), label, ["find it", ""])


def third_step_accuracy(spec: PolicySpec) -> float:
    torch.manual_seed(0)
    policy = EpisodePolicy(spec, ENCODER.space, len(ENCODER.actions), CATALOGUE)
    data = bc.episode_tensors(remembering_task(96, np.random.default_rng(0)), ENCODER)
    hyper = Hyperparameters(batch_episodes=8)
    for epoch in range(80):  # a GRU sits on the plateau of guessing for a while before it learns to remember
        bc.train_epoch(policy, data, torch.arange(96), hyper, 0, epoch)
    test = bc.episode_tensors(remembering_task(64, np.random.default_rng(1)), ENCODER)
    observations, starts, masks, labels, _ = test.batch(torch.arange(64))
    with torch.no_grad():
        logits, _, _ = policy.sequence(observations, policy.initial_state(64), starts, masks)
    return float((logits[:, 2].argmax(1) == labels[:, 2]).float().mean())


def test_the_gru_state_carries_what_was_seen_two_receptacles_earlier() -> None:
    assert third_step_accuracy(PolicySpec(architecture="recurrent", memory=False, **SMALL)) == 1.0
    assert third_step_accuracy(PolicySpec(architecture="feedforward", memory=False, **SMALL)) < 0.5  # nothing to remember with
    assert third_step_accuracy(PolicySpec(architecture="feedforward", memory=True, **SMALL)) == 1.0  # the memory of what was seen where


@pytest.mark.parametrize("memory", [True, False])
def test_one_step_at_a_time_gives_the_training_sequence_and_an_episode_start_forgets_the_past(memory: bool) -> None:
    torch.manual_seed(1)
    policy = EpisodePolicy(PolicySpec(architecture="recurrent", memory=memory, **SMALL), ENCODER.space, len(ENCODER.actions), CATALOGUE)
    policy.eval()
    data = bc.episode_tensors(remembering_task(2, np.random.default_rng(3)), ENCODER)
    observations, starts, masks, _, _ = data.batch(torch.arange(2))
    with torch.no_grad():
        whole, _, _ = policy.sequence(observations, policy.initial_state(2), starts, masks)
        state, stepped = policy.initial_state(1), []
        for row in range(2):  # the two episodes one after the other through one state
            for t in range(3):
                logits, _, state = policy.step({k: v[row : row + 1, t] for k, v in observations.items()}, state, starts[row : row + 1, t],
                                               masks[row : row + 1, t])
                stepped.append(logits[0])
        carried, _, _ = policy.step({k: v[1:2, 0] for k, v in observations.items()}, state, torch.tensor([False]), masks[1:2, 0])
    torch.testing.assert_close(torch.stack(stepped), whole.flatten(0, 1))  # episode 2 as if alone: the start reset the state
    assert not torch.allclose(carried[0], whole[1, 0])  # without the start flag, what came before changes the step
