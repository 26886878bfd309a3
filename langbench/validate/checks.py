"""The validation checks; each episode passes or fails each check, failures keep a few examples."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from langbench.episodes import Episode, read_manifest, read_shard
from langbench.episodes.shards import sha256_file
from langbench.episodes.symbolic import episode_goal, episode_symbols, initial_facts, type_members
from langbench.errors import LangbenchError
from langbench.logic import evaluate
from langbench.planning.solve import MAX_STEPS, replay
from langbench.world import Catalogue, load_catalogue

MAX_EXAMPLES = 5


@dataclass
class CheckTally:
    passed: int = 0
    failed: int = 0
    examples: list[str] = field(default_factory=list)

    def record(self, ok: bool, example: str) -> None:
        if ok:
            self.passed += 1
            return
        self.failed += 1
        if len(self.examples) < MAX_EXAMPLES:
            self.examples.append(example)


@dataclass
class ValidationReport:
    episodes: int = 0
    checks: dict[str, CheckTally] = field(default_factory=dict)

    @property
    def ok(self) -> bool:
        return all(tally.failed == 0 for tally in self.checks.values())

    def tally(self, name: str) -> CheckTally:
        return self.checks.setdefault(name, CheckTally())

    def to_json(self) -> dict[str, Any]:
        return {
            "ok": self.ok,
            "episodes": self.episodes,
            "checks": {name: vars(tally) for name, tally in sorted(self.checks.items())},
        }


def check_plan(episode: Episode, catalogue: Catalogue) -> str | None:
    """None when the goal is false at the start and true after the stored plan; else what is wrong."""
    goal = episode_goal(episode)
    members = type_members(episode, catalogue)
    initial = initial_facts(episode)
    if evaluate(goal, initial, members):
        return "goal already true at the start"
    if len(episode.plan) > MAX_STEPS:
        return f"plan has {len(episode.plan)} steps, more than {MAX_STEPS}"
    states = replay(tuple(episode.plan), initial, episode_symbols(episode))
    if states is None:
        return "plan contains an invalid skill"
    if not evaluate(goal, states[-1], members):
        return "goal false after the plan"
    return None


EpisodeCheck = Callable[[Episode, Catalogue], "str | None"]
EPISODE_CHECKS: dict[str, EpisodeCheck] = {"plan_replay": check_plan}


def validate_dataset(directory: Path, catalogue: Catalogue | None = None) -> ValidationReport:
    """Run every check over every shard the manifest lists; a missing manifest is a LangbenchError."""
    catalogue = catalogue or load_catalogue()
    manifest = read_manifest(directory)
    report = ValidationReport()
    for shard in manifest.shards:
        path = directory / shard.file
        checksum = report.tally("checksum")
        if not path.exists():
            checksum.record(False, f"{shard.file}: missing")
            continue
        if sha256_file(path) != shard.sha256:
            checksum.record(False, f"{shard.file}: sha256 differs from the manifest")
            continue
        checksum.record(True, shard.file)
        schema = report.tally("schema")
        count = 0
        try:
            for episode in read_shard(path):
                count += 1
                schema.record(True, episode.episode_id)
                for name, check in EPISODE_CHECKS.items():
                    problem = check(episode, catalogue)
                    report.tally(name).record(problem is None, f"{episode.episode_id}: {problem}")
        except LangbenchError as exc:
            schema.record(False, str(exc))
        report.episodes += count
        report.tally("episode_count").record(count == shard.episodes, f"{shard.file}: {count} episodes, manifest says {shard.episodes}")
    return report
