"""Evaluation fidelity per split: explorer success, words per instruction, plan length, family shares.

Issue 13 asks each evaluation split to test what the paper's split tests. This script generates
--episodes episodes (seed --seed) of each split with the langbench on the path and prints, per
split, the explorer baseline's success, the mean words per instruction (whitespace-separated, as
the release's figures count them), the mean plan length and the share of episodes per template
family. It also runs a "blind" explorer that never goes to look: it guesses a conditional's branch
with a fair coin and a relation's receptacle uniformly among the other surfaces it knows, which
is what an agent that ignores the new observations can score.

With --baseline DIR it first runs itself under DIR's code (PYTHONPATH=DIR, e.g. /work/main, the
unchanged base) and prints both tables, so before and after come from the same run.

    python bench/fidelity.py --baseline /work/main
    python bench/fidelity.py --splits spatial_relationships --episodes 50
"""

from __future__ import annotations

import argparse
import json
import os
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
from langbench.templates import load_library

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


def measure(split: str, episodes: int, seed: int, root: Path) -> dict[str, Any]:
    """Generate one split under `root` with the langbench on the path, then measure it."""
    subprocess.run(
        [sys.executable, "-m", "langbench", "generate", "--split", split, "--num-episodes", str(episodes),
         "--seed", str(seed), "--out", str(root), "--workers", "1"],
        check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
    )
    directory = root / split
    data = list(load_episodes(directory))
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
    if hasattr(ExplorerAgent, "_look"):  # an explorer that goes to look, so one can be made that does not
        result["blind"] = evaluate_dataset(directory, BlindExplorer, seed=seed).splits[split].success_rate
    return result


def table(title: str, results: dict[str, dict[str, Any]]) -> str:
    lines = [title, f"{'split':<26}{'explorer':>9}{'blind':>7}{'words':>7}{'(rel.)':>8}{'plan':>6}  task types (else families)"]
    for split, r in results.items():
        blind = f"{r['blind']:.2f}" if "blind" in r else "-"
        families = ", ".join(f"{name} {share:.0%}" for name, share in r["families"].items())
        lines.append(f"{split:<26}{r['explorer']:>9.2f}{blind:>7}{r['words']:>7.1f}{RELEASE_WORDS[split]:>8.1f}{r['plan']:>6.2f}  {families}")
    return "\n".join(lines)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--splits", nargs="+", default=list(SPLITS))
    parser.add_argument("--episodes", type=int, default=100)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--baseline", type=Path, help="a checkout whose code is the baseline (run with PYTHONPATH=it)")
    parser.add_argument("--json", action="store_true", help="print the measurements as JSON only")
    args = parser.parse_args()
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
    print(table(f"this checkout, {args.episodes} episodes, seed {args.seed}", results))


if __name__ == "__main__":
    main()
