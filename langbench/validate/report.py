"""The validation report: per check, how many passed and failed, and a few failing examples."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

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
class DefectTally:
    """A check of imported data's own quality: every failing episode is kept, for an audit of the source."""

    checked: int = 0
    episodes: list[str] = field(default_factory=list)

    def record(self, ok: bool, example: str) -> None:
        self.checked += 1
        if not ok:
            self.episodes.append(example)


@dataclass
class ValidationReport:
    """What validate found: per check a tally, and what it could not read (a damaged shard, reported once)."""

    episodes: int = 0  # episodes read and checked
    episodes_listed: int = 0  # episodes the manifests list
    checks: dict[str, CheckTally] = field(default_factory=dict)
    release_defects: dict[str, DefectTally] = field(default_factory=dict)  # imports only; not part of `ok`
    damaged: list[str] = field(default_factory=list)  # split/shard files that could not be read whole
    left_out: dict[str, list[str]] = field(default_factory=dict)  # check -> splits it was not run on: it needs a damaged shard

    @property
    def ok(self) -> bool:
        return all(tally.failed == 0 for tally in self.checks.values())

    def tally(self, name: str) -> CheckTally:
        return self.checks.setdefault(name, CheckTally())

    def defect(self, name: str) -> DefectTally:
        return self.release_defects.setdefault(name, DefectTally())

    def damage(self, shard: str) -> None:
        """A shard that could not be read whole: the checks that need all of its split are then left out."""
        self.damaged.append(shard)

    def leave_out(self, name: str, split: str) -> None:
        """Check `name` was not run on `split`: it needs every episode, and a damaged shard hides some."""
        splits = self.left_out.setdefault(name, [])
        if split not in splits:
            splits.append(split)

    def summary_lines(self) -> list[str]:
        """The verdict, how many of the listed episodes were read, and what a damaged shard kept from being checked."""
        read = f"{self.episodes}" if self.episodes == self.episodes_listed else f"{self.episodes} of {self.episodes_listed}"
        damaged = f" ({len(self.damaged)} damaged shard{'s' * (len(self.damaged) != 1)} not read whole)" if self.damaged else ""
        lines = [f"{'OK' if self.ok else 'FAILED'}: {read} episodes checked{damaged}"]
        lines += [f"left out: {name} for {', '.join(splits)} (needs the damaged shard)" for name, splits in sorted(self.left_out.items())]
        return lines

    def to_json(self) -> dict[str, Any]:
        result = {
            "ok": self.ok,
            "episodes": self.episodes,
            "episodes_listed": self.episodes_listed,
            "damaged_shards": self.damaged,
            "left_out": dict(sorted(self.left_out.items())),
            "checks": {name: vars(tally) for name, tally in sorted(self.checks.items())},
        }
        if self.release_defects:
            result["release_defects"] = {name: {"checked": tally.checked, "failed": len(tally.episodes), "episodes": tally.episodes}
                                         for name, tally in sorted(self.release_defects.items())}
        return result
