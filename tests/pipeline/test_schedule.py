"""Distinct instructions by construction, New Scenes disjoint from train, and splits defined by a user's YAML."""

from __future__ import annotations

from pathlib import Path

import pytest
from click.testing import CliRunner
from hypothesis import given, strategies as st

from langbench.cli import cli
from langbench.episodes import read_shard
from langbench.errors import LangbenchError
from langbench.grounding.surface import realise
from langbench.pipeline.factory import SplitPlan, World
from langbench.pipeline.schedule import family_quotas
from langbench.pipeline.splits import load_splits

WORLD = World.load()
SPLITS = load_splits()


@given(st.lists(st.integers(0, 50), min_size=1, max_size=8), st.integers(0, 300))
def test_quotas_are_fair_and_capped(capacities: list[int], total: int) -> None:
    quotas = family_quotas(capacities, total)
    assert all(0 <= q <= c for q, c in zip(quotas, capacities))
    assert sum(quotas) == min(total, sum(capacities))
    unfilled = [q for q, c in zip(quotas, capacities) if q < c]
    assert not unfilled or max(unfilled) - min(unfilled) <= 1  # families with room left share equally


def sentences(split: str, total: int) -> list[str]:
    plan = SplitPlan.resolve(SPLITS[split], WORLD, seed=0)
    schedule = plan.schedule(total)
    assert schedule is not None
    out = []
    for number in range(total):
        family, phrasing, binding = schedule.choice(number)
        template = plan.templates[family]
        out.append(realise(template.phrasings[phrasing], binding, WORLD.catalogue))
    return out


def test_train_sentences_are_distinct_and_cover_every_family() -> None:
    plan = SplitPlan.resolve(SPLITS["train"], WORLD, seed=0)
    schedule = plan.schedule(3000)
    assert schedule is not None
    families = {schedule.choice(n)[0] for n in range(3000)}
    assert families == set(range(len(plan.templates)))
    train = sentences("train", 3000)
    assert len(set(train)) == 3000


def test_new_scenes_never_repeats_a_train_sentence_even_at_full_size() -> None:
    plan = SplitPlan.resolve(SPLITS["new_scenes"], WORLD, seed=0)
    held = plan.schedule(100)
    train = SplitPlan.resolve(SPLITS["train"], WORLD, seed=0).schedule(150_000)
    assert held is not None and train is not None
    # Both walk the same per-family permutations; train stays before the held-back tail.
    for family, (head, tail) in enumerate(zip(train.capacities, held.capacities)):
        assert head + tail == len(plan.space.families[family])
        assert train.quotas[family] <= head and held.quotas[family] <= tail
    train_choices = {(f, p, tuple(sorted(b.items()))) for f, p, b in map(train.choice, range(0, 150_000, 7))}
    held_choices = {(f, p, tuple(sorted(b.items()))) for f, p, b in map(held.choice, range(100))}
    assert not train_choices & held_choices


def test_asking_for_more_distinct_instructions_than_exist_is_an_error(tmp_path: Path) -> None:
    from langbench.pipeline.generate import generate_split

    plan = SplitPlan.resolve(SPLITS["new_scenes"], WORLD, seed=0)
    available = sum(plan.schedule(1).capacities)  # type: ignore[union-attr]
    with pytest.raises(LangbenchError, match="distinct instructions"):
        generate_split(SPLITS["new_scenes"], tmp_path, available + 1, seed=0)


def test_a_split_written_as_yaml_generates(tmp_path: Path) -> None:
    splits_file = tmp_path / "my_splits.yaml"
    splits_file.write_text(
        "splits:\n"
        "  fruit_moves:\n"
        "    datasets: [train]\n"
        "    houses: train\n"
        "    categories: training\n"
        "    instructions: distinct\n"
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


def test_a_bad_split_file_names_file_and_field(tmp_path: Path) -> None:
    splits_file = tmp_path / "bad.yaml"
    splits_file.write_text("splits:\n  broken:\n    datasets: []\n")
    result = CliRunner().invoke(cli, ["generate", "--split", "broken", "--splits-file", str(splits_file)])
    assert result.exit_code == 2
    assert str(splits_file) in result.output and "splits.broken.datasets" in result.output
