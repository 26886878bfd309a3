"""Run directories as the report and compare read them: settings, typed records, the evaluation they add up to."""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

from langbench.runs.scores import EpisodeOutcome, Evaluation, SplitResult
from langbench.runs.runlog import read_records, read_run
from langbench.runs.spec import RunSpec
from langbench.runs.trajectory import TrajectoryRecord
from langbench.errors import LangbenchError


@dataclass
class Run:
    """One evaluation run: its directory, its spec (run.json) and every finished record (the first play of each episode)."""

    directory: Path
    spec: RunSpec
    records: list[TrajectoryRecord] = field(default_factory=list)

    @property
    def name(self) -> str:
        """What the run is called on every page: the model or agent, the directory, and whether a user's agent was sealed."""
        sealing = {True: ", sealed", False: ", not sealed", None: ""}[self.spec.sealed]
        return f"{self.spec.name} ({self.directory.name}{sealing})"

    def by_key(self) -> dict[tuple[str, str], TrajectoryRecord]:
        """Records by (split, episode id)."""
        return {(r.split, r.episode_id): r for r in self.records}

    def evaluation(self) -> Evaluation:
        """The same per-split and aggregate figures evaluate printed, from the records."""
        evaluation = Evaluation(privileged=self.spec.privileged, sealed=self.spec.sealed)
        for record in self.records:
            evaluation.splits.setdefault(record.split, SplitResult()).outcomes.append(EpisodeOutcome.of(record))
        return evaluation


def load_run(directory: Path) -> Run:
    """A run directory; repeats past the first play of an episode are left out. Errors are one line naming the file."""
    spec = read_run(directory).spec
    records = [r for r in read_records(directory) if r.repeat == 0]
    if not records:
        raise LangbenchError("the run holds no finished episode", directory)
    return Run(directory, spec, records)
