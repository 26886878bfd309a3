"""Each copy's camera overview from the batched env's arrays: the single env's `rgb` observation, bit for bit.

A frame is a function of the episode, where the robot stands, whether the door there is open, and
every object's receptacle and pose (scenes/camera.py's `Arrangement`). Poses carry history: a
placed object goes to a free spot among the objects on its receptacle at that moment, so each copy
keeps its own arrangement, moved after every reset and step as the single env moves its camera's
bodies each step. `update()` gives each copy's `FrameKey`, which names its frame exactly, and
`render(key)` draws it, so a caller can cache frames (or their embeddings) by key: states repeat a
lot and a frame costs about 10 ms at 128 px. Cameras (a pybullet scene each, about 34 MB) are shared
by the copies playing one episode and kept for the episodes used last: by default one a copy and
SPARE_CAMERAS more, because loading a house into a scene costs about four frames (43 ms; 170 ms for
a new scene) and fewer cameras than episodes in flight would reload them at nearly every frame.
"""

from __future__ import annotations

from collections import OrderedDict
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from langbench.env.vector import LanguageRearrangementVectorEnv

if TYPE_CHECKING:
    from langbench.scenes.camera import Arrangement, HouseCamera

SPARE_CAMERAS = 8  # cameras kept beyond one a copy, for episodes that come back


@dataclass(frozen=True)
class FrameKey:
    """Everything one overview depends on; equal keys draw equal frames."""

    episode: int
    location: str
    open_here: bool  # only the door where the robot stands is drawn open
    arrangement: Arrangement


class VectorCamera:
    """The overviews of a batched env's copies, `size` pixels square (see the module docstring)."""

    def __init__(self, env: LanguageRearrangementVectorEnv, size: int, cameras: int | None = None) -> None:
        self.env, self.size = env, size
        self.capacity = cameras if cameras is not None else env.num_envs + SPARE_CAMERAS
        self._cameras: OrderedDict[int, tuple[HouseCamera, Arrangement]] = OrderedDict()  # episode -> camera, start arrangement
        self._episode = np.full(env.num_envs, -1, np.int64)
        self._where: list[dict[str, str | None]] = [{} for _ in range(env.num_envs)]
        self._arrangement: list[Arrangement] = [() for _ in range(env.num_envs)]

    def update(self) -> list[FrameKey]:
        """Follow every copy's objects to its current state; call after each reset() and step(). Each copy's frame key."""
        episodes, steps, keys = self.env.episode_index, self.env.steps, []
        for i in range(self.env.num_envs):
            e = int(episodes[i])
            location, where, opened = self.env.camera_state(i)
            if steps[i] == 0 or e != self._episode[i]:
                self._arrangement[i] = self._camera(e)[1]
            elif where != self._where[i]:
                self._arrangement[i] = self._camera(e)[0].moved(self._arrangement[i], where)
            self._episode[i], self._where[i] = e, where
            keys.append(FrameKey(e, location, location in opened, self._arrangement[i]))
        return keys

    def render(self, key: FrameKey) -> np.ndarray:
        """The overview `key` names: uint8 [size, size, 3]."""
        camera = self._camera(key.episode)[0]
        camera.restore(key.arrangement)
        where = {obj: receptacle for obj, receptacle, _ in key.arrangement}
        return camera.render(key.location, where, {key.location} if key.open_here else set())

    def close(self) -> None:
        for camera, _ in self._cameras.values():
            camera.close()
        self._cameras.clear()

    def _camera(self, episode: int) -> tuple[HouseCamera, Arrangement]:
        kept = self._cameras.get(episode)
        if kept is not None:
            self._cameras.move_to_end(episode)
            return kept
        from langbench.scenes.camera import HouseCamera  # pybullet, only for a run that draws frames

        if len(self._cameras) >= self.capacity:
            camera = self._cameras.popitem(last=False)[1][0]  # the least recently used scene, reloaded with this episode
        else:
            camera = HouseCamera(self.env.catalogue, self.size)
        house = self.env.episodes[episode]
        camera.load(house.receptacles, house.objects)
        kept = self._cameras[episode] = (camera, camera.arrangement())
        return kept
