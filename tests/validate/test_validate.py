"""validate over whole datasets: every check passes on generated data and fails on a targeted corruption."""

from __future__ import annotations

import math

import json
from pathlib import Path

import pytest
import trimesh
from click.testing import CliRunner

from langbench.cli import cli
from langbench.episodes import Episode, read_manifest, write_manifest
from langbench.logic import Atom, Exists, to_json, to_pddl
from langbench.scenes.geometry import meshes_digest
from tests.validate.helpers import load_episodes, write_split


def run(*args: str) -> tuple[int, dict]:
    result = CliRunner().invoke(cli, ["validate", *args, "--json"], catch_exceptions=False)
    return result.exit_code, json.loads(result.output)


@pytest.fixture()
def episodes(small_train: Path) -> list[Episode]:
    return load_episodes(small_train)


def test_generated_split_passes_every_check(small_train: Path) -> None:
    code, report = run(str(small_train))
    assert code == 0 and report["ok"] and report["episodes"] == 12
    for name in ("checksum", "schema", "plan_replay", "entities", "heldout_not_train_target", "episodes_unique", "mix_as_scheduled", "instructions_spread"):
        assert report["checks"][name]["failed"] == 0, name
    assert report["checks"]["entities"]["passed"] == 12


def test_dataset_root_runs_hygiene_between_train_and_evaluation(episodes: list[Episode], tmp_path: Path) -> None:
    write_split(tmp_path / "train", "train", episodes[:8])
    leaked = [e.model_copy(deep=True) for e in episodes[8:]]
    leaked[0].instruction = episodes[0].instruction  # a train instruction in evaluation
    for episode in leaked[2:]:
        episode.house_id = "house_unseen"  # only the first two are in a house train uses
    leaked[0].house_id = episodes[1].house_id
    leaked[1].house_id = episodes[0].house_id
    write_split(tmp_path / "rephrasing", "rephrasing", leaked)
    code, report = run(str(tmp_path))
    assert code == 1 and not report["ok"] and report["episodes"] == 12
    assert report["checks"]["eval_instructions_unseen"]["failed"] == 1
    assert report["checks"]["eval_houses_unseen"] == {
        "passed": 2, "failed": 2,
        "examples": [f"{leaked[0].episode_id}: house {leaked[0].house_id} is a train house",
                     f"{leaked[1].episode_id}: house {leaked[1].house_id} is a train house"],
    }


def test_evaluation_split_alone_has_no_hygiene_checks(episodes: list[Episode], tmp_path: Path) -> None:
    code, report = run(str(write_split(tmp_path / "context", "context", episodes[:3])))
    assert code == 0
    assert not {"eval_houses_unseen", "eval_instructions_unseen", "heldout_not_train_target"} & set(report["checks"])


def test_repeated_train_instruction_fails(episodes: list[Episode], tmp_path: Path) -> None:
    episodes[3].instruction = episodes[2].instruction
    code, report = run(str(write_split(tmp_path / "train", "train", episodes)))
    assert code == 1
    tally = report["checks"]["train_instructions_distinct"]
    assert tally["failed"] == 1 and tally["examples"][0].startswith(episodes[3].episode_id)


def test_heldout_target_in_train_fails(episodes: list[Episode], tmp_path: Path) -> None:
    episode = episodes[0]
    mug = episode.objects[0].model_copy(update={"id": "mug_1", "category": "mug"})
    episode.objects.append(mug)
    goal = Exists("?x", "mug", Atom("on_top", ("?x", "sofa")))
    episode.goal, episode.goal_pddl = to_json(goal), to_pddl(goal)
    code, report = run(str(write_split(tmp_path / "train", "train", episodes)))
    assert code == 1
    assert report["checks"]["heldout_not_train_target"]["examples"] == [f"{episode.episode_id}: held-out target mug"]


def test_missing_entities_fail(episodes: list[Episode], tmp_path: Path) -> None:
    first, second = episodes[0], episodes[1]
    target = next(value for value in first.binding.values() if value in {r.name for r in first.receptacles})
    first.receptacles = [r for r in first.receptacles if r.name != target]
    second.goal = to_json(Atom("on_top", ("ghost_1", "sofa")))
    code, report = run(str(write_split(tmp_path / "train", "train", episodes)))
    assert code == 1
    examples = report["checks"]["entities"]["examples"]
    assert len(examples) == 2
    assert examples[0].startswith(first.episode_id) and "receptacle not in the house" in examples[0]
    assert examples[1] == f"{second.episode_id}: goal names 'ghost_1', which is neither an object nor a receptacle of the scene"


def test_physics_recheck_passes_stored_poses_and_catches_a_floating_object(episodes: list[Episode], tmp_path: Path) -> None:
    chosen = episodes[:2]
    code, report = run(str(write_split(tmp_path / "ok" / "train", "train", [e.model_copy(deep=True) for e in chosen])), "--physics")
    assert code == 0 and report["checks"]["physics"] == {"passed": 2, "failed": 0, "examples": []}
    x, y, z = chosen[1].objects[0].position
    chosen[1].objects[0].position = (x, y, z + 0.5)
    code, report = run(str(write_split(tmp_path / "bad" / "train", "train", chosen)), "--physics")
    assert code == 1
    assert report["checks"]["physics"]["examples"][0].startswith(f"{chosen[1].episode_id}: {chosen[1].objects[0].id} fell")


def test_physics_recheck_uses_the_meshes_the_split_was_made_with(episodes: list[Episode], tmp_path: Path) -> None:
    meshes = tmp_path / "meshes"
    meshes.mkdir()
    trimesh.creation.box(extents=(1.0, 1.0, 1.0)).export(meshes / "block.obj")  # a block is a box already
    directory = write_split(tmp_path / "train", "train", [e.model_copy(deep=True) for e in episodes[:2]])
    manifest = read_manifest(directory)
    write_manifest(directory, manifest.model_copy(update={"meshes_digest": meshes_digest(meshes)}))
    for extra in ([], ["--meshes", str(tmp_path)]):  # none, or the wrong directory
        result = CliRunner().invoke(cli, ["validate", str(directory), "--physics", *extra], catch_exceptions=False)
        assert result.exit_code == 2 and "meshes_digest" in result.output and "manifest.json" in result.output
        assert len(result.output.strip().splitlines()) == 1
    code, report = run(str(directory), "--physics", "--meshes", str(meshes))
    assert code == 0 and report["checks"]["physics"]["passed"] == 2


def test_not_a_dataset_is_a_one_line_user_error(tmp_path: Path) -> None:
    result = CliRunner().invoke(cli, ["validate", str(tmp_path)], catch_exceptions=False)
    assert result.exit_code == 2
    assert "not a langbench dataset" in result.output and "Traceback" not in result.output


def test_replan_finds_a_padded_plan_not_optimal(episodes: list[Episode], tmp_path: Path) -> None:
    chosen = [e.model_copy(deep=True) for e in episodes[:3]]
    code, report = run(str(write_split(tmp_path / "ok" / "train", "train", chosen)), "--replan")
    assert code == 0 and report["checks"]["optimal_plan"] == {"passed": 3, "failed": 0, "examples": []}
    padded = chosen[2]
    first = padded.plan[0]
    padded.plan = [first, *padded.plan]  # a repeated nav: still replays, one step too many
    code, report = run(str(write_split(tmp_path / "bad" / "train", "train", chosen)), "--replan")
    assert code == 1 and report["checks"]["plan_replay"]["failed"] == 0
    assert report["checks"]["optimal_plan"]["examples"] == [
        f"{padded.episode_id}: stored plan has {len(padded.plan)} steps, the optimal plan {len(padded.plan) - 1}"
    ]


def test_a_train_goal_over_all_instances_fails(episodes: list[Episode], tmp_path: Path) -> None:
    from langbench.logic import ForAll

    goal = ForAll("?x", episodes[0].objects[0].category, Atom("on_top", ("?x", "sofa")))
    episodes[0].goal, episodes[0].goal_pddl = to_json(goal), to_pddl(goal)
    code, report = run(str(write_split(tmp_path / "train", "train", episodes)))
    assert code == 1
    assert report["checks"]["train_no_for_all"]["examples"] == [f"{episodes[0].episode_id}: the goal quantifies over all instances (forall)"]


def test_physics_recheck_fails_an_object_stored_off_its_rest_pose(episodes: list[Episode], tmp_path: Path) -> None:
    chosen = [e.model_copy(deep=True) for e in episodes[:1]]
    target = chosen[0].objects[0]
    x, y, z = target.position
    target.position = (x, y, z + 0.01)  # tipped by 25 degrees about its x axis, a centimetre up: it falls back flat
    tip = (math.sin(math.radians(12.5)), 0.0, 0.0, math.cos(math.radians(12.5)))
    qx, qy, qz, qw = target.orientation
    tx, _, _, tw = tip
    target.orientation = (qw * tx + qx * tw, qy * tw + qz * tx, qz * tw - qy * tx, qw * tw - qx * tx)
    code, report = run(str(write_split(tmp_path / "train", "train", chosen)), "--physics")
    assert code == 1
    example = report["checks"]["physics"]["examples"][0]
    assert example.startswith(f"{chosen[0].episode_id}: {target.id} ") and ("tilted" in example or "moved" in example or "fell" in example)


@pytest.fixture(scope="module")
def two_seeds(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, Path]:
    """A train split made with seed 1 and a new scenes split made with seed 2, under two roots."""
    from langbench.pipeline.generate import GenerateSettings, generate_split
    from langbench.episodes.splits import load_splits

    train_root, eval_root = tmp_path_factory.mktemp("seed1"), tmp_path_factory.mktemp("seed2")
    specs = load_splits()
    generate_split(GenerateSettings(specs["train"], episodes=24, seed=1, workers=1, shard_size=24), train_root / "train")
    generate_split(GenerateSettings(specs["new_scenes"], episodes=12, seed=2, workers=1, shard_size=12), eval_root / "new_scenes")
    return train_root, eval_root


def test_validate_against_another_seeds_train_passes_and_fails_on_a_crafted_leak(two_seeds: tuple[Path, Path], tmp_path: Path) -> None:
    train_root, eval_root = two_seeds
    code, report = run(str(eval_root), "--against", str(train_root))
    assert code == 0, report
    assert report["checks"]["against_eval_instructions_unseen"] == {"passed": 12, "failed": 0, "examples": []}
    assert report["checks"]["against_eval_houses_unseen"]["failed"] == 0
    evaluation = load_episodes(eval_root / "new_scenes")
    leaked = [e.model_copy(deep=True) for e in load_episodes(train_root / "train")]
    leaked[3].instruction = evaluation[5].instruction  # one new scenes sentence in the other root's train
    write_split(tmp_path / "train", "train", leaked)
    code, report = run(str(eval_root), "--against", str(tmp_path))
    assert code == 1 and not report["ok"]
    assert report["checks"]["against_eval_instructions_unseen"]["failed"] == 1
    assert report["checks"]["against_eval_instructions_unseen"]["examples"] == [
        f"{evaluation[5].episode_id}: train instruction {evaluation[5].instruction!r}"]


def test_validate_against_a_root_without_train_is_one_line(two_seeds: tuple[Path, Path]) -> None:
    _, eval_root = two_seeds
    result = CliRunner().invoke(cli, ["validate", str(eval_root), "--against", str(eval_root)], catch_exceptions=False)
    assert result.exit_code == 2 and "--against: no train split" in result.output and len(result.output.strip().splitlines()) == 1
