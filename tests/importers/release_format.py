"""Build small files in the release's pickle layout, with sentences of our own, for importer tests."""

from __future__ import annotations

import pickle
from pathlib import Path
from typing import Any

import numpy as np

SCENE = "data/replica_cad/configs/scenes/v3_sc9_test_00.scene_instance.json"
SINK = "receptacle_aabb_sink_kitchen_counter"
SOFA = "receptacle_aabb_Sofa_frl_apartment_sofa"
BLACK_TABLE = "receptacle_aabb_Tbl1_Top1_frl_apartment_table_01"
FRIDGE = "fridge_push_point"
CLUTTER = [("077_rubiks_cube.object_config.json", SOFA), ("frl_apartment_book_04.object_config.json", SINK)]


def shared_seed(name: str) -> Path:
    """A file of the developers' shared seed directory (../shared/seed beside the checkout or a worktree's parent)."""
    for parent in Path(__file__).resolve().parents:
        if (parent / "shared" / "seed" / name).exists():
            return parent / "shared" / "seed" / name
    return Path("/nonexistent") / name


class ReleaseBuilder:
    """Interns names and transforms the way the release does: episodes refer to both by index."""

    def __init__(self) -> None:
        self.names: dict[int, str] = {}
        self.transforms: list[np.ndarray] = []
        self.episodes: list[dict[str, Any]] = []

    def _name(self, name: str) -> int:
        for index, known in self.names.items():
            if known == name:
                return index
        self.names[len(self.names)] = name
        return len(self.names) - 1

    def episode(self, instruction: str, objects: list[tuple[str, str]], goal: Any, subgoals: list[list[str]],
                entities: dict[str, str], start_preds: list[str] | None = None, scene: str = SCENE) -> None:
        """objects: (config file, surface) pairs; subgoals: release-style facts after each step."""
        rigid, resting, seen = [], [], {}
        for config, surface in objects + CLUTTER:
            transform = np.eye(4, dtype=np.float32)
            transform[:3, 3] = (0.5 * len(self.transforms), 0.9, -2.0)  # Habitat: y is up
            self.transforms.append(transform)
            rigid.append([self._name(config), len(self.transforms) - 1])
            number = seen.get(config, 0)
            seen[config] = number + 1
            instance = f"{config.removesuffix('.object_config.json')}_:{number:04d}"
            resting.append([self._name(instance), self._name(surface)])
        self.episodes.append({
            "episode_id": str(len(self.episodes)), "instruct_id": f"id{len(self.episodes)}", "instruction": instruction,
            "scene_id": scene,
            "rigid_objs": np.array(rigid), "name_to_receptacle": np.array(resting), "goal_preds": goal,
            "subgoals": subgoals, "sampled_entities": entities, "start_preds": start_preds or [],
        })

    def write(self, path: Path) -> Path:
        data = {"all_eps": self.episodes, "idx_to_name": self.names, "all_transforms": np.stack(self.transforms)}
        path.write_bytes(pickle.dumps(data, protocol=4))
        return path


def move(builder: ReleaseBuilder, config: str, instance: str, category: str, source: str, target: str,
         instruction: str | None = None, scene: str = SCENE) -> None:
    """A one-object move in the release's layout: nav, pick, nav, place, with the release's per-step states."""
    builder.episode(
        instruction or f"Carry the {category} over to the other place.", [(config, source)],
        {"expr_type": "AND", "quantifier": "EXISTS", "inputs": [{"name": "X", "expr_type": category}],
         "sub_exprs": [f"on_top(X, {target})", "not_holding()"]},
        [[f"robot_at({source})"], [f"holding({instance})", f"robot_at({source})"],
         [f"holding({instance})", f"robot_at({target})"], [f"on_top({instance},{target})", f"robot_at({target})"]],
        {"target_object_name": category, "source_receptacle_name": source, "target_receptacle_name": target},
        scene=scene,
    )
