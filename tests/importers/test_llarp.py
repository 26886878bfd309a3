"""import-llarp: release-format files become splits that validate and stats accept, named by content."""

from __future__ import annotations

import json
from pathlib import Path

import pytest
from click.testing import CliRunner

from langbench.cli import cli
from langbench.logic import And, Atom, Exists, ForAll, Not, from_json
from tests.importers.release_format import BLACK_TABLE, FRIDGE, SINK, SOFA, ReleaseBuilder, move, shared_seed
from tests.validate.helpers import load_episodes

RELEASE_SAMPLE = shared_seed("llarp_official_new_scenes.pickle")
PEAR, PEAR_1 = "016_pear.object_config.json", "016_pear_:0000"
APPLE = "013_apple.object_config.json"
OBJECTS = [("016_pear", "pear"), ("032_knife", "knife"), ("029_plate", "plate")]


def invoke(*args: str) -> tuple[int, str]:
    result = CliRunner().invoke(cli, list(args), catch_exceptions=False)
    return result.exit_code, result.output


def everyday_file(path: Path) -> Path:
    builder = ReleaseBuilder()
    move(builder, PEAR, PEAR_1, "pear", BLACK_TABLE, SINK)
    builder.episode("Shut the fridge door for me.", [], {"expr_type": "AND", "sub_exprs": [f"closed_fridge({FRIDGE})"]},
                    [[f"robot_at({FRIDGE})"], [f"closed_fridge({FRIDGE})", f"robot_at({FRIDGE})"]], {},
                    start_preds=[f"opened_fridge({FRIDGE})"])
    builder.episode(  # the release places on a neighbouring surface without a navigation first
        "Get the pear off the sink.", [(PEAR, SINK)],
        {"expr_type": "AND", "sub_exprs": ["not_holding()", {"expr_type": "NAND", "quantifier": "EXISTS",
         "inputs": [{"name": "X", "expr_type": "pear"}], "sub_exprs": [f"on_top(X, {SINK})"]}]},
        [[f"robot_at({SINK})"], [f"holding({PEAR_1})", f"robot_at({SINK})"], [f"on_top({PEAR_1},{BLACK_TABLE})", f"robot_at({SINK})"]],
        {"target_object_name": "pear", "target_receptacle_name": SINK},
    )
    return builder.write(path)


def three_moves_file(path: Path) -> Path:
    """3-object moves, in a file named the way the release names them: multiple_objects."""
    builder = ReleaseBuilder()
    for _ in range(2):
        states, placed = [], []
        for asset, _category in OBJECTS:
            instance = f"{asset}_:0000"
            states += [[*placed, f"robot_at({BLACK_TABLE})"], [*placed, f"holding({instance})", f"robot_at({BLACK_TABLE})"],
                       [*placed, f"holding({instance})", f"robot_at({SOFA})"]]
            placed.append(f"on_top({instance},{SOFA})")
            states.append([*placed, f"robot_at({SOFA})"])
        builder.episode(
            "Bring the pear, the knife and the plate to the sofa.",
            [(f"{asset}.object_config.json", BLACK_TABLE) for asset, _ in OBJECTS],
            {"expr_type": "AND", "quantifier": "EXISTS",
             "inputs": [{"name": v, "expr_type": c} for v, (_, c) in zip("XYZ", OBJECTS)],
             "sub_exprs": [f"on_top({v}, {SOFA})" for v in "XYZ"] + ["not_holding()"]},
            states, {f"object{i}": c for i, (_, c) in enumerate(OBJECTS, start=1)},
        )
    return builder.write(path)


def all_of_file(path: Path) -> Path:
    """'All the apples' goals, in a file named the way the release names them: multiple_rearrangements."""
    builder = ReleaseBuilder()
    apples = ["013_apple_:0000", "013_apple_:0001"]
    states, placed = [], []
    for apple in apples:
        states += [[*placed, f"robot_at({SINK})"], [*placed, f"holding({apple})", f"robot_at({SINK})"],
                   [*placed, f"holding({apple})", f"robot_at({SOFA})"]]
        placed.append(f"on_top({apple},{SOFA})")
        states.append([*placed, f"robot_at({SOFA})"])
    builder.episode("Every apple belongs on the sofa.", [(APPLE, SINK), (APPLE, SINK)],
                    {"expr_type": "AND", "quantifier": "FORALL", "inputs": [{"name": "X", "expr_type": "apple"}],
                     "sub_exprs": [f"on_top(X, {SOFA})"]}, states, {"target_object_name": "apple"})
    return builder.write(path)


def test_files_become_splits_named_by_content_that_validate(tmp_path: Path) -> None:
    files = [everyday_file(tmp_path / "release_new_scenes.pickle"), three_moves_file(tmp_path / "multiple_objects.pickle"),
             all_of_file(tmp_path / "multiple_rearrangements.pickle")]
    out = tmp_path / "imported"
    code, output = invoke("import-llarp", *map(str, files), "--out", str(out))
    assert code == 0, output
    assert "new_scenes: 3 episodes" in output and "named by file name" in output
    assert "multiple_rearrangements: 2 episodes" in output and "multiple_objects: 1 episodes" in output
    code, output = invoke("validate", str(out), "--json")
    report = json.loads(output)
    assert code == 0 and report["ok"] and report["episodes"] == 6
    assert report["checks"]["plan_replay"]["passed"] == 6 and report["checks"]["entities"]["passed"] == 6
    code, output = invoke("stats", str(out), "--json")
    assert code == 0 and sorted(json.loads(output)["splits"]) == ["multiple_objects", "multiple_rearrangements", "new_scenes"]
    assert json.loads((out / "multiple_rearrangements" / "llarp_import.json").read_text())["mapped_by"] == "content"


def test_episode_fields_follow_the_release(tmp_path: Path) -> None:
    out = tmp_path / "imported"
    invoke("import-llarp", str(everyday_file(tmp_path / "new_scenes.pickle")), str(all_of_file(tmp_path / "multiple_rearrangements.pickle")), "--out", str(out))
    moved, fridge, removal = load_episodes(out / "new_scenes")
    pear = moved.objects[0]
    assert (pear.id, pear.category, pear.receptacle) == ("pear_1", "pear", "black_table")
    assert pear.position == (0.0, 2.0, 0.9) and pear.orientation == (0.0, 0.0, 0.0, 1.0)  # y-up (0, 0.9, -2) -> z-up
    assert moved.house_id == "replicacad/v3_sc9_test_00" and moved.binding["target_receptacle_name"] == "sink"
    assert from_json(moved.goal) == Exists("?x", "pear", And((Atom("on_top", ("?x", "sink")), Atom("hand_empty", ()))))
    assert moved.plan == ["nav(black_table)", "pick(pear)", "nav(sink)", "place(sink)"]
    assert {r.name: r.opened for r in fridge.receptacles}["fridge"] and fridge.plan == ["nav(fridge)", "close(fridge)"]
    assert isinstance(from_json(removal.goal).children[1], Not)
    # ours: the optimal plan, off the sink to the first receptacle; the release's kept as it gave it, placing from afar
    assert removal.plan == ["nav(sink)", "pick(pear)", "nav(chair)", "place(chair)"]
    assert removal.release_plan == ["nav(sink)", "pick(pear)", "place(black_table)"]
    assert moved.release_plan == moved.plan and removal.subgoals[-1] == ["hand_empty", "on_top pear_1 chair"]
    details = json.loads((out / "new_scenes" / "llarp_import.json").read_text())["episode_details"]
    assert [(d["release_plan_length"], d["release_replayed_length"], d["plan_length"]) for d in details] == [(4, 4, 4), (2, 2, 2), (3, 4, 4)]
    (every,) = load_episodes(out / "multiple_objects")
    assert [o.id for o in every.objects[:2]] == ["apple_1", "apple_2"]
    assert from_json(every.goal) == ForAll("?x", "apple", And((Atom("on_top", ("?x", "sofa")),)))


def test_file_whose_dataset_cannot_be_told_needs_split(tmp_path: Path) -> None:
    path = everyday_file(tmp_path / "episodes.pickle")
    code, output = invoke("import-llarp", str(path), "--out", str(tmp_path / "a"))
    assert code == 2 and "pass --split" in output
    code, output = invoke("import-llarp", str(path), "--out", str(tmp_path / "b"), "--split", "context")
    assert code == 0 and (tmp_path / "b" / "context" / "manifest.json").exists()


@pytest.mark.skipif(not RELEASE_SAMPLE.exists(), reason="the release sample lives outside the repository")
def test_the_real_release_sample_imports_and_validates(tmp_path: Path) -> None:
    out = tmp_path / "release"
    code, output = invoke("import-llarp", str(RELEASE_SAMPLE), "--out", str(out))
    assert code == 0 and output.startswith("new_scenes: 100 episodes")
    code, output = invoke("validate", str(out), "--replan", "--json")
    report = json.loads(output)
    assert code == 0 and report["ok"] and report["checks"]["plan_replay"] == {"passed": 100, "failed": 0, "examples": []}
    assert report["checks"]["optimal_plan"]["passed"] == 100
    assert {name: tally["failed"] for name, tally in report["release_defects"].items()} == {
        "release_goal_false_at_start": 0, "release_plan_reaches_goal": 0}
    episodes = load_episodes(out / "new_scenes")
    assert sum({r.name: r.opened for r in e.receptacles}["fridge"] for e in episodes) == 5
    assert all(len(e.objects) == 35 for e in episodes)
    details = json.loads((out / "new_scenes" / "llarp_import.json").read_text())["episode_details"]
    assert all(d["plan_length"] <= d["release_replayed_length"] for d in details)
    assert sum(d["plan_length"] < d["release_replayed_length"] for d in details) == 39
    code, output = invoke("evaluate", "--agent", "oracle", "--data", str(out), "--json")
    assert code == 0 and json.loads(output)["splits"]["new_scenes"]["success_rate"] == 1.0
