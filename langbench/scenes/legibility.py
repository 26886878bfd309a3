"""How legible the camera's views are: how large each object the robot should see is drawn, and whether crops tell categories apart.

A survey stands the camera at every receptacle of each episode's start state that holds objects
(containers opened, as after open()), takes every view the agent would receive there (the
overview and its close-ups, scenes/views.py) and reads pybullet's segmentation mask: the pixels
each object the symbolic view lists covers in its best view (the one drawing it largest), which
view that is, and its crop there. A simple classifier (a colour histogram and shape moments of the
mask, 5 nearest standardised neighbours, numpy only) trained on some episodes and scored on others
says whether the crops carry their category. bench/vision.py prints the figures for a few hundred
episodes; a test holds a small sample to the same promise.
"""

from __future__ import annotations

from collections import defaultdict
from collections.abc import Iterable, Sequence
from dataclasses import dataclass, field
from typing import TYPE_CHECKING

import numpy as np

from langbench.scenes.camera import HouseCamera
from langbench.scenes.views import MIN_PIXELS, REFERENCE_SIZE
from langbench.world import Catalogue

if TYPE_CHECKING:
    from langbench.episodes import Episode

HISTOGRAM_LEVELS = 4  # per colour channel: 64 bins


@dataclass(frozen=True, slots=True)
class Sighting:
    """One object the robot should see where it stands: where, what, its pixels in its best view, which view, and its crop's features."""

    episode: int
    receptacle: str
    category: str
    pixels: int  # in the view that draws it largest
    view: int  # that view's place among the views (0: the overview)
    features: np.ndarray | None  # None when the object is drawn nowhere


@dataclass(frozen=True, slots=True)
class Stand:
    """One place the survey stood: the views taken there and their labels."""

    episode: int
    receptacle: str
    labels: tuple[str, ...]


@dataclass
class Survey:
    """Every sighting and every stand of a set of episodes."""

    sightings: list[Sighting] = field(default_factory=list)
    stands: list[Stand] = field(default_factory=list)

    def table(self, key: str) -> dict[str, tuple[int, float, float, int, float]]:
        """Per receptacle or category: (objects, share hidden, share under MIN_PIXELS, median pixels, share best seen in a close-up)."""
        groups: dict[str, list[Sighting]] = defaultdict(list)
        for sighting in self.sightings:
            groups[getattr(sighting, key)].append(sighting)
        rows = {}
        for name, group in sorted(groups.items()):
            values = np.asarray([s.pixels for s in group])
            close = float(np.mean([s.view > 0 for s in group]))
            rows[name] = (len(values), float((values == 0).mean()), float((values < MIN_PIXELS).mean()), int(np.median(values)), close)
        return rows

    def views(self, receptacle: str | None = None) -> tuple[float, int]:
        """Views per stand (at `receptacle`, or anywhere): mean and most."""
        counts = [len(s.labels) for s in self.stands if receptacle in (None, s.receptacle)]
        return (float(np.mean(counts)), max(counts)) if counts else (0.0, 0)

    @property
    def hidden_share(self) -> float:
        return float(np.mean([s.pixels == 0 for s in self.sightings])) if self.sightings else 0.0

    @property
    def small_share(self) -> float:
        return float(np.mean([s.pixels < MIN_PIXELS for s in self.sightings])) if self.sightings else 0.0


def crop_features(rgb: np.ndarray, mask: np.ndarray) -> np.ndarray:
    """A crop's colour histogram (64 bins, shares of its pixels) and shape: Hu moments, elongation, fill of its box."""
    colours = rgb[mask].astype(np.int64) * HISTOGRAM_LEVELS // 256
    bins = (colours[:, 0] * HISTOGRAM_LEVELS + colours[:, 1]) * HISTOGRAM_LEVELS + colours[:, 2]
    histogram = np.bincount(bins, minlength=HISTOGRAM_LEVELS**3) / len(bins)
    rows, cols = np.nonzero(mask)
    y, x = rows - rows.mean(), cols - cols.mean()
    area = float(len(rows))
    mu = {(p, q): float((x**p * y**q).sum()) / area ** (1 + (p + q) / 2) for p in range(4) for q in range(4) if 2 <= p + q <= 3}
    hu = (
        mu[2, 0] + mu[0, 2],
        (mu[2, 0] - mu[0, 2]) ** 2 + 4 * mu[1, 1] ** 2,
        (mu[3, 0] - 3 * mu[1, 2]) ** 2 + (3 * mu[2, 1] - mu[0, 3]) ** 2,
        (mu[3, 0] + mu[1, 2]) ** 2 + (mu[2, 1] + mu[0, 3]) ** 2,
    )
    covariance = np.cov(np.stack([x, y])) if len(rows) > 1 else np.eye(2)
    eigen = np.sort(np.linalg.eigvalsh(covariance))
    elongation = float(np.sqrt(max(eigen[0], 1e-9) / max(eigen[1], 1e-9)))
    fill = area / float((rows.max() - rows.min() + 1) * (cols.max() - cols.min() + 1))
    shape = [float(np.sign(h) * np.log10(abs(h) + 1e-12)) for h in hu]
    return np.concatenate([histogram * 4.0, np.asarray([*shape, elongation, fill])])


def survey(episodes: Iterable["Episode"], catalogue: Catalogue, size: int = REFERENCE_SIZE) -> Survey:
    """Sightings of every object at every occupied receptacle of each episode's start, containers opened, in every view."""
    camera = HouseCamera(catalogue, size)
    result = Survey()
    try:
        for number, episode in enumerate(episodes):
            camera.load(episode.receptacles, episode.objects)
            where: dict[str, str | None] = {obj.id: obj.receptacle for obj in episode.objects}
            for receptacle in episode.receptacles:
                listed = [obj for obj in episode.objects if obj.receptacle == receptacle.name]
                if not listed:
                    continue
                frames = camera.frames(receptacle.name, where, {receptacle.name}, segment=True)
                result.stands.append(Stand(number, receptacle.name, tuple(f.label for f in frames)))
                pixels = [frame.pixels() for frame in frames]
                for obj in listed:
                    view = max(range(len(frames)), key=lambda k: (pixels[k].get(obj.id, 0), -k))
                    count = pixels[view].get(obj.id, 0)
                    features = crop_features(frames[view].rgb, frames[view].mask(obj.id)) if count else None
                    result.sightings.append(Sighting(number, receptacle.name, obj.category, count, view, features))
    finally:
        camera.close()
    return result


@dataclass(frozen=True)
class NearestNeighbours:
    """Standardised features of the training crops; predicts the majority category of the `k` nearest."""

    features: np.ndarray
    labels: tuple[str, ...]
    mean: np.ndarray
    scale: np.ndarray
    k: int = 5

    @classmethod
    def fit(cls, features: np.ndarray, labels: Sequence[str], k: int = 5) -> NearestNeighbours:
        mean, scale = features.mean(axis=0), features.std(axis=0) + 1e-6
        return cls((features - mean) / scale, tuple(labels), mean, scale, k)

    def predict(self, features: np.ndarray) -> list[str]:
        standard = (features - self.mean) / self.scale
        guesses = []
        for row in standard:
            nearest = np.argsort(((self.features - row) ** 2).sum(axis=1), kind="stable")[: self.k]
            order = [self.labels[i] for i in nearest]
            guesses.append(max(order, key=lambda c: (order.count(c), -order.index(c))))  # ties: the nearest wins
        return guesses


def held_out_accuracy(result: Survey, train_share: float = 0.5) -> tuple[float, dict[str, float], int]:
    """Train on the first `train_share` of the episodes, score crops of the rest: overall, per category, test crops."""
    seen = [s for s in result.sightings if s.features is not None]
    cut = max(s.episode for s in seen) * train_share if seen else 0
    train = [s for s in seen if s.episode <= cut]
    test = [s for s in seen if s.episode > cut and s.category in {t.category for t in train}]
    if not train or not test:
        return 0.0, {}, 0
    model = NearestNeighbours.fit(np.stack([s.features for s in train]), [s.category for s in train])  # type: ignore[misc]
    predicted = model.predict(np.stack([s.features for s in test]))  # type: ignore[misc]
    right: dict[str, list[bool]] = defaultdict(list)
    for sighting, guess in zip(test, predicted):
        right[sighting.category].append(guess == sighting.category)
    overall = float(np.mean([guess == s.category for s, guess in zip(test, predicted)]))
    return overall, {c: float(np.mean(v)) for c, v in sorted(right.items())}, len(test)
