"""The memory holds what the agent saw where and what it did, nothing of places it has not stood at, batched or not."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import torch

from langbench.env.actions import SkillKind, build_actions
from langbench.env.wrappers import ObservationEncoder, Vocabulary
from langbench.learn import bc
from langbench.learn.memory import EpisodeMemory
from langbench.learn.replay import replayed_steps
from langbench.world import load_catalogue


def test_the_memory_of_replayed_plans_holds_what_was_seen_picked_and_placed_where(learn_root: Path, replay_cache: Path) -> None:
    catalogue = load_catalogue()
    kinds = [action.kind for action in build_actions(catalogue)]
    data = bc.episode_tensors(replayed_steps(learn_root / "train", 40, replay_cache), ObservationEncoder(catalogue, Vocabulary(())))
    observations, starts, _, labels, valid = data.batch(torch.arange(40))
    memory = EpisodeMemory(catalogue)
    batched, alone = memory.initial(40), memory.initial(1)
    checked = placed_checked = 0
    for t in range(starts.shape[1]):
        now = {key: value[:, t] for key, value in observations.items()}
        batched = memory.update(batched, now, starts[:, t])
        alone = memory.update(alone, {key: value[7:8] for key, value in now.items()}, starts[7:8, t])
        for key in alone:  # one env's memory is its row of the batch's
            assert torch.equal(alone[key][0], batched[key][7]), key
        for row in range(40):
            if not valid[row, t]:
                continue
            path = observations["location"][row, : t + 1].tolist()
            for place in range(memory.places):
                if place and place in path:
                    last = max(i for i, here in enumerate(path) if here == place)
                    assert torch.equal(batched["seen"][row, place], observations["visible"][row, last].float())
                else:  # never stood there: nothing known of it
                    assert not batched["seen"][row, place].any() and not batched["placed"][row, place].any()
            done = [kinds[int(label)] for label in labels[row, :t]]  # a stored plan's skills all succeed
            assert batched["picked"][row].sum() == done.count(SkillKind.PICK)
            assert batched["placed"][row].sum() == done.count(SkillKind.PLACE)
            placed_checked += done.count(SkillKind.PLACE) > 0
            checked += 1
    assert checked > 100 and placed_checked > 20


def test_the_whole_sequence_memory_is_the_step_by_step_one_across_episode_starts_and_a_carried_state(learn_root: Path,
                                                                                                    replay_cache: Path) -> None:
    catalogue = load_catalogue()
    steps = replayed_steps(learn_root / "train", 120, replay_cache)  # plans and detours, closed containers opened among them
    data = bc.episode_tensors(steps, ObservationEncoder(catalogue, Vocabulary(())))
    width = 24  # rows of 24 consecutive steps: episodes start anywhere in a row, and rows begin mid-episode
    count = len(steps) // width
    rows = torch.arange(count * width).view(count, width)
    observations = {key: value[rows] for key, value in data.view.items()}
    starts = torch.from_numpy(np.diff(steps.episode[: count * width], prepend=-1) != 0).view(count, width)
    memory = EpisodeMemory(catalogue)
    stepped = memory.initial(count)
    history, _ = memory.sequence(memory.initial(count), observations, starts)
    head, carried = memory.sequence(memory.initial(count), {k: v[:, :10] for k, v in observations.items()}, starts[:, :10])
    tail, last = memory.sequence(carried, {k: v[:, 10:] for k, v in observations.items()}, starts[:, 10:])
    for t in range(width):
        stepped = memory.update(stepped, {key: value[:, t] for key, value in observations.items()}, starts[:, t])  # acting's path
        for key, value in history.items():
            assert torch.equal(value[:, t], stepped[key]), (key, t)
            assert torch.equal((head if t < 10 else tail)[key][:, t if t < 10 else t - 10], stepped[key]), (key, t)
    assert all(torch.equal(last[key], stepped[key]) for key in stepped)
    assert starts[:, 1:].any() and (~starts[:, 0]).any()
    assert history["opened_by_me"].any() and history["placed"].any() and history["picked"].any()
