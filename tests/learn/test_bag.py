"""The bag-of-n-grams instruction encoder (the default) and the detoured replays BC trains on besides the plans."""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import torch
from click.testing import CliRunner, Result

from langbench.cli import cli
from langbench.env.wrappers import ObservationEncoder, Vocabulary, words
from langbench.learn import bc, checkpoint
from langbench.learn.agent import load_policy
from langbench.learn.encoders import HashedNgrams
from langbench.learn.replay import replayed_steps
from langbench.learn.train import Algo, TrainSettings, train
from langbench.world import load_catalogue
from tests.one_line import assert_one_line_error

TEXT = "Bring an apple from the sink to my sofa, please."


def run(*args: object) -> Result:
    return CliRunner().invoke(cli, [str(a) for a in args], catch_exceptions=False)


def test_hashed_ngrams_are_the_words_and_word_pairs_with_the_same_ids_in_any_process() -> None:
    ids = HashedNgrams().encode(TEXT, 64)
    count = 2 * len(words(TEXT)) - 1
    assert (ids[:count] > 0).all() and (ids[count:] == 0).all()
    assert len(set(ids[:count].tolist())) == count  # ten words and nine pairs, no two alike here
    assert (HashedNgrams().encode(TEXT, 5) == ids[:5]).all()  # too long: the end is lost, not the pairs
    assert HashedNgrams().encode("zorbly", 4)[0] != HashedNgrams().encode("quaxle", 4)[0]  # unseen words keep their own ids
    code = f"from langbench.learn.encoders import HashedNgrams; print(HashedNgrams().encode({TEXT!r}, 64).tolist())"
    other = subprocess.run([sys.executable, "-c", code], env={**os.environ, "PYTHONHASHSEED": "12345"}, capture_output=True, text=True,
                           check=True)
    assert json.loads(other.stdout) == ids.tolist()  # crc32, not Python's salted hash()


def test_a_word_train_never_used_adds_nothing_to_the_instruction(bc_run: Path) -> None:
    loaded = load_policy(bc_run)
    config = json.loads((bc_run / "config.json").read_text())
    assert config["policy"]["text_encoder"] == "bag" and config["training"]["detours"] is True
    tokens, text = loaded.encoder.instruction_tokens, loaded.policy.text
    with torch.no_grad():
        plain, padded, other = (text(torch.as_tensor(tokens.encode(t, 64))[None]) for t in
                                ("Bring the apple to the sofa.", "Bring the apple to the sofa zorbly.", "Bring the apple to the chair."))
    assert torch.equal(plain, padded)  # "zorbly" and "sofa zorbly" were never trained: their embeddings are still zero
    assert not torch.equal(plain, other) and plain.abs().sum() > 0


def test_detours_visit_other_surfaces_first_and_teach_the_plans_next_skill(learn_root: Path, replay_cache: Path) -> None:
    plain = replayed_steps(learn_root / "train", 20, replay_cache)
    both = replayed_steps(learn_root / "train", 20, replay_cache, detours=True)
    assert set(np.unique(both.episode)) == set(range(40))
    first = both.rows(both.episode < 20)
    assert (first.label == plain.label).all() and (first.view["location"] == plain.view["location"]).all()
    detoured = both.rows(both.episode >= 20)
    names = [action.name for action in ObservationEncoder(load_catalogue(), Vocabulary(())).actions]
    ends = np.r_[np.flatnonzero(np.diff(detoured.episode) != 0), len(detoured) - 1]
    taken = np.r_[detoured.view["last_action"][1:], -1]  # the skill each step took is the next step's last_action
    taken[ends] = detoured.label[ends]  # an episode's last step is the plan's
    away = taken != detoured.label
    assert 20 <= away.sum() <= 6 * len(plain), away.sum()  # one to three detours (a closed container's two skills) before each
    assert (detoured.label[~away] == plain.label).all()  # besides the detours, the plan's own steps in order
    opened = 0
    for row in np.flatnonzero(away):
        assert names[detoured.label[row]].startswith("nav(") and detoured.view["holding"][row] == 0
        if names[taken[row]].startswith("open("):  # looking into a closed container it stands at
            opened += 1
            assert names[taken[row]][5:] == names[taken[row - 1]][4:] and detoured.view["location"][row + 1] == detoured.view["location"][row]
        else:
            assert names[taken[row]].startswith("nav(") and detoured.view["location"][row + 1] != detoured.view["location"][row]
    assert opened > 0
    assert not (detoured.mask[np.arange(len(detoured)), detoured.label] == 0).any()  # what it is taught is never masked


def test_detours_leave_alone_what_the_plan_and_the_goal_act_on(learn_root: Path) -> None:
    from langbench.env.actions import build_actions
    from langbench.episodes.reader import read_episodes
    from langbench.learn.replay import detour_targets, detoured

    catalogue = load_catalogue()
    actions = {action.name: action for action in build_actions(catalogue)}
    for path in sorted((learn_root / "train").glob("*.jsonl.gz")):
        for episode in read_episodes(path):
            looks = detour_targets(episode, actions, catalogue)
            touched = {actions[skill].argument for skill in episode.plan}
            assert not touched & set(looks) and not any(name in episode.goal_pddl for name in looks)
            shut = {r.name for r in episode.receptacles if catalogue.receptacles[r.name].opens and not r.opened}
            assert {name for name, closed in looks.items() if closed} == shut & set(looks)
            taken = [skill for skill, taught in detoured(episode.plan, episode.episode_id, actions, looks) if skill != taught]
            assert all(actions[skill].argument in looks for skill in taken)


def test_the_scratch_encoder_still_trains_and_a_run_of_the_layout_before_is_refused_in_one_line(
        learn_root: Path, replay_cache: Path, bc_run: Path, tmp_path: Path) -> None:
    out = tmp_path / "scratch"
    train(TrainSettings(Algo.BC, learn_root, out, seed=0, episodes=40, epochs=1, text_encoder="scratch", cache=replay_cache))
    assert load_policy(out).run.config.policy.text_encoder == "scratch"
    old = tmp_path / "old"
    shutil.copytree(bc_run, old)
    state = checkpoint.read(old / "checkpoint.safetensors")
    state["policy"] = {key: value for key, value in state["policy"].items() if not key.startswith("instruction_to_skills")}
    checkpoint.write(old / "checkpoint.safetensors", state)
    assert_one_line_error(run("evaluate", "--agent", "learned", "--checkpoint", old, "--data", learn_root, "--max-episodes", 1),
                          "does not fit the policy", "instruction_to_skills")


def test_the_stopping_rule_is_judged_on_held_out_plans_whose_detoured_copies_are_not_trained_on() -> None:
    trained, judged = bc.split_held_out(100, 200, 20)
    assert judged.tolist() == [19, 39, 59, 79, 99]
    assert set(trained.tolist()) == set(range(200)) - {19, 39, 59, 79, 99, 119, 139, 159, 179, 199}
    plain_trained, plain_judged = bc.split_held_out(100, 100, 20)
    assert plain_judged.tolist() == [19, 39, 59, 79, 99] and len(plain_trained) == 95
