"""Evaluation fidelity per split: explorer success, words per instruction, plan length, family shares.

Issue 13 asks each evaluation split to test what the paper's split tests. This script generates
--episodes episodes (seed --seed) of each split with the langbench on the path and prints, per
split, the explorer baseline's success, the mean words per instruction (whitespace-separated, as
the release's figures count them), the mean plan length and the share of episodes per template
family. It also runs a "blind" explorer that never goes to look: it guesses a conditional's branch
with a fair coin and a relation's receptacle uniformly among the other surfaces it knows, which
is what an agent that ignores the new observations can score.

Two probes measure shortcuts (issue 22): the source probe reads only the receptacle names of the
instruction and moves everything from the named source to the named target (it scores what naming
the source gives away), and the blind probe does the same between two receptacles it draws at random,
never reading the instruction. Both are run in the standard and the --harder variant. `named source`
is the share of episodes whose instruction names a receptacle holding a goal object at the start.
--release DIR measures the same probes on an imported release root (`langbench import-llarp`).

With --baseline DIR it first runs itself under DIR's code (PYTHONPATH=DIR, e.g. /work/main, the
unchanged base) and prints both tables, so before and after come from the same run.

    python bench/fidelity.py --baseline /work/main
    python bench/fidelity.py --splits spatial_relationships --episodes 50
    python bench/fidelity.py --splits all --episodes 200 --baseline BASE --release IMPORTED_ROOT
"""

from __future__ import annotations

import argparse
import json
import os
import re
import subprocess
import sys
import tempfile
from collections import Counter
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from langbench.env.dataset import load_episodes
from langbench.env.evaluate import evaluate_dataset
from langbench.env.explorer import ExplorerAgent
from langbench.planning.solve import MAX_STEPS
from langbench.templates import load_library
from langbench.world import load_catalogue

SPLITS = ("conditional_instructions", "spatial_relationships", "referring_expressions", "context")
RELEASE_WORDS = {  # mean words per instruction of the release's evaluation files and its train sample
    "conditional_instructions": 22.4, "spatial_relationships": 13.8, "referring_expressions": 11.3, "context": 14.2,
    "multiple_rearrangements": 20.1, "irrelevant_text": 17.1, "novel_objects": 12.4, "new_scenes": 11.4,
    "rephrasing": 11.0, "train": 10.2, "multiple_objects": 10.2,
}


class BlindExplorer(ExplorerAgent):
    """The explorer, except that it guesses conditionals and relations instead of going to look."""

    def __init__(self, action_names: Sequence[str], rng: np.random.Generator) -> None:
        super().__init__(action_names, rng)
        self.coin = rng

    def reset(self, observation: dict[str, Any], info: dict[str, Any]) -> None:
        super().reset(observation, info)
        branch = getattr(self, "branch", None)
        if branch is not None:
            self.pending = [branch[2][int(self.coin.integers(2))]]
            self.branch = None
        for relative, (_, anchor) in list(getattr(self, "relations", {}).items()):
            surfaces = [r for r in self.receptacles if r not in self.containers and r != anchor]
            guess = surfaces[int(self.coin.integers(len(surfaces)))]
            self.destination = {c: guess if goal == relative else goal for c, goal in self.destination.items()}
            del self.relations[relative]


class SourceProbe:
    """Reads only the receptacle names of the instruction and moves everything from a named source to the named target.

    The receptacles named (whole nouns, reading order) are all it takes from the words: the last is the
    target, the first other one the source. It carries every object it sees at the source to the target
    (opening closed containers), then STOPs; an instruction naming no second receptacle gives it no
    source, and it STOPs at once. It scores whatever the named-source shortcut is worth on a split.
    """

    def __init__(self, action_names: Sequence[str], rng: np.random.Generator) -> None:
        catalogue = load_catalogue()
        self.index = {name: i for i, name in enumerate(action_names)}
        self.receptacles = [name[4:-1] for name in action_names if name.startswith("nav(")]
        self.categories = [name[5:-1] for name in action_names if name.startswith("pick(")]
        self.containers = [name[5:-1] for name in action_names if name.startswith("open(")]
        self.nouns = {r: catalogue.receptacles[r].noun.lower() for r in self.receptacles}
        self.rng = rng
        self.source: str | None = None
        self.target: str | None = None
        self.steps = 0

    def route(self, observation: dict[str, Any]) -> tuple[str | None, str | None]:
        """(source, target) from the receptacle names in the instruction; None where it names none."""
        text = observation["instruction"].lower()
        found = sorted((m.start(), r) for r, noun in self.nouns.items() for m in re.finditer(rf"\b{re.escape(noun)}\b", text))
        named = list(dict.fromkeys(r for _, r in found))
        if len(named) < 2:
            return None, named[-1] if named else None
        return named[0], named[-1]

    def reset(self, observation: dict[str, Any], info: dict[str, Any]) -> None:
        self.source, self.target = self.route(observation)
        self.steps = 0

    def _choose(self, observation: dict[str, Any]) -> str:
        if self.source is None or self.target is None or self.steps >= MAX_STEPS:
            return "STOP"
        here = self.receptacles[observation["location"] - 1] if observation["location"] else None
        closed = here in self.containers and observation["opened"][self.containers.index(here)] == 0
        if observation["holding"]:
            if here != self.target:
                return f"nav({self.target})"
            return f"open({here})" if closed else f"place({here})"
        if here != self.source:
            return f"nav({self.source})"
        if closed:
            return f"open({here})"
        seen = [self.categories[i] for i in np.flatnonzero(observation["visible"])]
        return f"pick({seen[0]})" if seen else "STOP"

    def act(self, observation: dict[str, Any]) -> int:
        self.steps += 1
        return self.index[self._choose(observation)]


class BlindProbe(SourceProbe):
    """The source probe that never reads the instruction: source and target are two receptacles drawn at random."""

    def route(self, observation: dict[str, Any]) -> tuple[str | None, str | None]:
        source, target = self.rng.choice(len(self.receptacles), size=2, replace=False)
        return self.receptacles[int(source)], self.receptacles[int(target)]


def names_source(episode: Any, nouns: dict[str, str]) -> bool:
    """Whether the instruction names (by its noun) a receptacle where an object of a goal category starts."""
    goal_categories = {value for value in episode.binding.values() if value not in nouns}
    sources = {obj.receptacle for obj in episode.objects if obj.category in goal_categories}
    text = episode.instruction.lower()
    return any(re.search(rf"\b{re.escape(nouns[r])}\b", text) for r in sources)


def probe(directory: Path, split: str, seed: int) -> dict[str, Any]:
    """Both probes' success in both variants, the harder source probe's disturbed episodes, the named-source share."""
    catalogue = load_catalogue()
    nouns = {name: r.noun.lower() for name, r in catalogue.receptacles.items()}
    data = list(load_episodes(directory))
    result: dict[str, Any] = {"episodes": len(data), "named_source": float(np.mean([names_source(e, nouns) for e in data]))}
    for name, agent in (("source", SourceProbe), ("blind_probe", BlindProbe)):
        for harder in (False, True):
            outcome = evaluate_dataset(directory, agent, harder=harder, seed=seed).splits[split]
            result[f"{name}_harder" if harder else name] = outcome.success_rate
            if harder and name == "source" and hasattr(outcome, "disturbed"):
                result["source_harder_disturbed"] = outcome.disturbed / max(1, outcome.episodes)
    return result


def measure(split: str, episodes: int, seed: int, root: Path) -> dict[str, Any]:
    """Generate one split under `root` with the langbench on the path, then measure it."""
    subprocess.run(
        [sys.executable, "-m", "langbench", "generate", "--split", split, "--num-episodes", str(episodes),
         "--seed", str(seed), "--out", str(root), "--workers", "1"],
        check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
    )
    directory = root / split
    data = list(load_episodes(directory))
    probes = probe(directory, split, seed)
    families = Counter(e.family for e in data)
    types = {t.family: getattr(t, "type", None) for t in load_library()}  # task types exist from 0.2.0 on
    result = {
        "episodes": len(data),
        "explorer": evaluate_dataset(directory, ExplorerAgent, seed=seed).splits[split].success_rate,
        "words": float(np.mean([len(e.instruction.split()) for e in data])),
        "plan": float(np.mean([len(e.plan) for e in data])),
        "families": {name: count / len(data) for name, count in sorted(families.items())},
    }
    if all(types.get(family) for family in families):
        kinds = Counter(types[e.family] for e in data)
        result["families"] = {name: count / len(data) for name, count in sorted(kinds.items())}
    result.update(probes)
    if hasattr(ExplorerAgent, "_look"):  # an explorer that goes to look, so one can be made that does not
        result["blind"] = evaluate_dataset(directory, BlindExplorer, seed=seed).splits[split].success_rate
    return result


def table(title: str, results: dict[str, dict[str, Any]]) -> str:
    lines = [title, f"{'split':<26}{'explorer':>9}{'blind':>7}{'words':>7}{'(rel.)':>8}{'plan':>6}  task types (else families)"]
    for split, r in results.items():
        blind = f"{r['blind']:.2f}" if "blind" in r else "-"
        families = ", ".join(f"{name} {share:.0%}" for name, share in r["families"].items())
        lines.append(f"{split:<26}{r['explorer']:>9.2f}{blind:>7}{r['words']:>7.1f}{RELEASE_WORDS.get(split, float('nan')):>8.1f}{r['plan']:>6.2f}  {families}")
    return "\n".join(lines)


def probe_table(title: str, results: dict[str, dict[str, Any]]) -> str:
    """Per split: the named-source share and each probe's success in %, standard and --harder."""
    lines = [title, f"{'split':<26}{'named src':>10}{'source':>8}{'harder':>8}{'disturbed':>10}{'blind':>7}{'harder':>8}"]
    for split, r in results.items():
        disturbed = f"{100 * r['source_harder_disturbed']:.1f}" if "source_harder_disturbed" in r else "-"
        lines.append(f"{split:<26}{100 * r['named_source']:>10.1f}{100 * r['source']:>8.1f}{100 * r['source_harder']:>8.1f}"
                     f"{disturbed:>10}{100 * r['blind_probe']:>7.1f}{100 * r['blind_probe_harder']:>8.1f}")
    lines.append("%; source = the source probe, blind = the blind probe, harder = with --harder; disturbed = harder source-probe "
                 "episodes that moved an object the goal does not name")
    return "\n".join(lines)


def release_probes(root: Path, seed: int) -> dict[str, dict[str, Any]]:
    """The probes on every split of an imported release root (no generation)."""
    results = {}
    for directory in sorted(path.parent for path in root.glob("*/manifest.json")):
        data = list(load_episodes(directory))
        results[directory.name] = {**probe(directory, directory.name, seed), "words": float(np.mean([len(e.instruction.split()) for e in data]))}
    return results


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--splits", nargs="+", default=list(SPLITS), help="split names, or 'all' for every packaged split")
    parser.add_argument("--episodes", type=int, default=100)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--baseline", type=Path, help="a checkout whose code is the baseline (run with PYTHONPATH=it)")
    parser.add_argument("--release", type=Path, help="an imported release root (langbench import-llarp) to run the probes on")
    parser.add_argument("--json", action="store_true", help="print the measurements as JSON only")
    args = parser.parse_args()
    if args.splits == ["all"]:
        from langbench.episodes.splits import load_splits

        args.splits = list(load_splits())
    with tempfile.TemporaryDirectory() as tmp:
        results = {split: measure(split, args.episodes, args.seed, Path(tmp)) for split in args.splits}
    if args.json:
        print(json.dumps(results))
        return
    if args.baseline is not None:
        command = [sys.executable, __file__, "--json", "--episodes", str(args.episodes), "--seed", str(args.seed), "--splits", *args.splits]
        env = {**os.environ, "PYTHONPATH": str(args.baseline)}
        baseline = json.loads(subprocess.run(command, check=True, capture_output=True, text=True, env=env, cwd=args.baseline).stdout)
        print(table(f"baseline ({args.baseline}), {args.episodes} episodes, seed {args.seed}", baseline))
        print()
        print(probe_table(f"probes, baseline ({args.baseline})", baseline))
        print()
    print(table(f"this checkout, {args.episodes} episodes, seed {args.seed}", results))
    print()
    print(probe_table("probes, this checkout", results))
    if args.release is not None:
        release = release_probes(args.release, args.seed)
        print()
        print(probe_table(f"probes, the release imported at {args.release}", release))
        print("release words per instruction: " + ", ".join(f"{split} {r['words']:.1f}" for split, r in release.items()))


if __name__ == "__main__":
    main()
