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
