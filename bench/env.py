"""Environment throughput: steps/s of LanguageRearrangement-v0, symbolic and with 128x128 RGB, against a
do-nothing Gymnasium env stepped by the same loop in the same run (the ratio is the env's own cost).

    python bench/env.py [--episodes 40] [--steps 200000] [--rgb-steps 300]

One process, one core: random actions, reset whenever an episode ends. Target: 50,000 symbolic steps/s.
"""

from __future__ import annotations

import argparse
import tempfile
import time
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from langbench.env import LanguageRearrangementEnv
from langbench.pipeline.generate import GenerateSettings, generate_split
from langbench.episodes.splits import load_splits

TARGET = 50_000.0


class NothingEnv(gym.Env[int, np.int64]):
    """The baseline: same action space, a constant observation, never ends by itself."""

    def __init__(self, actions: int) -> None:
        self.action_space = spaces.Discrete(actions)
        self.observation_space = spaces.Discrete(1)

    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None) -> tuple[int, dict[str, Any]]:
        super().reset(seed=seed)
        return 0, {}

    def step(self, action: np.int64) -> tuple[int, float, bool, bool, dict[str, Any]]:
        return 0, 0.0, False, False, {}


def steps_per_second(env: gym.Env, steps: int, seed: int = 0) -> float:
    """Random actions, reset on termination or truncation; actions drawn up front so both envs pay the same."""
    actions = np.random.default_rng(seed).integers(0, int(env.action_space.n), steps)  # type: ignore[attr-defined]
    env.reset(seed=seed)
    started = time.perf_counter()
    for action in actions:
        _, _, terminated, truncated, _ = env.step(action)
        if terminated or truncated:
            env.reset()
    return steps / (time.perf_counter() - started)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--episodes", type=int, default=40)
    parser.add_argument("--steps", type=int, default=200_000)
    parser.add_argument("--rgb-steps", type=int, default=300)
    args = parser.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        directory = Path(tmp) / "train"
        generate_split(GenerateSettings(load_splits()["train"], args.episodes, seed=1, workers=1, shard_size=args.episodes), directory)
        symbolic = LanguageRearrangementEnv(directory)
        harder = LanguageRearrangementEnv(directory, harder=True)
        made = gym.make("langbench/LanguageRearrangement-v0", data=directory)
        cold = LanguageRearrangementEnv(directory)
        cold.cache_size = 0  # every reset parses and compiles: a train-sized dataset sampled at random
        rgb = LanguageRearrangementEnv(directory, rgb=True)
        nothing = NothingEnv(symbolic.action_space.n)
        for env in (symbolic, nothing):
            steps_per_second(env, 2_000)  # warm: episodes compiled, caches filled
        base = steps_per_second(nothing, args.steps)
        rows = [
            ("do-nothing gymnasium env (baseline)", base),
            ("symbolic, standard variant", steps_per_second(symbolic, args.steps)),
            ("symbolic, harder variant", steps_per_second(harder, args.steps)),
            ("symbolic via gymnasium.make wrappers", steps_per_second(made, args.steps // 4)),
            ("symbolic, no compiled cache (cold)", steps_per_second(cold, args.steps // 20)),
            ("with 128x128 RGB (TinyRenderer)", steps_per_second(rgb, args.rgb_steps)),
        ]
        rgb.close()
    print(f"{'environment':<40}{'steps/s':>12}{'x baseline':>12}")
    for name, rate in rows:
        print(f"{name:<40}{rate:>12,.0f}{rate / base:>12.4f}")
    verdict = "meets" if rows[1][1] >= TARGET else "MISSES"
    print(f"symbolic standard variant {verdict} the {TARGET:,.0f} steps/s target on this core")


if __name__ == "__main__":
    main()
