"""How legible the robot's camera is, and what a step costs: coverage, hidden share, views, a simple classifier, render time.

Generates --episodes episodes (two thirds train, one third novel_objects, so the held-out
categories appear too; seed --seed), stands the camera at every receptacle of each start state that
holds objects (containers opened), takes every view the agent receives there at 336 px (the
overview and its close-ups) and prints from pybullet's segmentation mask, per receptacle and per
category: objects, the share hidden (no pixel drawn in any view), the share under 150 pixels in
its best view, the median pixels there, the share best seen in a close-up and the views per stand.
A nearest-neighbour classifier on each crop's colour histogram and shape moments
(scenes/legibility.py) is trained on the first half of the episodes and scored on the other half.
Render cost: CPU milliseconds per step (TinyRenderer draws on one core in this process) at 128 and
336 px over --frames stands of the same episodes, for the overview alone (the RGB observation) and
for every view (planning included); with --baseline DIR (a checkout of the code before, e.g. the
commit before the camera changed) the old camera's one frame per step is timed under DIR's code in
a child process, so all come from one run.

    python bench/vision.py --baseline /path/to/old/checkout
    python bench/vision.py --episodes 60 --frames 30
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path
from typing import Any

SIZES = (128, 336)


def generate(root: Path, episodes: int, seed: int) -> list[Path]:
    from langbench.pipeline.generate import GenerateSettings, generate_split
    from langbench.episodes.splits import load_splits

    splits = load_splits()
    counts = {"train": episodes - episodes // 3, "novel_objects": episodes // 3}
    for name, count in counts.items():
        generate_split(GenerateSettings(splits[name], episodes=count, seed=seed, workers=1, shard_size=count), root / name)
    return [root / name for name in counts]


def interleaved(directories: list[Path]) -> list[Any]:
    """The episodes of the splits taken in turn, so each half holds some of every split."""
    from langbench.env.dataset import load_episodes

    stores = [load_episodes(d) for d in directories]
    episodes = []
    for index in range(max(len(s) for s in stores)):
        episodes += [s[index] for s in stores if index < len(s)]
    return episodes


def time_frames(directories: list[Path], frames: int) -> dict[str, dict[str, float]]:
    """CPU milliseconds per step at each size: the camera at every receptacle of the first episodes, `frames` steps per size.

    "overview": one frame per step (HouseCamera.render, the RGB observation; the old camera has it
    too); "views": every view the agent receives (HouseCamera.frames, planning included), which only
    the current camera has.
    """
    from langbench.scenes.camera import HouseCamera
    from langbench.world import load_catalogue

    catalogue = load_catalogue()
    episodes = interleaved(directories)
    result: dict[str, dict[str, float]] = {}
    for size in SIZES:
        camera = HouseCamera(catalogue, size)
        kinds = {"overview": camera.render, **({"views": camera.frames} if hasattr(camera, "frames") else {})}
        for kind, draw in kinds.items():
            rendered, spent, index = 0, 0.0, 0
            while rendered < frames:
                episode = episodes[index % len(episodes)]
                index += 1
                camera.load(episode.receptacles, episode.objects)
                where = {o.id: o.receptacle for o in episode.objects}
                camera.render(episode.receptacles[0].name, where, set())  # warm: the first frame builds shapes
                for receptacle in episode.receptacles:
                    if rendered == frames:
                        break
                    started = time.process_time()  # CPU time of this process: a shared, busy machine barely moves it
                    draw(receptacle.name, where, {receptacle.name})
                    spent += time.process_time() - started
                    rendered += 1
            result.setdefault(kind, {})[str(size)] = 1000 * spent / rendered
        camera.close()
    return result


def legibility(directories: list[Path]) -> dict[str, Any]:
    from langbench.scenes.legibility import held_out_accuracy, survey
    from langbench.scenes.views import MAX_VIEWS, MIN_PIXELS
    from langbench.world import load_catalogue

    episodes = interleaved(directories)
    result = survey(episodes, load_catalogue(), 336)
    accuracy, per_category, tested = held_out_accuracy(result)
    by_receptacle = result.table("receptacle")
    return {
        "episodes": len(episodes), "objects": len(result.sightings), "min_pixels": MIN_PIXELS, "max_views": MAX_VIEWS,
        "hidden_share": result.hidden_share, "under_min_share": result.small_share,
        "views_per_stand": result.views(), "views_by_receptacle": {name: result.views(name) for name in by_receptacle},
        "by_receptacle": by_receptacle, "by_category": result.table("category"),
        "accuracy": accuracy, "accuracy_by_category": per_category, "test_crops": tested,
    }


def print_tables(figures: dict[str, Any], timing: dict[str, dict[str, dict[str, float]]]) -> None:
    mean, most = figures["views_per_stand"]
    print(f"{figures['episodes']} episodes, {figures['objects']} listed objects at 336 px, each in its best view: "
          f"hidden {figures['hidden_share']:.2%}, under {figures['min_pixels']} px {figures['under_min_share']:.2%}; "
          f"views per stand {mean:.2f} mean, {most} most (at most {figures['max_views']})")
    for key in ("by_receptacle", "by_category"):
        print(f"\n{key[3:]:<14} {'objects':>7} {'hidden':>7} {'<150px':>7} {'median px':>9} {'close-up':>8} {'views':>9} {'classified':>10}")
        for name, (count, hidden, small, median, close) in figures[key].items():
            right = figures["accuracy_by_category"].get(name) if key == "by_category" else None
            shown = f"{right:.0%}" if right is not None else ""
            views = figures["views_by_receptacle"].get(name) if key == "by_receptacle" else None
            stands = f"{views[0]:.2f}/{views[1]}" if views else ""
            print(f"{name:<14} {count:>7} {hidden:>7.1%} {small:>7.1%} {median:>9} {close:>8.1%} {stands:>9} {shown:>10}")
    print("\nclose-up: share best seen in a close-up; views: mean/most per stand there")
    print(f"held-out classifier accuracy {figures['accuracy']:.1%} over {figures['test_crops']} crops")
    print(f"\n{'CPU ms per step':<26}" + "".join(f"{size:>8} px" for size in SIZES))
    rows = {f"{name} {kind}": row for name, kinds in timing.items() for kind, row in kinds.items()}
    for name, row in rows.items():
        print(f"{name:<26}" + "".join(f"{row[str(size)]:>11.1f}" for size in SIZES))
    if "baseline" in timing:
        base = timing["baseline"]["overview"]
        for name, row in rows.items():
            if not name.startswith("baseline"):
                print(f"{'ratio ' + name:<26}" + "".join(f"{row[str(s)] / base[str(s)]:>11.2f}" for s in SIZES))


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--episodes", type=int, default=300)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--frames", type=int, default=60, help="steps timed per frame size")
    parser.add_argument("--baseline", type=Path, default=None, help="checkout whose camera is timed as the baseline")
    parser.add_argument("--timing-only", nargs="+", type=Path, default=None, help=argparse.SUPPRESS)  # the child run
    parser.add_argument("--json", action="store_true")
    args = parser.parse_args(argv)
    if args.timing_only:
        print(json.dumps(time_frames(args.timing_only, args.frames)))
        return
    with tempfile.TemporaryDirectory() as temporary:
        directories = generate(Path(temporary), args.episodes, args.seed)
        timing = {"current": time_frames(directories, args.frames)}
        if args.baseline is not None:
            child = subprocess.run([sys.executable, __file__, "--frames", str(args.frames), "--timing-only", *map(str, directories)],
                                   env={**os.environ, "PYTHONPATH": str(args.baseline)}, capture_output=True, text=True, check=True)
            timing["baseline"] = json.loads(child.stdout.strip().splitlines()[-1])
        figures = legibility(directories)
    if args.json:
        print(json.dumps({**figures, "ms_per_step": timing}, indent=2))
    else:
        print_tables(figures, timing)


if __name__ == "__main__":
    main()
