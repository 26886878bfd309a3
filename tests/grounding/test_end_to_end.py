"""Every dataset's families become planner-validated episodes through the real pipeline, and pass validate."""

from __future__ import annotations

from pathlib import Path

import pytest

from langbench.episodes import read_shard
from langbench.pipeline.generate import GenerateSettings, generate_split
from langbench.episodes.splits import CategorySet, SplitSpec, load_splits
from langbench.templates import load_library
from langbench.validate import validate_dataset

DATASETS = sorted({t.dataset for t in load_library()})


@pytest.fixture(scope="module")
def generated(tmp_path_factory: pytest.TempPathFactory) -> Path:
    root = tmp_path_factory.mktemp("datasets")
    for dataset in DATASETS:
        episodes = 8 if dataset == "conditional_instructions" else 4
        spec = SplitSpec(name=dataset, datasets=(dataset,), houses="train", categories=CategorySet.TRAINING, clutter=(8, 12))
        generate_split(GenerateSettings(spec, episodes=episodes, seed=11, workers=1, shard_size=episodes), root / dataset)
    novel = load_splits()["novel_objects"].model_copy(update={"clutter": (8, 12)})  # train families, held-out objects
    generate_split(GenerateSettings(novel, episodes=4, seed=11, workers=1, shard_size=4), root / "novel_objects")
    return root


def episodes(root: Path, dataset: str) -> list:  # type: ignore[type-arg]
    return [e for path in sorted((root / dataset).glob("*.jsonl.gz")) for e in read_shard(path)]


def test_every_dataset_validates(generated: Path) -> None:
    for dataset in DATASETS:
        report = validate_dataset(generated / dataset)
        assert report.ok, (dataset, {k: v.examples for k, v in report.checks.items() if v.failed})


def test_conditional_plans_follow_the_branch_of_the_start_state(generated: Path) -> None:
    for episode in episodes(generated, "conditional_instructions"):
        container = episode.binding["container"]
        assert not any(step in (f"open({container})", f"close({container})") for step in episode.plan), episode.plan
        start_open = next(r.opened for r in episode.receptacles if r.name == container)
        asks_open = episode.family.startswith("conditional_open")
        moved = episode.binding["first"] if start_open == asks_open else episode.binding["second"]
        assert f"pick({moved})" in episode.plan


def test_novel_objects_move_held_out_categories(generated: Path) -> None:
    from langbench.world import load_catalogue

    heldout = set(load_catalogue().heldout_categories)
    found = episodes(generated, "novel_objects")
    assert len(found) == 4 and all(e.binding["object"] in heldout for e in found)
    assert validate_dataset(generated / "novel_objects").ok
