"""Run directories as the report and compare read them: settings, typed records, the evaluation they add up to."""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from langbench.env.evaluate import EpisodeOutcome, Evaluation, SplitResult
from langbench.env.runlog import read_records, read_settings
from langbench.env.trajectory import TrajectoryRecord
from langbench.errors import LangbenchError


@dataclass
class Run:
    """One evaluation run: its directory, run.json and every finished record (the first play of each episode)."""

    directory: Path
    settings: dict[str, Any]
    records: list[TrajectoryRecord] = field(default_factory=list)

    @property
    def name(self) -> str:
        """What the run is called in tables: the model for a language-model run, else the agent, and the directory."""
        agent = self.settings.get("model") or self.settings.get("agent", "?")
        return f"{agent} ({self.directory.name})"

    def by_key(self) -> dict[tuple[str, str], TrajectoryRecord]:
        """Records by (split, episode id)."""
        return {(r.split, r.episode_id): r for r in self.records}

    def evaluation(self) -> Evaluation:
        """The same per-split and aggregate figures evaluate printed, from the records."""
        evaluation = Evaluation(privileged=bool(self.settings.get("privileged", False)))
        for record in self.records:
            evaluation.splits.setdefault(record.split, SplitResult()).outcomes.append(EpisodeOutcome.of(record))
        return evaluation


def load_run(directory: Path) -> Run:
    """A run directory; repeats past the first play of an episode are left out. Errors are one line naming the file."""
    settings = read_settings(directory)
    records = [r for r in read_records(directory) if r.repeat == 0]
    if not records:
        raise LangbenchError("the run holds no finished episode", directory)
    return Run(directory, settings, records)
