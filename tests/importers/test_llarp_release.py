"""import-llarp on the release's whole object table, go-to goals, several files at once, and the release's own defects."""

from __future__ import annotations

import gzip
import json
from pathlib import Path

import pytest
from click.testing import CliRunner

from langbench.cli import cli
from langbench.episodes import read_shard
from langbench.episodes.shards import encode_shard
from langbench.importers.llarp_names import OBJECT_SETS, object_sets
from langbench.resources import data_file
from langbench.world import load_catalogue
from tests.importers.release_format import BLACK_TABLE, SINK, SOFA, ReleaseBuilder, move, shared_seed
from tests.validate.helpers import load_episodes

# The asset variants the first importer lacked (issue 14), with the category the release gives each.
VARIANTS = {
    "003_cracker_box": "box", "004_sugar_box": "box", "009_gelatin_box": "box",
    "002_master_chef_can": "can", "005_tomato_soup_can": "can", "010_potted_meat_can": "can",
    "050_medium_clamp": "clamp", "051_large_clamp": "clamp", "036_wood_block": "block",
    "044_flat_screwdriver": "screwdriver", "053_mini_soccer_ball": "ball", "054_softball": "ball",
    "055_baseball": "ball", "057_racquetball": "ball", "024_bowl": "bowl", "frl_apartment_cup_02": "cup",
}
TRAIN_SCENE = "data/replica_cad/configs/scenes/v3_sc0_staging_00.scene_instance.json"
PEAR, WRENCH = "016_pear", "042_adjustable_wrench"


def invoke(*args: str) -> tuple[int, str]:
    result = CliRunner().invoke(cli, list(args), catch_exceptions=False)
    return result.exit_code, result.output


def moves(path: Path, assets: dict[str, str], source: str = BLACK_TABLE, target: str = SINK) -> Path:
    builder = ReleaseBuilder()
    for stem, category in assets.items():
        move(builder, f"{stem}.object_config.json", f"{stem}_:0000", category, source, target)
    return builder.write(path)


def oracle_success(out: Path, *flags: str) -> dict[str, float]:
    code, output = invoke("evaluate", "--agent", "oracle", "--data", str(out), "--json", *flags)
    assert code == 0, output
    return {name: split["success_rate"] for name, split in json.loads(output)["splits"].items()}


@pytest.mark.skipif(not shared_seed(OBJECT_SETS).exists(), reason="the shared seed directory lives outside the repository")
def test_packaged_object_sets_are_the_release_table() -> None:
    assert data_file(OBJECT_SETS).read_bytes() == shared_seed(OBJECT_SETS).read_bytes()


def test_object_sets_use_catalogue_names() -> None:
    sets = object_sets()
    assert sets.asset_category["077_rubiks_cube"] == "rubiks_cube" and sets.asset_category["072-c_toy_airplane"] == "toy_airplane"
    assert sets.heldout == ("mug", "orange", "lid", "toy_airplane", "wrench")
    assert {sets.asset_category[stem] for stem in VARIANTS} == set(VARIANTS.values())
    assert set(sets.asset_category.values()) == set(load_catalogue().categories)
    assert sets.heldout == load_catalogue().heldout_categories


def test_every_asset_variant_imports_as_its_category(tmp_path: Path) -> None:
    out = tmp_path / "out"
    code, output = invoke("import-llarp", str(moves(tmp_path / "new_scenes.pickle", VARIANTS)), "--out", str(out))
    assert code == 0, output
    episodes = load_episodes(out / "new_scenes")
    assert [e.objects[0].category for e in episodes] == list(VARIANTS.values())
    assert all(e.plan == ["nav(black_table)", f"pick({e.objects[0].category})", "nav(sink)", "place(sink)"] for e in episodes)
    code, output = invoke("validate", str(out), "--replan", "--json")
    assert code == 0 and json.loads(output)["checks"]["optimal_plan"]["passed"] == len(VARIANTS)
    assert oracle_success(out) == {"new_scenes": 1.0}


def test_an_unknown_asset_is_one_line_naming_file_episode_and_asset(tmp_path: Path) -> None:
    path = moves(tmp_path / "new_scenes.pickle", {PEAR: "pear", "099_teapot": "pear"})
    code, output = invoke("import-llarp", str(path), "--out", str(tmp_path / "out"))
    assert code == 2 and output.count("\n") == 1
    assert f"{path} episode 1: asset '099_teapot' is not in the release's object sets" in output
    assert not (tmp_path / "out").exists() or not any((tmp_path / "out").iterdir())


def test_a_go_to_goal_goes_where_the_goal_says_not_to_the_first_surface_nearby(tmp_path: Path) -> None:
    """The release's robot stands near the sofa and the black table; the goal names the black table (not first by name)."""
    builder = ReleaseBuilder()
    builder.episode("Walk over to the black table.", [], {"expr_type": "AND", "sub_exprs": [f"robot_at({BLACK_TABLE})"]},
                    [[f"robot_at({SOFA})", f"robot_at({BLACK_TABLE})"]], {"receptacle": BLACK_TABLE})
    out = tmp_path / "out"
    assert invoke("import-llarp", str(builder.write(tmp_path / "new_scenes.pickle")), "--out", str(out))[0] == 0
    (episode,) = load_episodes(out / "new_scenes")
    assert sorted([SOFA, BLACK_TABLE])[0] == SOFA
    assert episode.plan == episode.release_plan == ["nav(black_table)"]
    code, output = invoke("validate", str(out), "--json")
    report = json.loads(output)
    assert code == 0 and report["release_defects"]["release_plan_reaches_goal"]["failed"] == 0
    assert oracle_success(out) == oracle_success(out, "--harder") == {"new_scenes": 1.0}


def test_several_files_one_broken_writes_the_good_ones_and_exits_1(tmp_path: Path) -> None:
    good = moves(tmp_path / "new_scenes.pickle", {PEAR: "pear"})
    broken = moves(tmp_path / "rephrasing.pickle", {"099_teapot": "pear"})
    junk = tmp_path / "context.pickle"
    junk.write_bytes(b"no pickle")
    also_good = moves(tmp_path / "irrelevant_text.pickle", {"024_bowl": "bowl"})
    out = tmp_path / "out"
    result = CliRunner().invoke(cli, ["import-llarp", *map(str, (good, broken, junk, also_good)), "--out", str(out)])
    assert result.exit_code == 1
    assert result.stdout.splitlines()[0].startswith("new_scenes: 1 episodes") and result.stdout.count("\n") == 2
    errors = result.stderr.splitlines()
    assert len(errors) == 2 and f"{broken} episode 0: asset '099_teapot'" in errors[0] and str(junk) in errors[1]
    assert sorted(p.name for p in out.iterdir()) == ["irrelevant_text", "new_scenes"]
    assert oracle_success(out) == {"irrelevant_text": 1.0, "new_scenes": 1.0}
    code, _ = invoke("import-llarp", str(broken), str(junk), "--out", str(tmp_path / "none"))
    assert code == 2 and not (tmp_path / "none").exists()


def release_with_defects(tmp_path: Path) -> tuple[Path, Path]:
    """A train file and a new-scenes file with each defect the release has, and one good episode of each."""
    train = ReleaseBuilder()
    move(train, f"{PEAR}.object_config.json", f"{PEAR}_:0000", "pear", BLACK_TABLE, SINK, "Put the pear in the sink.", TRAIN_SCENE)
    move(train, f"{WRENCH}.object_config.json", f"{WRENCH}_:0000", "wrench", BLACK_TABLE, SOFA, scene=TRAIN_SCENE)  # held out
    move(train, "013_apple.object_config.json", "013_apple_:0000", "apple", SOFA, SINK, "Put the pear in the sink.", TRAIN_SCENE)
    train.episode(  # the pear already lies in the sink
        "Make sure the pear is in the sink.", [(f"{PEAR}.object_config.json", SINK)],
        {"expr_type": "AND", "quantifier": "EXISTS", "inputs": [{"name": "X", "expr_type": "pear"}], "sub_exprs": [f"on_top(X, {SINK})"]},
        [[f"robot_at({SINK})"]], {"target_object_name": "pear"}, scene=TRAIN_SCENE)
    train.episode(  # the release's plan drops the plum on the sofa, not on the black table its goal names
        "Set the plum on the black table.", [("018_plum.object_config.json", SINK)],
        {"expr_type": "AND", "quantifier": "EXISTS", "inputs": [{"name": "X", "expr_type": "plum"}], "sub_exprs": [f"on_top(X, {BLACK_TABLE})"]},
        [[f"robot_at({SINK})"], ["holding(018_plum_:0000)", f"robot_at({SINK})"], ["holding(018_plum_:0000)", f"robot_at({SOFA})"],
         [f"on_top(018_plum_:0000,{SOFA})", f"robot_at({SOFA})"]], {"target_object_name": "plum"}, scene=TRAIN_SCENE)
    scenes = ReleaseBuilder()
    move(scenes, f"{PEAR}.object_config.json", f"{PEAR}_:0000", "pear", SOFA, SINK, "Put the pear in the sink.")  # a train instruction
    move(scenes, "014_lemon.object_config.json", "014_lemon_:0000", "lemon", SOFA, SINK, scene=TRAIN_SCENE)  # in a train house
    move(scenes, "015_peach.object_config.json", "015_peach_:0000", "peach", SOFA, BLACK_TABLE)
    return train.write(tmp_path / "llarp_train.pickle"), scenes.write(tmp_path / "new_scenes.pickle")


def test_validate_reports_the_release_defects_apart_from_its_structural_checks(tmp_path: Path) -> None:
    out = tmp_path / "out"
    code, output = invoke("import-llarp", *map(str, release_with_defects(tmp_path)), "--out", str(out))
    assert code == 0, output
    code, output = invoke("validate", str(out), "--replan", "--json")
    report = json.loads(output)
    assert code == 0 and report["ok"] and report["episodes"] == 8
    assert all(tally["failed"] == 0 for tally in report["checks"].values())
    assert report["checks"]["plan_replay"]["passed"] == report["checks"]["optimal_plan"]["passed"] == 8
    found = {name: [entry.split(":")[0] for entry in tally["episodes"]] for name, tally in report["release_defects"].items()}
    assert found == {
        "release_goal_false_at_start": ["llarp-train-00003"],
        "release_plan_reaches_goal": ["llarp-train-00004"],
        "release_heldout_not_train_target": ["llarp-train-00001"],
        "release_train_instructions_distinct": ["llarp-train-00002"],
        "release_eval_instructions_unseen": ["llarp-new_scenes-00000"],
        "release_eval_houses_unseen": ["llarp-new_scenes-00001"],
    }
    assert report["release_defects"]["release_heldout_not_train_target"] == {
        "checked": 5, "failed": 1, "episodes": ["llarp-train-00001: held-out target wrench"]}
    code, text = invoke("validate", str(out))
    assert code == 0 and "llarp-train-00003: goal already true at the start" in text and text.endswith("OK: 8 episodes checked\n")
    (already,) = [e for e in load_episodes(out / "train") if e.episode_id == "llarp-train-00003"]
    assert already.plan == ["nav(chair)"] and already.release_plan == ["nav(sink)"]
    assert oracle_success(out) == oracle_success(out, "--harder") == {"new_scenes": 1.0, "train": 1.0}


def test_generated_episodes_have_no_release_plan_field(tmp_path: Path) -> None:
    """release_plan is left out when absent, so generated shards keep their bytes."""
    out = tmp_path / "out"
    invoke("import-llarp", str(moves(tmp_path / "new_scenes.pickle", {PEAR: "pear"})), "--out", str(out))
    (episode,) = load_episodes(out / "new_scenes")
    assert b'"release_plan":["nav(black_table)"' in gzip.decompress(encode_shard([episode]))
    episode.release_plan = None
    line = gzip.decompress(encode_shard([episode]))
    assert b"release_plan" not in line
    path = tmp_path / "generated.jsonl.gz"
    path.write_bytes(encode_shard([episode]))
    assert [e.release_plan for e in read_shard(path)] == [None]


def test_a_release_plan_with_a_detour_is_kept_while_ours_is_optimal(tmp_path: Path) -> None:
    builder = ReleaseBuilder()
    pear = f"{PEAR}_:0000"
    builder.episode(
        "Put the pear in the sink.", [(f"{PEAR}.object_config.json", BLACK_TABLE)],
        {"expr_type": "AND", "quantifier": "EXISTS", "inputs": [{"name": "X", "expr_type": "pear"}], "sub_exprs": [f"on_top(X, {SINK})"]},
        [[f"robot_at({SOFA})"], [f"robot_at({BLACK_TABLE})"], [f"holding({pear})", f"robot_at({BLACK_TABLE})"],
         [f"holding({pear})", f"robot_at({SINK})"], [f"on_top({pear},{SINK})", f"robot_at({SINK})"]], {"target_object_name": "pear"})
    out = tmp_path / "out"
    code, output = invoke("import-llarp", str(builder.write(tmp_path / "new_scenes.pickle")), "--out", str(out))
    assert code == 0 and "our optimal plans 4 skills, the release's 5; 1 shorter than the release's replayed" in output
    (episode,) = load_episodes(out / "new_scenes")
    assert episode.release_plan == ["nav(sofa)", "nav(black_table)", "pick(pear)", "nav(sink)", "place(sink)"]
    assert episode.plan == ["nav(black_table)", "pick(pear)", "nav(sink)", "place(sink)"]
    assert episode.subgoals == [["robot_at black_table"], ["holding pear_1"], ["robot_at sink"], ["hand_empty", "on_top pear_1 sink"]]


def test_import_json_lists_what_was_imported_and_what_failed(tmp_path: Path) -> None:
    good = moves(tmp_path / "new_scenes.pickle", {PEAR: "pear"})
    broken = moves(tmp_path / "rephrasing.pickle", {"099_teapot": "pear"})
    result = CliRunner().invoke(cli, ["import-llarp", str(good), str(broken), "--out", str(tmp_path / "out"), "--json"])
    report = json.loads(result.stdout)
    assert result.exit_code == 1 and [item["split"] for item in report["imported"]] == ["new_scenes"]
    assert report["imported"][0]["plan_steps"] == 4 and report["failed"][0]["file"] == str(broken)
    assert "099_teapot" in report["failed"][0]["error"]
