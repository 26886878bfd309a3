"""Two runs over the same episodes, side by side: success rates, their paired difference and its significance.

Per split and for Total: both success rates, the difference A - B with a paired bootstrap 95%
confidence interval (episodes resampled with replacement, the same episodes for both runs; Total
resamples within each of its splits and averages the split differences, as Total averages split
rates), and McNemar's exact p-value: under the null that the two runs are equally good, each episode
that exactly one run solved is a fair coin, so p = min(1, 2 P[Binomial(n01 + n10, 1/2) <= min(n01, n10)]):
scipy's two-sided binomial test (Total pools the discordant episodes of its splits). Clean success (a
success that moved nothing the goal does not name, runs/scores.py) is compared the same way beside it.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from collections.abc import Callable
from typing import Any

import numpy as np
from scipy.stats import binomtest

from langbench.runs.scores import TOTAL, evaluation_splits
from langbench.runs.trajectory import TrajectoryRecord
from langbench.errors import LangbenchError
from langbench.episodes.splits import split_order
from langbench.report.runs import Run

RESAMPLES = 10_000
LEVEL = 0.95


def mcnemar_exact(only_a: int, only_b: int) -> float:
    """The two-sided exact McNemar p-value from the two discordant counts: scipy's binomial test; 1 with none."""
    discordant = only_a + only_b
    return float(binomtest(only_a, discordant, 0.5).pvalue) if discordant else 1.0


def paired_bootstrap(groups: list[tuple[np.ndarray, np.ndarray]], rng: np.random.Generator, resamples: int = RESAMPLES,
                     level: float = LEVEL) -> tuple[float, float]:
    """Percentile interval of mean-over-groups(mean(a) - mean(b)), resampling episodes within each group, paired."""
    total = np.zeros(resamples)
    for a, b in groups:
        differences = a.astype(float) - b.astype(float)
        picks = rng.integers(len(differences), size=(resamples, len(differences)))
        total += differences[picks].mean(axis=1)
    total /= len(groups)
    low, high = np.quantile(total, [(1 - level) / 2, (1 + level) / 2])
    return float(low), float(high)


@dataclass
class Row:
    """One split (or Total) of a comparison."""

    name: str
    episodes: int
    success_a: float
    success_b: float
    interval: tuple[float, float]
    p_value: float
    only_a: list[str] = field(default_factory=list)  # episode ids solved by A alone
    only_b: list[str] = field(default_factory=list)

    @property
    def difference(self) -> float:
        return self.success_a - self.success_b

    def to_json(self) -> dict[str, Any]:
        return {"episodes": self.episodes, "success_a": round(self.success_a, 4), "success_b": round(self.success_b, 4),
                "difference": round(self.difference, 4), "ci95": [round(x, 4) for x in self.interval],
                "mcnemar_p": round(self.p_value, 6), "only_a": self.only_a, "only_b": self.only_b}


@dataclass
class Comparison:
    a: str
    b: str
    rows: list[Row]
    clean_rows: list[Row] = field(default_factory=list)  # the same for clean success

    def to_json(self) -> dict[str, Any]:
        return {"a": self.a, "b": self.b, "splits": {row.name: row.to_json() for row in self.rows},
                "clean_splits": {row.name: row.to_json() for row in self.clean_rows}}

    def table(self) -> str:
        lines = [f"A: {self.a}", f"B: {self.b}"]
        for title, rows in (("success", self.rows), ("clean success (nothing the goal does not name moved)", self.clean_rows)):
            lines += ["", title,
                      f"{'dataset':<28}{'episodes':>9}{'A':>8}{'B':>8}{'A - B':>8}{'95% CI (bootstrap)':>22}{'McNemar p':>11}{'only A':>8}{'only B':>8}"]
            for row in rows:
                low, high = row.interval
                lines.append(f"{row.name:<28}{row.episodes:>9}{100 * row.success_a:>7.1f}%{100 * row.success_b:>7.1f}%"
                             f"{100 * row.difference:>+7.1f}%{f'[{100 * low:+.1f}, {100 * high:+.1f}]':>22}{row.p_value:>11.3g}"
                             f"{len(row.only_a):>8}{len(row.only_b):>8}")
        lines.append("")
        lines.append("episodes exactly one run solved:")
        for row in self.rows:
            if row.name != TOTAL:
                lines += [f"  {row.name}: A only {episode}" for episode in row.only_a]
                lines += [f"  {row.name}: B only {episode}" for episode in row.only_b]
        return "\n".join(lines)


def compare_runs(a: Run, b: Run, seed: int = 0) -> Comparison:
    """The comparison of two runs; runs over different episodes are refused in one line."""
    records_a, records_b = a.by_key(), b.by_key()
    if records_a.keys() != records_b.keys():
        missing = sorted(records_a.keys() ^ records_b.keys())
        split, episode = missing[0]
        holder = a if (split, episode) in records_a else b
        raise LangbenchError(f"the runs are over different episodes ({len(records_a)} and {len(records_b)}; {split}/{episode} is only in "
                             f"{holder.directory}): compare needs two runs over the same episodes")
    rng = np.random.default_rng(seed)
    order = {split: i for i, split in enumerate(split_order())}
    keys = sorted(records_a, key=lambda k: (order.get(k[0], len(order)), k))
    success = _rows(records_a, records_b, keys, lambda r: r.success, rng)
    clean = _rows(records_a, records_b, keys, lambda r: r.success and not r.disturbed, rng)
    return Comparison(a.name, b.name, success, clean)


def _rows(records_a: dict[tuple[str, str], TrajectoryRecord], records_b: dict[tuple[str, str], TrajectoryRecord],
          keys: list[tuple[str, str]], solved: Callable[[TrajectoryRecord], bool], rng: np.random.Generator) -> list[Row]:
    """Per split, then Total: the paired comparison of whether each episode was `solved` in A and in B."""
    splits: dict[str, list[tuple[str, bool, bool]]] = {}
    for key in keys:
        splits.setdefault(key[0], []).append((key[1], solved(records_a[key]), solved(records_b[key])))
    rows, groups, discordant = [], [], [0, 0]
    for name, pairs in splits.items():
        sa, sb = np.array([p[1] for p in pairs]), np.array([p[2] for p in pairs])
        only_a = [p[0] for p in pairs if p[1] and not p[2]]
        only_b = [p[0] for p in pairs if p[2] and not p[1]]
        rows.append(Row(name, len(pairs), float(sa.mean()), float(sb.mean()), paired_bootstrap([(sa, sb)], rng),
                        mcnemar_exact(len(only_a), len(only_b)), only_a, only_b))
        if name in evaluation_splits():
            groups.append((sa, sb))
            discordant[0] += len(only_a)
            discordant[1] += len(only_b)
    if groups:
        total = Row(TOTAL, sum(len(g[0]) for g in groups), float(np.mean([g[0].mean() for g in groups])),
                    float(np.mean([g[1].mean() for g in groups])), paired_bootstrap(groups, rng), mcnemar_exact(*discordant))
        total.only_a = [episode for row in rows if row.name in evaluation_splits() for episode in row.only_a]
        total.only_b = [episode for row in rows if row.name in evaluation_splits() for episode in row.only_b]
        rows.append(total)
    return rows
