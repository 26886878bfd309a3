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
    episodes: int = 0
    checks: dict[str, CheckTally] = field(default_factory=dict)
    release_defects: dict[str, DefectTally] = field(default_factory=dict)  # imports only; not part of `ok`

    @property
    def ok(self) -> bool:
        return all(tally.failed == 0 for tally in self.checks.values())

    def tally(self, name: str) -> CheckTally:
        return self.checks.setdefault(name, CheckTally())

    def defect(self, name: str) -> DefectTally:
        return self.release_defects.setdefault(name, DefectTally())

    def to_json(self) -> dict[str, Any]:
        result = {
            "ok": self.ok,
            "episodes": self.episodes,
            "checks": {name: vars(tally) for name, tally in sorted(self.checks.items())},
        }
        if self.release_defects:
            result["release_defects"] = {name: {"checked": tally.checked, "failed": len(tally.episodes), "episodes": tally.episodes}
                                         for name, tally in sorted(self.release_defects.items())}
        return result
