"""Multiple objects ("all the X") episodes record how many X their goal covers; evaluate and stats report by that count."""

from __future__ import annotations

import json
from pathlib import Path

from click.testing import CliRunner

from langbench.cli import cli
from langbench.env.dataset import EpisodeStore
from langbench.world import load_catalogue


def test_the_instance_count_of_every_all_x_episode_matches_its_scene(all_x_root: Path) -> None:
    catalogue = load_catalogue()
    counts = []
    for episode in EpisodeStore([all_x_root / "multiple_objects"]):
        category = episode.binding["object"]
        in_scene = sum(catalogue.is_a(obj.category, category) for obj in episode.objects)
        assert episode.goal_instances == in_scene, episode.episode_id
        assert episode.goal_pddl.startswith(f"(forall (?x - {category})")
        counts.append(in_scene)
    assert set(counts) == {1, 2}  # the paper's 1-2 instances, both present


def test_episodes_without_an_all_x_goal_record_no_count(env_episodes) -> None:  # type: ignore[no-untyped-def]
    assert all(episode.goal_instances is None for episode in env_episodes)
    assert all('"goal_instances"' not in episode.model_dump_json() for episode in env_episodes)


def test_evaluate_reports_success_by_instance_count(all_x_root: Path) -> None:
    episodes = list(EpisodeStore([all_x_root / "multiple_objects"]))
    result = CliRunner().invoke(cli, ["evaluate", "--agent", "oracle", "--data", str(all_x_root), "--json"], catch_exceptions=False)
    assert result.exit_code == 0, result.output
    split = json.loads(result.output)["splits"]["multiple_objects"]
    expected = {str(n): sum(e.goal_instances == n for e in episodes) for n in (1, 2)}
    assert {count: group["episodes"] for count, group in split["by_instances"].items()} == expected
    assert all(group["success_rate"] == 1.0 for group in split["by_instances"].values())
    table = CliRunner().invoke(cli, ["evaluate", "--agent", "random", "--data", str(all_x_root)], catch_exceptions=False).output
    rows = {line.split()[0] + " " + line.split()[1]: line for line in table.splitlines() if "instance" in line and line.startswith("    ")}
    assert set(rows) == {"1 instance", "2 instances"}
    assert rows["1 instance"].split()[-1] == str(expected["1"]) and rows["2 instances"].split()[-1] == str(expected["2"])


def test_stats_shows_the_share_of_each_instance_count(all_x_root: Path) -> None:
    episodes = list(EpisodeStore([all_x_root / "multiple_objects"]))
    shares = {str(n): round(sum(e.goal_instances == n for e in episodes) / len(episodes), 4) for n in (1, 2)}
    report = json.loads(CliRunner().invoke(cli, ["stats", str(all_x_root), "--json"], catch_exceptions=False).output)
    assert report["splits"]["multiple_objects"]["instance_shares"] == shares
    table = CliRunner().invoke(cli, ["stats", str(all_x_root)], catch_exceptions=False).output
    assert f"all-X episodes by instances: 1 {100 * shares['1']:.0f}%, 2 {100 * shares['2']:.0f}%" in table
