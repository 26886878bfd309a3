"""The pointer features: where the instruction names each skill's argument, read from the bag encoder's hashed ids."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
import torch
from click.testing import CliRunner

from langbench.cli import cli
from langbench.errors import LangbenchError
from langbench.learn.agent import load_policy
from langbench.learn.encoders import HashedNgrams
from langbench.learn.mentions import ORDINALS, ArgumentMentions
from langbench.learn.policy import PolicySpec
from langbench.world import load_catalogue
from tests.one_line import assert_one_line_error

CATALOGUE = load_catalogue()


def features(*texts: str) -> tuple[ArgumentMentions, dict[str, torch.Tensor]]:
    """Each argument's features for each text, by argument name."""
    mentions = ArgumentMentions(CATALOGUE, 64, 8)
    ids = torch.as_tensor(np.stack([HashedNgrams().encode(text, 64) for text in texts]))
    with torch.no_grad():
        out = mentions(ids).view(len(texts), mentions.arguments, mentions.features)
    names = {a.argument: int(i) for a, i in zip(_actions(), mentions.argument_of) if int(i) < mentions.arguments}
    return mentions, {name: out[:, number] for name, number in names.items()}


def _actions():
    from langbench.env.actions import build_actions

    return build_actions(CATALOGUE)


def test_named_arguments_are_flagged_in_the_order_the_instruction_names_them() -> None:
    _, by_name = features("Onto the left counter with the pair of scissors from the brown table, please.")
    named = {name for name, row in by_name.items() if row[0, 0] == 1}
    assert named == {"left_counter", "scissors", "brown_table"}  # "right counter", "table" alone and "pair" name nothing
    order = sorted(named, key=lambda name: int(by_name[name][0, 1 : 1 + ORDINALS].argmax()))
    assert order == ["left_counter", "scissors", "brown_table"]
    assert all(row[0].abs().sum() == 0 for name, row in by_name.items() if name not in named)  # not named: no features at all


def test_plurals_and_multi_word_nouns_are_matched_by_their_head() -> None:
    _, by_name = features("Put both apples and the Rubik's cube in the TV stand's place.", "Carry the Lego brick to the right drawer.")
    assert by_name["apple"][0, 0] == 1 and by_name["rubiks_cube"][0, 0] == 1 and by_name["tv_stand"][0, 0] == 1
    assert by_name["lego"][1, 0] == 1 and by_name["right_drawer"][1, 0] == 1 and by_name["left_drawer"][1, 0] == 0


def test_the_words_around_a_mention_change_its_features_and_nothing_else_does() -> None:
    mentions, _ = features("x")
    for bag in (mentions.before, mentions.after):
        torch.nn.init.normal_(bag.weight)
    ids = torch.as_tensor(np.stack([HashedNgrams().encode(text, 64) for text in
                           ("Bring the apple from the sink.", "Bring the apple onto the sink.", "Take the apple from the sink.")]))
    with torch.no_grad():
        out = mentions(ids).view(3, mentions.arguments, mentions.features)
    sink = int(mentions.argument_of[[a.name for a in _actions()].index("nav(sink)")])
    assert not torch.equal(out[0, sink], out[1, sink])  # "from the" against "onto the" before the sink
    assert torch.equal(out[0, sink], out[2, sink])  # "Bring" against "Take" is more than three words from the sink


def test_mentions_need_the_bag_encoder(learn_root: Path, tmp_path: Path) -> None:
    with pytest.raises(LangbenchError, match="needs --text-encoder bag"):
        PolicySpec(mentions=True, text_encoder="scratch")
    result = CliRunner().invoke(cli, ["train", "--algo", "bc", "--data", str(learn_root), "--out", str(tmp_path / "run"),
                                      "--text-encoder", "scratch", "--mentions"], catch_exceptions=False)
    assert_one_line_error(result, "--mentions", "--text-encoder bag")
    assert not (tmp_path / "run").exists()


def test_a_trained_run_records_and_uses_its_mentions(bc_run: Path) -> None:
    config = json.loads((bc_run / "config.json").read_text())
    assert config["policy"]["mentions"] is True  # the default with the bag encoder
    policy = load_policy(bc_run).policy
    assert policy.mentions is not None and policy.mentions.before.weight.abs().sum() > 0  # trained away from zero


def pick_logits(run: Path, named: str, other: str) -> tuple[float, float]:
    """The trained policy's logits for pick(named) and pick(other), both in view, told "Pick up the <named>."."""
    loaded = load_policy(run)
    encoder, policy = loaded.encoder, loaded.policy
    categories = list(CATALOGUE.categories)
    visible = np.zeros(len(categories), np.uint8)
    visible[[categories.index(named), categories.index(other)]] = 1
    observation = {"instruction": f"Pick up the {CATALOGUE.noun(named)}.", "feedback": "", "holding": 0, "visible": visible,
                   "location": encoder.observer.receptacle_index["sink"], "opened": encoder.observer.doors_unknown.copy(), "left": 0, "right": 0}
    encoder.reset()
    arrays = {key: torch.as_tensor(np.asarray(value))[None] for key, value in encoder.encode(observation).items()}
    with torch.no_grad():
        logits, _, _ = policy.step(arrays, policy.initial_state(1), torch.tensor([True]), torch.as_tensor(encoder.action_mask(observation))[None])
    names = [action.name for action in encoder.actions]
    return float(logits[0, names.index(f"pick({named})")]), float(logits[0, names.index(f"pick({other})")])


def test_the_policy_picks_the_object_the_instruction_names_even_one_train_never_named(bc_run: Path) -> None:
    held_out = CATALOGUE.heldout_categories
    assert "mug" in held_out and "wrench" in held_out  # never a train episode's object (the splits' rule)
    for named, other in (("apple", "cup"), ("cup", "apple"), ("mug", "cup"), ("wrench", "apple")):
        chosen, passed = pick_logits(bc_run, named, other)
        assert chosen > passed + 5, (named, other, chosen, passed)
