"""Scene sampling and settling: per-scene time and how many scenes need simulating, for langbench's
rest-pose placement against the design before it (every scene settled, every object dynamic) and
against naive random placement, all measured in the same run; then the proof that placing at rest
poses changes nothing but the time: every scene settled fully (0.5 s) moves no object over 5 mm
and tilts none over 2 degrees.

    python bench/scenes.py [--episodes 300] [--clutter 30] [--naive-small 4]

Naive placement puts each object upright on a random receptacle, at a uniform point of its footprint
and a random yaw, with no capacity, edge or overlap check, a hair above its support, then settles it
with the same physics and thresholds; it is measured at the same object count and at a small one,
where it sometimes succeeds. Last, the same scenes settled side by side (as generate does when it
simulates) against one world per scene.
"""

from __future__ import annotations

import argparse
import math
import time
from collections import Counter
from collections.abc import Callable

import numpy as np

from langbench.errors import Rejection
from langbench.domain import ObjectRequest
from langbench.scenes import House, house_set
from langbench.scenes.house import HOUSE_SETS
from langbench.scenes.physics import SCENES_PER_WORLD, BodySpec, PhysicsWorld
from langbench.scenes.placement import Proposal, propose
from langbench.scenes.settling import settle_scenes
from langbench.scenes.recheck import FULL_SETTLE_STEPS, REST_DRIFT, REST_TILT
from langbench.scenes.rest import compose
from langbench.world import Catalogue, load_catalogue

Sampler = Callable[[House, np.random.Generator], list[Proposal]]
DROP = 0.0005  # metres above its support a naive object starts, so it never starts inside it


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
        yaw = round(float(rng.uniform(-math.pi, math.pi)), 4)
        numbering[category] += 1
        proposals.append(Proposal(f"{category}_{numbering[category]}", category, where.name, region.name,
                                  (round(x, 4) + 0.0, round(y, 4) + 0.0, round(region.z + half[2] + DROP, 4)), yaw,
                                  compose(yaw, (0.0, 0.0, 0.0, 1.0)), half, half[2]))  # upright, rounded as placement stores it
    return proposals


def run(name: str, sampler: Sampler, houses: list[House], catalogue: Catalogue, physics: PhysicsWorld, episodes: int,
        settle_all: bool = False) -> float:
    """Sample and settle `episodes` scenes one at a time; print times, how many were simulated and rejections; return ms per accepted scene."""
    sample_ms, settle_ms = [], []
    reasons: Counter[str] = Counter()
    simulated: Counter[str] = Counter()
    objects = 0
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
        settlement = settle_scenes(catalogue, [(house, proposals)], physics, settle_all=settle_all)[0]
        settle_ms.append((time.perf_counter() - sampled) * 1e3)
        sample_ms.append((sampled - begun) * 1e3)
        simulated[settlement.simulated.value if settlement.simulated else "not simulated"] += 1
        if isinstance(settlement.outcome, Rejection):
            reasons[settlement.outcome.reason.value] += 1
        else:
            reasons["accepted"] += 1
            objects += len(settlement.outcome.objects)
    accepted = reasons["accepted"]
    print(f"\n{name}: {episodes} episodes, {accepted / episodes:.1%} accepted, {objects / max(accepted, 1):.1f} objects per accepted scene")
    for label, values in (("sample", sample_ms), ("settle", settle_ms)):
        print(f"  {label:<8} median {np.median(values):7.2f} ms   p90 {np.percentile(values, 90):7.2f} ms   mean {np.mean(values):7.2f} ms")
    print("  scenes simulated: " + ", ".join(f"{reason} {count / episodes:.1%}" for reason, count in sorted(simulated.items())))
    for reason, count in sorted(reasons.items()):
        if reason != "accepted":
            print(f"  rejected {reason:<26} {count / episodes:6.1%}")
    per_accepted = (sum(sample_ms) + sum(settle_ms)) / accepted if accepted else math.inf
    print(f"  {per_accepted:.2f} ms per accepted scene")
    return per_accepted


def proof(houses: list[House], catalogue: Catalogue, physics: PhysicsWorld, sampler: Sampler, episodes: int) -> None:
    """Every scene langbench accepts at rest, settled fully with every object dynamic: how far objects move and tilt."""
    scenes = []
    for episode in range(episodes):
        house = houses[episode % len(houses)]
        try:
            proposals = sampler(house, np.random.default_rng(episode))
        except Rejection:
            continue
        scenes.append((house, [BodySpec(p.category, p.receptacle, p.position, p.orientation) for p in proposals]))
    results = [r for scene in physics.settle_many(catalogue, scenes, FULL_SETTLE_STEPS) for r in scene]
    drift = np.array([r.drift for r in results]) * 1000
    tilt = np.array([r.tilt for r in results])
    print(f"\nproof: {len(scenes)} scenes, {len(results)} objects placed at rest poses, settled fully ({FULL_SETTLE_STEPS} steps, all dynamic)")
    print(f"  moved  max {drift.max():.2f} mm  p99 {np.percentile(drift, 99):.2f} mm   over {REST_DRIFT * 1000:g} mm: {(drift > REST_DRIFT * 1000).sum()}")
    print(f"  tilted max {tilt.max():.2f} deg p99 {np.percentile(tilt, 99):.2f} deg  over {REST_TILT:g} deg: {(tilt > REST_TILT).sum()}")


def side_by_side(houses: list[House], catalogue: Catalogue, physics: PhysicsWorld, sampler: Sampler, episodes: int) -> None:
    """Settling scenes SCENES_PER_WORLD to a world against one world per scene (baseline), same scenes and results."""
    scenes = []
    for episode in range(episodes):
        house = houses[episode % len(houses)]
        proposals = sampler(house, np.random.default_rng(episode))
        scenes.append((house, [BodySpec(p.category, p.receptacle, p.position, p.orientation) for p in proposals]))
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
    tight = [ObjectRequest("plate", "chair", 1), ObjectRequest("bowl", "chair", 1)]  # packed into corners

    def ours(house: House, rng: np.random.Generator) -> list[Proposal]:
        requests = tight if int(rng.integers(10)) == 0 else []
        return propose(house, catalogue, requests, categories, args.clutter, rng, shapes)

    propose(houses[0], catalogue, [], categories, args.clutter, np.random.default_rng(0), shapes)  # rest poses, once per process
    ms_ours = run("langbench placement at rest poses", ours, houses, catalogue, physics, args.episodes)
    ms_all = run("the same scenes, every one settled (the design before rest poses, baseline)", ours, houses, catalogue, physics,
                 args.episodes, settle_all=True)
    print(f"  time per accepted scene, at rest / every scene settled: {ms_ours / ms_all:.3f}")
    proof(houses, catalogue, physics, ours, args.episodes)
    side_by_side(houses, catalogue, physics, ours, args.episodes)
    for count in (args.clutter, args.naive_small):
        def baseline(house: House, rng: np.random.Generator, count: int = count) -> list[Proposal]:
            return naive(house, catalogue, categories, count, rng, physics)

        ms_naive = run(f"naive random placement of {count} objects (baseline)", baseline, houses, catalogue, physics, args.episodes)
        ratio = f"{ms_ours / ms_naive:.3f}" if math.isfinite(ms_naive) else "0 (naive never succeeds)"
        print(f"  time per accepted scene, langbench at {args.clutter} objects / naive at {count}: {ratio}")


if __name__ == "__main__":
    main()
