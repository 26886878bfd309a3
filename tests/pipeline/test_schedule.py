"""The schedule: families get their mix's shares, sentences spread evenly (or stay distinct), New Scenes disjoint from train.

These tests read the schedule of the full 150,000-episode train split directly (which family and
sentence each slot gets), on a few thousand slots; test_mix.py checks generated episodes.
"""

from __future__ import annotations

from collections import Counter
from pathlib import Path

import numpy as np
import pytest
from click.testing import CliRunner
from hypothesis import given, strategies as st

from langbench.cli import cli
from langbench.episodes import read_shard
from langbench.errors import LangbenchError
from langbench.grounding.surface import realise
from langbench.pipeline.factory import SplitPlan, World
from langbench.pipeline.schedule import apportion, family_quotas
from langbench.episodes.splits import InstructionPolicy, load_splits

WORLD = World.load()
SPLITS = load_splits()
TRAIN = SplitPlan.resolve(SPLITS["train"], WORLD, seed=0)
FULL = TRAIN.schedule(150_000)
SLOTS = 3000


@given(st.lists(st.integers(0, 50), min_size=1, max_size=8), st.integers(0, 300))
def test_equal_quotas_are_fair_and_capped(capacities: list[int], total: int) -> None:
    quotas = family_quotas([1.0] * len(capacities), capacities, total)
    assert all(0 <= q <= c for q, c in zip(quotas, capacities))
    assert sum(quotas) == min(total, sum(capacities))
    unfilled = [q for q, c in zip(quotas, capacities) if q < c]
    assert not unfilled or max(unfilled) - min(unfilled) <= 1  # families with room left share equally


@given(st.lists(st.floats(0, 5), min_size=1, max_size=8).filter(lambda w: sum(w) > 0.1), st.integers(0, 10_000))
def test_uncapped_quotas_follow_the_weights_to_one_episode(weights: list[float], total: int) -> None:
    quotas = family_quotas(weights, [None] * len(weights), total)
    assert quotas == apportion(weights, total) and sum(quotas) == total
    assert all(abs(q - total * w / sum(weights)) < 1 for q, w in zip(quotas, weights))


def declared_family_shares(plan: SplitPlan) -> dict[str, float]:
    """What data/splits.yaml asks for, computed here from the YAML: type weight / families of that type."""
    mix = plan.spec.weights
    assert mix is not None
    members = Counter(t.type for t in plan.templates)
    scale = sum(mix.values())
    return {t.family: mix.get(t.type, 0.0) / scale / members[t.type] for t in plan.templates}


def test_train_default_is_the_papers_nine_types_alike() -> None:
    assert TRAIN.spec.instructions is InstructionPolicy.SPREAD
    assert FULL.declared_shares() == pytest.approx({kind: 1 / 9 for kind in FULL.declared_shares()})
    assert len(FULL.declared_shares()) == 9


def test_the_first_slots_of_the_full_train_split_hold_each_family_at_its_declared_share() -> None:
    shares = declared_family_shares(TRAIN)
    counts = Counter(TRAIN.templates[FULL.family_of(n)].family for n in range(SLOTS))
    for family, share in shares.items():
        assert abs(counts[family] / SLOTS - share) < 0.02, family
    quotas = dict(zip((t.family for t in TRAIN.templates), FULL.quotas))
    assert all(abs(quotas[f] - 150_000 * share) <= 1 for f, share in shares.items())  # the whole split: exact


def test_a_family_uses_every_sentence_before_any_repeats_and_repeats_evenly() -> None:
    uses: dict[int, Counter[tuple[int, tuple[tuple[str, str], ...]]]] = {}
    for n in range(SLOTS):
        family, phrasing, binding = FULL.choice(n)
        assert phrasing is not None and binding is not None
        uses.setdefault(family, Counter())[(phrasing, tuple(sorted(binding.items())))] += 1
    assert FULL.sentences is not None
    small = 0
    for family, counter in uses.items():
        offered = FULL.sentences[family]
        seen = sum(counter.values())
        assert len(counter) == min(seen, offered), TRAIN.templates[family].family
        assert max(counter.values()) - min(counter.values()) <= 1
        small += seen > offered
    assert small >= 3  # open, close and go-to have fewer sentences than slots here: they do repeat


def test_new_scenes_never_repeats_a_train_sentence_even_at_full_size() -> None:
    plan = SplitPlan.resolve(SPLITS["new_scenes"], WORLD, seed=0)
    held = plan.schedule(100)
    assert held.sentences is not None and FULL.sentences is not None
    # Train draws from everything but the held-back sentences, new scenes only from them.
    for family, (head, tail) in enumerate(zip(FULL.sentences, held.sentences)):
        assert head + tail == len(plan.space.families[family])
    train_choices = {(f, p, tuple(sorted(b.items()))) for f, p, b in map(FULL.choice, range(0, 150_000, 7))}  # type: ignore[union-attr]
    held_choices = {(f, p, tuple(sorted(b.items()))) for f, p, b in map(held.choice, range(100))}  # type: ignore[union-attr]
    assert not train_choices & held_choices
    assert held.declared_shares() == FULL.declared_shares()


def space_index(plan: SplitPlan, family: int, phrasing: int, binding: dict[str, str]) -> int:
    """Where a scheduled sentence sits in its family's instruction space."""
    space = plan.space.families[family]
    wanted = np.array([space.entities.index(binding[name]) for name in space.template.shown])
    rows = space.rows[space.kept[phrasing]]
    match = np.flatnonzero((rows == wanted).all(axis=1)) if len(wanted) else np.zeros(1, dtype=int)
    assert len(match) == 1
    return int(space.offsets[phrasing]) + int(match[0])


def test_held_back_sentences_are_the_same_for_every_seed_and_size() -> None:
    """Seeds 0, 1 and 2 hold back the same sentences of every family, and each seed's new scenes draw only from them."""
    plans = [SplitPlan.resolve(SPLITS["new_scenes"], WORLD, seed=seed) for seed in (0, 1, 2)]
    for family, space in enumerate(plans[0].space.families):
        held = [plan.held_back[family] for plan in plans]
        assert len(held[0]) > 0 and all(np.array_equal(held[0], other) for other in held[1:]), space.template.family
        sample = [space[int(i)] for i in held[0][:: max(1, len(held[0]) // 20)]]
        for plan in plans[1:]:  # the same indices are the same words in every seed's space
            twin = plan.space.families[family]
            assert [twin[int(i)] for i in held[0][:: max(1, len(held[0]) // 20)]] == sample
    held_sets = [set(map(int, held)) for held in plans[0].held_back]
    for plan in plans:
        for total in (100, 250):
            schedule = plan.schedule(total)
            for number in range(total):
                family, phrasing, binding = schedule.choice(number)
                assert space_index(plan, family, phrasing, binding) in held_sets[family]  # type: ignore[arg-type]
    train_seed_1 = SplitPlan.resolve(SPLITS["train"], WORLD, seed=1)
    schedule = train_seed_1.schedule(150_000)
    for number in range(0, 150_000, 149):
        family, phrasing, binding = schedule.choice(number)
        assert space_index(train_seed_1, family, phrasing, binding) not in held_sets[family]  # type: ignore[arg-type]


def test_the_salt_not_the_seed_chooses_what_is_held_back() -> None:
    salted = SplitPlan.resolve(SPLITS["new_scenes"].model_copy(update={"held_back_salt": "another salt"}), WORLD, seed=0)
    plain = SplitPlan.resolve(SPLITS["new_scenes"], WORLD, seed=0)
    assert [len(h) for h in salted.held_back] == [len(h) for h in plain.held_back]
    assert not np.array_equal(salted.held_back[-1], plain.held_back[-1])


def test_a_sentence_digest_is_a_function_of_its_words() -> None:
    """Entries that read the same get the same digest: the digest of a sentence rebuilt from its realised words."""
    from langbench.grounding.space import pattern_key
    from langbench.grounding.surface import noun_forms
    from langbench.pipeline.held_back import _GOLDEN, _mix, sentence_digests, words_hash

    salt = SPLITS["train"].held_back_salt
    for space in TRAIN.space.families[:6]:
        digests = sentence_digests(space, WORLD.catalogue, salt)
        for index in range(0, len(space), max(1, len(space) // 25)):
            phrasing, binding = space[index]
            template = space.template
            digest = np.array([words_hash(salt, pattern_key(template.phrasings[phrasing]))], dtype=np.uint64)
            for name, form in template.slots(phrasing):
                words = noun_forms(binding[name], WORLD.catalogue)[form]
                assert words.lower() in realise(template.phrasings[phrasing], binding, WORLD.catalogue).lower()
                digest = _mix(digest * _GOLDEN + np.array([words_hash(salt, words)], dtype=np.uint64))
            assert digest[0] == digests[index]


def sentences_of(spec_name: str, total: int, **changes: object) -> tuple[SplitPlan, list[str]]:
    plan = SplitPlan.resolve(SPLITS[spec_name].model_copy(update=changes), WORLD, seed=0)
    schedule = plan.schedule(total)
    out = []
    for number in range(total):
        family, phrasing, binding = schedule.choice(number)
        assert phrasing is not None and binding is not None
        out.append(realise(plan.templates[family].phrasings[phrasing], binding, WORLD.catalogue))
    return plan, out


def test_distinct_train_never_repeats_and_bends_the_mix_to_what_families_offer() -> None:
    plan, sentences = sentences_of("train", 3000, instructions=InstructionPolicy.DISTINCT)
    assert len(set(sentences)) == 3000
    schedule = plan.schedule(3000)
    assert schedule.sentences is not None
    quotas = dict(zip((t.family for t in plan.templates), schedule.quotas))
    offered = dict(zip((t.family for t in plan.templates), schedule.sentences))
    assert quotas["open_container"] == offered["open_container"] < 3000 / 18  # ran out, gave the rest away
    assert sum(quotas.values()) == 3000


def test_asking_for_more_distinct_instructions_than_exist_is_an_error(tmp_path: Path) -> None:
    from langbench.pipeline.generate import GenerateSettings, generate_split

    spec = SPLITS["new_scenes"].model_copy(update={"instructions": InstructionPolicy.DISTINCT, "mix": None})
    plan = SplitPlan.resolve(spec, WORLD, seed=0)
    available = sum(plan.schedule(1).sentences or [])
    with pytest.raises(LangbenchError, match="distinct instructions"):
        generate_split(GenerateSettings(spec, available + 1, seed=0), tmp_path)


def test_a_mix_naming_a_type_no_family_has_is_one_line(tmp_path: Path) -> None:
    splits_file = tmp_path / "my_splits.yaml"
    splits_file.write_text("splits:\n  odd:\n    datasets: [train]\n    mix: {move_to: 1, juggle: 2}\n")
    result = CliRunner().invoke(cli, ["generate", "--split", "odd", "--splits-file", str(splits_file), "--out", str(tmp_path / "ds")])
    assert result.exit_code == 2
    assert len(result.output.strip().splitlines()) == 1 and "'juggle'" in result.output and "split 'odd'" in result.output


def test_a_split_written_as_yaml_generates(tmp_path: Path) -> None:
    splits_file = tmp_path / "my_splits.yaml"
    splits_file.write_text(
        "splits:\n"
        "  fruit_moves:\n"
        "    datasets: [train]\n"
        "    houses: train\n"
        "    categories: training\n"
        "    instructions: distinct\n"
        "    mix: {move_to: 3, go_to: 1}\n"
        "    clutter: [3, 5]\n"
        "    episodes: 4\n"
    )
    result = CliRunner().invoke(
        cli, ["generate", "--split", "fruit_moves", "--splits-file", str(splits_file), "--out", str(tmp_path / "ds"), "--workers", "1"],
        catch_exceptions=False,
    )
    assert result.exit_code == 0, result.output
    episodes = [e for path in sorted((tmp_path / "ds" / "fruit_moves").glob("*.jsonl.gz")) for e in read_shard(path)]
    assert len(episodes) == 4 and all(e.split == "fruit_moves" for e in episodes)
    assert all(len(e.objects) <= 5 + 6 for e in episodes)  # clutter plus what the instruction needs
    assert len({e.instruction for e in episodes}) == 4
    assert Counter(e.family == "go_to_receptacle" for e in episodes) == {False: 3, True: 1}


def test_a_bad_split_file_names_file_and_field(tmp_path: Path) -> None:
    splits_file = tmp_path / "bad.yaml"
    splits_file.write_text("splits:\n  broken:\n    datasets: []\n")
    result = CliRunner().invoke(cli, ["generate", "--split", "broken", "--splits-file", str(splits_file)])
    assert result.exit_code == 2
    assert str(splits_file) in result.output and "splits.broken.datasets" in result.output
    splits_file.write_text("splits:\n  broken:\n    datasets: [train]\n    mix: {move_to: -1}\n")
    result = CliRunner().invoke(cli, ["generate", "--split", "broken", "--splits-file", str(splits_file)])
    assert result.exit_code == 2 and "splits.broken.mix" in result.output
