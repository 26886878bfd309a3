"""Run directories as the report and compare read them: settings, typed records, the evaluation they add up to."""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from langbench.runs.evaluate import EpisodeOutcome, Evaluation, SplitResult
from langbench.runs.runlog import read_records, read_settings
from langbench.runs.trajectory import TrajectoryRecord
from langbench.errors import LangbenchError


@dataclass
class Run:
    """One evaluation run: its directory, run.json and every finished record (the first play of each episode)."""

    directory: Path
    settings: dict[str, Any]
    records: list[TrajectoryRecord] = field(default_factory=list)

    @property
    def sealed(self) -> bool | None:
        """Whether a user's agent ran sealed (run.json's `sealed`; a run from before sealing was not); None for langbench's own."""
        sealed = self.settings.get("sealed")
        if isinstance(sealed, bool):
            return sealed
        agent = str(self.settings.get("agent", ""))
        return False if "sealed" not in self.settings and ":" in agent and not agent.startswith("langbench.") else None

    @property
    def name(self) -> str:
        """What the run is called on every page: the model or agent, the directory, and whether a user's agent was sealed."""
        agent = self.settings.get("model") or self.settings.get("agent", "?")
        sealing = {True: ", sealed", False: ", not sealed", None: ""}[self.sealed]
        return f"{agent} ({self.directory.name}{sealing})"

    def by_key(self) -> dict[tuple[str, str], TrajectoryRecord]:
        """Records by (split, episode id)."""
        return {(r.split, r.episode_id): r for r in self.records}

    def evaluation(self) -> Evaluation:
        """The same per-split and aggregate figures evaluate printed, from the records."""
        evaluation = Evaluation(privileged=bool(self.settings.get("privileged", False)), sealed=self.sealed)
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
