"""Generated splits hold the mix data/splits.yaml declares, never repeat an episode, and plan as long as the release's.

The split sizes here are a few hundred episodes (generation is the slow part on a loaded machine);
test_schedule.py checks the family of each of a few thousand slots of the full 150,000-episode split.
"""

from __future__ import annotations

import statistics
from collections import Counter
from collections.abc import Callable
from pathlib import Path

import pytest

from langbench.episodes import Episode, read_manifest, read_shard, write_manifest, write_shard
from langbench.grounding.space import pattern_key
from langbench.grounding.surface import realise
from langbench.pipeline.generate import GenerateSettings, generate_split
from langbench.episodes.splits import load_splits
from langbench.templates import load_library
from langbench.validate import validate_dataset
from langbench.validate.hygiene import layout_key
from langbench.world import load_catalogue

SPLITS = load_splits()
LIBRARY = load_library()
TYPES = {t.family: t.type for t in LIBRARY}
RELEASE_TRAIN_PLAN = 3.8  # mean skills per plan in the release's train split
SIZES = {"train": 270, "rephrasing": 90, "novel_objects": 40}


@pytest.fixture(scope="module")
def root(tmp_path_factory: pytest.TempPathFactory) -> Path:
    root = tmp_path_factory.mktemp("mix")
    for split, size in SIZES.items():
        spec = SPLITS[split].model_copy(update={"clutter": (8, 12)})
        generate_split(GenerateSettings(spec, episodes=size, seed=3, workers=1, shard_size=size // 2), root / split)
    return root


def episodes(directory: Path) -> list[Episode]:
    return [e for shard in read_manifest(directory).shards for e in read_shard(directory / shard.file)]


def declared_family_shares(split: str) -> dict[str, float]:
    spec = SPLITS[split]
    mix = spec.weights
    assert mix is not None
    families = [t for dataset in spec.datasets for t in LIBRARY.for_dataset(dataset)]
    members = Counter(t.type for t in families)
    return {t.family: mix.get(t.type, 0.0) / sum(mix.values()) / members[t.type] for t in families}


@pytest.mark.parametrize("split", sorted(SIZES))
def test_family_shares_are_the_declared_weights_within_two_points(root: Path, split: str) -> None:
    found = episodes(root / split)
    counts = Counter(e.family for e in found)
    for family, share in declared_family_shares(split).items():
        assert abs(counts[family] / len(found) - share) < 0.02, family
    manifest = read_manifest(root / split)
    assert manifest.mix is not None and manifest.mix.scheduled == {f: counts[f] for f in manifest.mix.scheduled}


@pytest.mark.parametrize("split", sorted(SIZES))
def test_no_instruction_house_and_layout_repeats_and_validate_checks_the_declared_policy(root: Path, split: str) -> None:
    found = episodes(root / split)
    assert len({layout_key(e) for e in found}) == len(found)
    assert len({(e.instruction, e.house_id, tuple((o.category, o.position) for o in e.objects)) for e in found}) == len(found)
    report = validate_dataset(root / split)
    assert report.ok, {name: tally.examples for name, tally in report.checks.items() if tally.failed}
    assert {"episodes_unique", "mix_as_scheduled", "instructions_spread"} <= set(report.checks)


def test_train_plans_are_as_long_as_the_releases(root: Path) -> None:
    mean = statistics.fmean(len(e.plan) for e in episodes(root / "train"))
    assert abs(mean - RELEASE_TRAIN_PLAN) <= 0.15 * RELEASE_TRAIN_PLAN, mean
    assert not any("forall" in e.goal_pddl for e in episodes(root / "train"))


def test_train_and_rephrasing_hold_the_nine_types_alike(root: Path) -> None:
    for split in ("train", "rephrasing"):
        found = episodes(root / split)
        kinds = Counter(TYPES[e.family] for e in found)
        assert len(kinds) == 9 and max(kinds.values()) - min(kinds.values()) <= 1, (split, kinds)


def test_novel_objects_are_train_phrasings_whose_only_new_thing_is_the_object(root: Path) -> None:
    catalogue = load_catalogue()
    heldout = set(catalogue.heldout_categories)
    train = {t.family: t for t in LIBRARY.for_dataset("train")}
    found = episodes(root / "novel_objects")
    for episode in found:
        template = train[episode.family]  # a train family, phrasing and all
        assert template.type in ("move_from_to", "move_to")
        assert episode.instruction == realise(template.phrasings[episode.phrasing_index], episode.binding, catalogue)
        assert episode.binding["object"] in heldout
        assert {o.category for o in episode.objects} & heldout == {episode.binding["object"]}  # clutter is all training objects
    train_patterns = {pattern_key(p) for t in train.values() for p in t.phrasings}
    assert all(pattern_key(train[e.family].phrasings[e.phrasing_index]) in train_patterns for e in found)


def rewrite(directory: Path, target: Path, edit: Callable[[list[Episode]], None]) -> Path:
    """A copy of a split with its episodes edited, its manifest (and mix record) kept, checksums renewed."""
    manifest = read_manifest(directory)
    found = episodes(directory)
    edit(found)
    target.mkdir(parents=True)
    info = write_shard(target / manifest.shards[0].file, found)
    write_manifest(target, manifest.model_copy(update={"shards": [info], "shard_size": len(found)}))
    return target


def test_validate_catches_a_sentence_repeated_early_and_a_family_off_its_share(root: Path, tmp_path: Path) -> None:
    def repeat_early(found: list[Episode]) -> None:
        same = [e for e in found if e.family == "move_named_source"]
        same[1].instruction = same[0].instruction  # the family still has unused sentences

    report = validate_dataset(rewrite(root / "train", tmp_path / "a" / "train", repeat_early))
    assert report.checks["instructions_spread"].failed == 1 and report.checks["mix_as_scheduled"].failed == 0

    def off_share(found: list[Episode]) -> None:
        next(e for e in found if e.family == "swap_objects").family = "two_to_one_named"

    report = validate_dataset(rewrite(root / "train", tmp_path / "b" / "train", off_share))
    assert report.checks["mix_as_scheduled"].failed == 2
