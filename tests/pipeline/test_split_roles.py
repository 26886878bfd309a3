"""Split roles and aggregates are data: data/splits.yaml says them, evaluate, stats and validate read them."""

from __future__ import annotations

from pathlib import Path

import pytest

from langbench.runs.scores import aggregates, evaluation_splits, separate_splits
from langbench.errors import LangbenchError
from langbench.episodes.splits import Aggregate, SplitRole, SplitSpec, load_splits, packaged_splits, split_order, train_splits


def test_the_packaged_file_gives_the_papers_groups() -> None:
    splits = packaged_splits()
    assert train_splits() == ("train",)
    assert separate_splits() == ("train", "new_scenes")
    assert len(evaluation_splits()) == 9 and set(evaluation_splits()).isdisjoint(separate_splits())
    assert set(aggregates()) == {a.value for a in Aggregate}
    assert "novel_objects" in aggregates()["behavior_generalization"]
    assert "rephrasing" in aggregates()["paraphrastic_robustness"]
    assert all(splits[name].role is SplitRole.EVALUATION for name in split_order() if name not in train_splits())
    assert split_order() == tuple(splits)


def test_role_and_aggregate_bind_no_run_settings() -> None:
    """They say how a split is reported, so the settings a directory records (and its shards) do not carry them."""
    spec = packaged_splits()["rephrasing"]
    assert spec.aggregate is Aggregate.PARAPHRASTIC_ROBUSTNESS
    dumped = spec.model_dump(mode="json")
    assert "role" not in dumped and "aggregate" not in dumped
    assert SplitSpec.model_validate(dumped).datasets == spec.datasets


def test_a_train_split_in_an_aggregate_is_refused(tmp_path: Path) -> None:
    path = tmp_path / "splits.yaml"
    path.write_text("splits:\n  mine:\n    role: train\n    aggregate: behavior_generalization\n    datasets: [train]\n")
    with pytest.raises(LangbenchError, match="splits.mine: .*a train split counts in no aggregate"):
        load_splits(path)


def test_an_unknown_aggregate_is_refused(tmp_path: Path) -> None:
    path = tmp_path / "splits.yaml"
    path.write_text("splits:\n  mine:\n    aggregate: robustness\n    datasets: [train]\n")
    with pytest.raises(LangbenchError, match=r"splits\.mine\.aggregate"):
        load_splits(path)


def test_the_importers_release_names_map_onto_packaged_splits() -> None:
    """The release's file names are its own vocabulary; every split they map to is one of data/splits.yaml."""
    from langbench.importers.llarp import NAME_KEYWORDS

    assert {split for _, split in NAME_KEYWORDS} <= set(split_order())
