"""Scene sampling and settling: per-episode time (median, p90) and rejection rates by reason, for langbench's
placement against naive random placement measured in the same run, and the short settle against a long one.

    python bench/scenes.py [--episodes 300] [--clutter 30] [--naive-small 4]

Naive placement puts each object on a random receptacle, at a uniform point of its footprint and a random
yaw, with no capacity, edge or overlap check, then settles it with the same physics and thresholds;
it is measured at the same object count and at a small one, where it sometimes succeeds.
The long settle simulates the same proposals for 0.5 s instead of 0.1 s: agreement of the two verdicts
says whether the short horizon decides stability as the long one would. Last, the same scenes settled
side by side (as generate does) against one world per scene.
"""

from __future__ import annotations

import argparse
import math
import time
from collections import Counter
from collections.abc import Callable

import numpy as np

from langbench.errors import Rejection
from langbench.scenes import House, house_set
from langbench.scenes.house import HOUSE_SETS
from langbench.scenes.geometry import yaw_quaternion
from langbench.scenes.physics import DROP, SCENES_PER_WORLD, TIME_STEP, BodySpec, PhysicsWorld
from langbench.scenes.placement import Proposal, instability, propose, settle
from langbench.world import Catalogue, load_catalogue

LONG_STEPS = int(0.5 / TIME_STEP)


def naive(house: House, catalogue: Catalogue, categories: tuple[str, ...], count: int, rng: np.random.Generator,
          physics: PhysicsWorld) -> list[Proposal]:
    """Uniform placement over each receptacle's whole footprint, nothing checked."""
    names = sorted(house.receptacles)
    numbering: Counter[str] = Counter()
    proposals = []
    for index in rng.integers(len(categories), size=count):
        category = categories[int(index)]
        where = house.receptacles[names[int(rng.integers(len(names)))]]
        region = where.regions[int(rng.integers(len(where.regions)))]
        local = (rng.uniform(-where.size[0] / 2, where.size[0] / 2), rng.uniform(-where.size[1] / 2, where.size[1] / 2))
        x, y = where.to_world(float(local[0]), float(local[1]))
        half = physics.shapes(catalogue).shape(category).half
        numbering[category] += 1
        proposals.append(Proposal(f"{category}_{numbering[category]}", category, where.name, region.name,
                                  (round(x, 4) + 0.0, round(y, 4) + 0.0, round(region.z + half[2] + DROP, 4)), float(rng.uniform(-math.pi, math.pi))))
    return proposals


def run(name: str, sampler: Callable[[House, np.random.Generator], list[Proposal]], houses: list[House], catalogue: Catalogue,
        physics: PhysicsWorld, episodes: int) -> float:
    """Sample and settle `episodes` scenes; print times and rejections; return milliseconds per accepted scene."""
    sample_ms, settle_ms, long_ms = [], [], []
    reasons: Counter[str] = Counter()
    agree = missed = objects = unstable_objects = proposed = 0
    started = time.perf_counter()
    for episode in range(episodes):
        rng = np.random.default_rng(episode)
        house = houses[episode % len(houses)]
        begun = time.perf_counter()
        try:
            proposals = sampler(house, rng)
        except Rejection as rejection:
            reasons[rejection.reason.value] += 1
            continue
        sampled = time.perf_counter()
        verdict = "accepted"
        try:
            objects += len(settle(house, catalogue, proposals, physics).objects)
        except Rejection as rejection:
            verdict = rejection.reason.value
        settled = time.perf_counter()
        bodies = [BodySpec(p.category, p.receptacle, p.position, yaw_quaternion(p.yaw)) for p in proposals]
        unstable_objects += sum(instability(r) is not None for r in physics.settle(house, catalogue, bodies))
        proposed += len(proposals)
        sample_ms.append((sampled - begun) * 1e3)
        settle_ms.append((settled - sampled) * 1e3)
        reasons[verdict] += 1
        long_verdict = "accepted"
        long_started = time.perf_counter()
        try:
            settle(house, catalogue, proposals, physics, LONG_STEPS)
        except Rejection as rejection:
            long_verdict = rejection.reason.value
        long_ms.append((time.perf_counter() - long_started) * 1e3)
        started += time.perf_counter() - settled  # the per-object count and long settle are checks, not cost
        agree += (verdict == "accepted") == (long_verdict == "accepted")
        missed += verdict == "accepted" and long_verdict != "accepted"
    elapsed = time.perf_counter() - started
    accepted = reasons["accepted"]
    print(f"\n{name}: {episodes} episodes, {accepted / episodes:.1%} accepted, {objects / max(accepted, 1):.1f} objects per accepted scene")
    for label, values in (("sample", sample_ms), ("settle (0.1 s)", settle_ms), ("long settle (0.5 s)", long_ms)):
        print(f"  {label:<20} median {np.median(values):7.2f} ms   p90 {np.percentile(values, 90):7.2f} ms")
    for reason, count in sorted(reasons.items()):
        if reason != "accepted":
            print(f"  rejected {reason:<26} {count / episodes:6.1%}")
    print(f"  objects unstable after settling: {unstable_objects / max(proposed, 1):.1%} of {proposed}")
    print(f"  verdict agrees with the long settle in {agree / max(len(long_ms), 1):.1%} of episodes; "
          f"accepted but unstable at 0.5 s: {missed / max(len(long_ms), 1):.1%}")
    per_accepted = elapsed * 1e3 / accepted if accepted else math.inf
    print(f"  {per_accepted:.2f} ms per accepted scene")
    return per_accepted


def side_by_side(houses: list[House], catalogue: Catalogue, physics: PhysicsWorld,
                 sampler: Callable[[House, np.random.Generator], list[Proposal]], episodes: int) -> None:
    """Settling scenes SCENES_PER_WORLD to a world against one world per scene (baseline), same scenes and results."""
    scenes = []
    for episode in range(episodes):
        house = houses[episode % len(houses)]
        proposals = sampler(house, np.random.default_rng(episode))
        scenes.append((house, [BodySpec(p.category, p.receptacle, p.position, yaw_quaternion(p.yaw)) for p in proposals]))
    started = time.perf_counter()
    alone = [physics.settle(house, catalogue, bodies) for house, bodies in scenes]
    one_by_one = time.perf_counter() - started
    started = time.perf_counter()
    together = physics.settle_many(catalogue, scenes)
    batched = time.perf_counter() - started
    print(f"\nsettling {episodes} scenes {SCENES_PER_WORLD} to a world: {batched * 1e3 / episodes:.2f} ms per scene, "
          f"{batched / one_by_one:.2f}x the time of one world per scene (baseline, {one_by_one * 1e3 / episodes:.2f} ms); "
          f"identical results: {together == alone}")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--episodes", type=int, default=300)
    parser.add_argument("--clutter", type=int, default=30)
    parser.add_argument("--naive-small", type=int, default=4, help="a second, smaller naive scene that sometimes succeeds")
    args = parser.parse_args()
    catalogue = load_catalogue()
    started = time.perf_counter()
    houses = [h for name in HOUSE_SETS for h in house_set(name, catalogue)]
    print(f"house library: {len(houses)} houses in {time.perf_counter() - started:.2f} s (once per process)")
    physics = PhysicsWorld()
    categories = catalogue.training_categories
    shapes = physics.shapes(catalogue)

    def ours(house: House, rng: np.random.Generator) -> list[Proposal]:
        return propose(house, catalogue, [], categories, args.clutter, rng, shapes)

    ms_ours = run("langbench placement", ours, houses, catalogue, physics, args.episodes)
    side_by_side(houses, catalogue, physics, ours, args.episodes)
    for count in (args.clutter, args.naive_small):
        def baseline(house: House, rng: np.random.Generator, count: int = count) -> list[Proposal]:
            return naive(house, catalogue, categories, count, rng, physics)

        ms_naive = run(f"naive random placement of {count} objects (baseline)", baseline, houses, catalogue, physics, args.episodes)
        ratio = f"{ms_ours / ms_naive:.3f}" if math.isfinite(ms_naive) else "0 (naive never succeeds)"
        print(f"  time per accepted scene, langbench at {args.clutter} objects / naive at {count}: {ratio}")
    print(f"settle: {int(0.1 / TIME_STEP)} steps of {TIME_STEP * 1e3:.2f} ms (long: {LONG_STEPS})")


if __name__ == "__main__":
    main()
