"""The paper's metrics with standard errors, from the outcome of every play (runs/loop.py plays them).

Success rate per split; efficiency 1 - n/budget averaged over episodes (n = the budget on failure, so a
failed episode scores 0; the budget is the skill table's, 32 for the paper's, as each record says); the Paraphrastic Robustness and Behavior Generalization
aggregates are the unweighted means over the member splits present, and Total the mean over the
nine evaluation datasets present, train and new_scenes excluded (paper, Tables 1 and 5); which split
counts in which aggregate is data (data/splits.yaml, `aggregate:`). Standard
errors are over episodes (each episode's mean over its repeats); with repeats (`--repeats K`, any agent)
a split also reports the standard error over the K repeat means, as the paper's ± does. An
aggregate's standard error is that of a mean of independent split means.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from langbench.domain import DOMAIN
from langbench.episodes.splits import Aggregate, aggregate_members, split_order
from langbench.runs.trajectory import FailureLabel, TrajectoryRecord

TOTAL = "total"
TITLES = {Aggregate.PARAPHRASTIC_ROBUSTNESS.value: "Paraphrastic Robustness", Aggregate.BEHAVIOR_GENERALIZATION.value: "Behavior Generalization", TOTAL: "Total"}
LEGEND = (
    "success: episodes whose goal held, in %; se: the standard error over episodes of the column before.\n"
    f"efficiency: the paper's 1 - steps/{DOMAIN.budget} for a success (another skill table: its budget), 0 for a failure, averaged over episodes.\n"
    "k/n sets: the aggregate is the mean over the k of its n datasets present in --data.\n"
    "N instances: \"all the X\" episodes whose goal covers N objects; with one, the standard variant ends as soon as\n"
    "it is moved, so only --harder (success needs STOP) tests \"all\" whole.\n"
    "clean: successes that also left every object the goal does not name on the receptacle it started on, in %\n"
    "(carrying everything to the one receptacle named is a success of the paper's protocol, never a clean one)."
)


SEALED = {True: "sealed: the agent ran in its own namespaces and saw neither the dataset nor the evaluator.",
          False: "not sealed: the agent ran as our user beside the evaluator and could have read the dataset (--sealed requires it)."}


def aggregates() -> dict[str, tuple[str, ...]]:
    """Each aggregate's name with its member splits, as data/splits.yaml says; Total is every member of one."""
    return {aggregate.value: members for aggregate, members in aggregate_members().items()}


def evaluation_splits() -> tuple[str, ...]:
    """The splits Total averages over (the paper's nine): those that count in an aggregate."""
    return tuple(split for members in aggregates().values() for split in members)


def separate_splits() -> tuple[str, ...]:
    """The splits reported on their own rows, counted in no aggregate (train and new_scenes), in file order."""
    counted = set(evaluation_splits())
    return tuple(split for split in split_order() if split not in counted)


def standard_error(values: Sequence[float]) -> float:
    """The standard error of the mean of `values` (0 for fewer than two)."""
    return float(np.std(values, ddof=1) / math.sqrt(len(values))) if len(values) > 1 else 0.0


@dataclass(frozen=True)
class EpisodeOutcome:
    """How one episode ended, with what a language-model agent spent on it."""

    episode_id: str
    success: bool
    steps: int
    format_errors: int = 0
    prompt_tokens: int = 0
    completion_tokens: int = 0
    gave_up: str | None = None  # why the episode was abandoned (e.g. the server failed K times), else None
    label: FailureLabel | None = None  # why it failed (runs/failures.py); None for a success
    disturbed: bool = False  # it ended with an object the goal does not name off its starting receptacle
    instances: int | None = None  # "all the X" episodes: how many X the goal covers (the episode's goal_instances)
    repeat: int = 0  # which play of the episode this is (--repeats)
    requests: int = 0  # replies the agent asked for, and how many of them came from the reply cache
    cached: int = 0
    budget: int = DOMAIN.budget  # of the skill table the episode was played under

    @classmethod
    def of(cls, record: TrajectoryRecord) -> EpisodeOutcome:
        """The score of one trajectory record (fresh or read back from a log)."""
        requests = record.requests or []
        return cls(record.episode_id, record.success, record.steps_taken, record.format_errors, record.prompt_tokens,
                   record.completion_tokens, record.gave_up, record.label, bool(record.disturbed), record.goal_instances,
                   record.repeat, len(requests), sum(r.cached for r in requests), record.budget or DOMAIN.budget)

    @property
    def efficiency(self) -> float:
        """The paper's 1 - steps / budget; a failure counts the whole budget, so it scores 0."""
        return 1.0 - self.steps / self.budget if self.success else 0.0

    @property
    def clean_success(self) -> bool:
        """A success that moved nothing the goal does not name off its starting receptacle (issue 34)."""
        return self.success and not self.disturbed


@dataclass
class SplitResult:
    outcomes: list[EpisodeOutcome] = field(default_factory=list)

    @property
    def episodes(self) -> int:
        return len(self.outcomes)

    @property
    def repeats(self) -> int:
        return len({o.repeat for o in self.outcomes}) or 1

    def _means(self, value: Callable[[EpisodeOutcome], float], by: Callable[[EpisodeOutcome], Any]) -> list[float]:
        """The mean of `value` within each group of outcomes that `by` names (an episode, a repeat)."""
        groups: dict[Any, list[float]] = {}
        for o in self.outcomes:
            groups.setdefault(by(o), []).append(value(o))
        return [float(np.mean(values)) for values in groups.values()]

    @property
    def success_rate(self) -> float:
        return float(np.mean([o.success for o in self.outcomes])) if self.outcomes else 0.0

    @property
    def success_se(self) -> float:
        """Over episodes: the standard error of the per-episode success rates (each averaged over its repeats)."""
        return standard_error(self._means(lambda o: float(o.success), lambda o: o.episode_id))

    @property
    def clean_success_rate(self) -> float:
        return float(np.mean([o.clean_success for o in self.outcomes])) if self.outcomes else 0.0

    @property
    def clean_success_se(self) -> float:
        return standard_error(self._means(lambda o: float(o.clean_success), lambda o: o.episode_id))

    @property
    def success_se_repeats(self) -> float:
        """Over repeats: the standard error of the K per-repeat success rates."""
        return standard_error(self._means(lambda o: float(o.success), lambda o: o.repeat))

    @property
    def efficiency(self) -> float:
        return float(np.mean([o.efficiency for o in self.outcomes])) if self.outcomes else 0.0

    @property
    def efficiency_se(self) -> float:
        return standard_error(self._means(lambda o: o.efficiency, lambda o: o.episode_id))

    @property
    def efficiency_se_repeats(self) -> float:
        return standard_error(self._means(lambda o: o.efficiency, lambda o: o.repeat))

    def count(self, name: str) -> int:
        return sum(getattr(o, name) for o in self.outcomes)

    @property
    def gave_up(self) -> int:
        """Episodes abandoned because the model server kept failing."""
        return sum(o.gave_up is not None for o in self.outcomes)

    def failures(self) -> dict[str, int]:
        """Failed episodes per failure label, in the labels' order; labels no episode got are left out."""
        counts = {label: 0 for label in FailureLabel}
        for o in self.outcomes:
            if o.label is not None:
                counts[o.label] += 1
        return {label.value: count for label, count in counts.items() if count}

    @property
    def disturbed(self) -> int:
        """Episodes that ended with an object the goal does not name moved off its receptacle (they fail --harder)."""
        return sum(o.disturbed for o in self.outcomes)

    def by_instances(self) -> dict[int, "SplitResult"]:
        """The outcomes of "all the X" episodes by how many X the goal covers, in count order (empty for other splits)."""
        groups: dict[int, SplitResult] = {}
        for outcome in self.outcomes:
            if outcome.instances is not None:
                groups.setdefault(outcome.instances, SplitResult()).outcomes.append(outcome)
        return dict(sorted(groups.items()))

    def to_json(self) -> dict[str, Any]:
        """The split's figures; `episodes` counts every play (episodes x repeats)."""
        data = {
            "success_rate": round(self.success_rate, 4), "success_rate_se": round(self.success_se, 4),
            "clean_success_rate": round(self.clean_success_rate, 4), "clean_success_rate_se": round(self.clean_success_se, 4),
            "efficiency": round(self.efficiency, 4), "efficiency_se": round(self.efficiency_se, 4),
            "episodes": self.episodes, "format_errors": self.count("format_errors"),
            "prompt_tokens": self.count("prompt_tokens"), "completion_tokens": self.count("completion_tokens"),
            "gave_up": self.gave_up, "failures": self.failures(),
            "failure_shares": {label: round(count / self.episodes, 4) for label, count in self.failures().items()},
            "disturbed": self.disturbed,
            **({"by_instances": {str(count): {"success_rate": round(group.success_rate, 4), "success_rate_se": round(group.success_se, 4),
                                              "episodes": group.episodes} for count, group in groups.items()}} if (groups := self.by_instances()) else {}),
        }
        if self.count("requests") or self.repeats > 1:  # a language-model run, or any run with repeats
            data.update({"repeats": self.repeats, "success_rate_se_repeats": round(self.success_se_repeats, 4),
                         "efficiency_se_repeats": round(self.efficiency_se_repeats, 4),
                         "requests": self.count("requests"), "cached_replies": self.count("cached")})
        return data


@dataclass
class Evaluation:
    splits: dict[str, SplitResult] = field(default_factory=dict)
    privileged: bool = False  # the agent was handed the stored plan, goal and subgoals
    sealed: bool | None = None  # a user's agent ran sealed (sandbox/seal.py) or not; None: langbench's own agent, in our process
    prices: tuple[float, float] | None = None  # per million prompt and completion tokens: each split gets a cost
    run: dict[str, Any] | None = None  # what a language-model run reports besides the scores (cache, budget, requests)

    def cost(self, result: SplitResult) -> float | None:
        if self.prices is None:
            return None
        return (result.count("prompt_tokens") * self.prices[0] + result.count("completion_tokens") * self.prices[1]) / 1e6

    def members(self, name: str) -> tuple[str, ...]:
        return evaluation_splits() if name == TOTAL else aggregates()[name]

    def aggregate(self, name: str) -> dict[str, Any] | None:
        """Mean success and efficiency over the member splits present, with standard errors; None when none is."""
        members = [split for split in self.members(name) if split in self.splits]
        if not members:
            return None
        results = [self.splits[s] for s in members]

        def mean_se(errors: list[float]) -> float:
            return round(math.sqrt(sum(e * e for e in errors)) / len(errors), 4)

        return {
            "success_rate": round(float(np.mean([r.success_rate for r in results])), 4),
            "success_rate_se": mean_se([r.success_se for r in results]),
            "clean_success_rate": round(float(np.mean([r.clean_success_rate for r in results])), 4),
            "clean_success_rate_se": mean_se([r.clean_success_se for r in results]),
            "efficiency": round(float(np.mean([r.efficiency for r in results])), 4),
            "efficiency_se": mean_se([r.efficiency_se for r in results]),
            "splits": members,
        }

    def to_json(self) -> dict[str, Any]:
        splits = {name: result.to_json() for name, result in self.splits.items()}
        for name, result in self.splits.items():
            if (cost := self.cost(result)) is not None:
                splits[name]["cost"] = round(cost, 6)
        data = {
            "privileged": self.privileged,
            "sealed": self.sealed,
            "splits": splits,
            "aggregate": {name: self.aggregate(name) for name in (*aggregates(), TOTAL)},
        }
        if self.run is not None:
            data["run"] = self.run
        return data

    def table(self) -> str:
        """Train and New Scenes, then each aggregate over its splits, then Total, any other split and a legend."""
        model = any(r.count("prompt_tokens") or r.count("format_errors") or r.gave_up or r.count("requests") for r in self.splits.values())
        repeated = any(r.repeats > 1 for r in self.splits.values())
        extra = f"{'se rep':>7}" if repeated else ""
        extra += f"{'format errors':>15}{'tokens':>11}{'cached':>8}{'gave up':>9}" if model else ""
        extra += f"{'cost':>10}" if model and self.prices is not None else ""
        rows = [f"{'dataset':<30}{'success':>9}{'se':>6}{'clean':>8}{'se':>6}{'efficiency':>12}{'se':>7}{'episodes':>10}{extra}"]

        def row(label: str, summary: dict[str, Any], episodes: str, result: SplitResult | None = None) -> None:
            line = (f"{label:<30}{100 * summary['success_rate']:>8.1f}%{100 * summary['success_rate_se']:>6.1f}"
                    f"{100 * summary['clean_success_rate']:>7.1f}%{100 * summary['clean_success_rate_se']:>6.1f}"
                    f"{summary['efficiency']:>12.3f}{summary['efficiency_se']:>7.3f}{episodes:>10}")
            if repeated:
                line += f"{100 * result.success_se_repeats:>7.1f}" if result is not None else " " * 7
            if model and result is not None:
                line += (f"{result.count('format_errors'):>15}{result.count('prompt_tokens') + result.count('completion_tokens'):>11}"
                         f"{result.count('cached'):>8}{result.gave_up:>9}")
                cost = self.cost(result)
                line += f"{cost:>10.4f}" if cost is not None else ""
            rows.append(line)

        for name in separate_splits():
            if name in self.splits:
                result = self.splits[name]
                row(name, result.to_json(), str(result.episodes), result)
        for name in (*aggregates(), TOTAL):
            summary = self.aggregate(name)
            if summary is None:
                continue
            row(TITLES[name], summary, f"{len(summary['splits'])}/{len(self.members(name))} sets")
            for split in summary["splits"] if name != TOTAL else ():
                result = self.splits[split]
                row(f"  {split}", result.to_json(), str(result.episodes), result)
                for count, group in result.by_instances().items():
                    row(f"    {count} instance{'s' if count != 1 else ''}", group.to_json(), str(group.episodes))
        grouped = set(separate_splits()).union(evaluation_splits())
        for name, result in self.splits.items():
            if name not in grouped:
                row(name, result.to_json(), str(result.episodes), result)
        disturbed = {name: result.disturbed for name, result in self.splits.items() if result.disturbed}
        if disturbed:
            rows.append("disturbed (ended with an object the goal does not name moved; fails --harder): "
                        + ", ".join(f"{name} {count}" for name, count in disturbed.items()))
        if self.privileged:
            rows.append("privileged: the agent was handed the stored plan, goal and subgoals.")
        if self.sealed is not None:
            rows.append(SEALED[self.sealed])
        legend = [LEGEND]
        if repeated:
            legend.append("se rep: the standard error of the success rate over the repeats' means; episodes counts every repeat.")
        if model:
            legend.append("cached: replies read from the reply cache (--cache) rather than asked again"
                          + ("; cost: at --price-input/--price-output per million tokens." if self.prices is not None else "."))
        return "\n".join([*rows, "", *legend, *self.failure_table()])

    def failure_table(self) -> list[str]:
        """Per split, the share of its episodes that failed with each label (only labels some episode got)."""
        counts = {name: result.failures() for name, result in self.splits.items()}
        labels = [label.value for label in FailureLabel if any(label.value in c for c in counts.values())]
        if not labels:
            return []
        width = max(len(label) for label in labels) + 2
        rows = ["", "why episodes failed, in % of the split's episodes (langbench report shows each one):",
                f"{'dataset':<30}" + "".join(f"{label:>{width}}" for label in labels)]
        order = {split: i for i, split in enumerate(split_order())}
        for name in sorted(self.splits, key=lambda split: order.get(split, len(order))):
            shares = [100 * counts[name].get(label, 0) / max(self.splits[name].episodes, 1) for label in labels]
            rows.append(f"{name:<30}" + "".join(f"{share:>{width - 1}.1f}%" if share else f"{'-':>{width}}" for share in shares))
        return rows
