"""The agent's memory of its own episode, computed batched from the observation arrays alone.

What the policy may remember is what it perceived and did: the categories and counts it last saw at
each receptacle, the objects it picked (by category), what it placed and where, the last door state it
saw at each container and which containers it opened or closed. Everything is derived from
TokenObservation's arrays (`location`, `holding`, `visible`, `opened`, `last_action`) step after step,
so it cannot hold the plan, the goal or the contents of a receptacle it has not stood at. The state is
a dict of [N, ...] tensors; rows whose `episode_start` is set start from nothing, so one code path
serves one env (N=1), a batch of envs and a padded batch of training episodes.
"""

from __future__ import annotations

import torch
from torch.nn import functional as F

from langbench.env.actions import SkillKind, build_actions
from langbench.env.observe import Door, Observer
from langbench.world import Catalogue

MemoryState = dict[str, torch.Tensor]


class EpisodeMemory:
    """Updates and reads the memory state; the action tables come from the catalogue's skills."""

    def __init__(self, catalogue: Catalogue) -> None:
        observer = Observer(catalogue)
        actions = build_actions(catalogue)
        self.places, self.categories, self.doors = len(observer.receptacle_index), observer.categories, len(observer.containers)
        none = len(actions)  # `last_action` before the first skill
        self.is_pick = torch.zeros(none + 1, dtype=torch.bool)
        self.is_place = torch.zeros(none + 1, dtype=torch.bool)
        self.door_of = torch.full((none + 1,), -1, dtype=torch.long)  # the slot an open/close skill acts on
        self.is_open = torch.zeros(none + 1, dtype=torch.bool)
        for action in actions:
            self.is_pick[action.index] = action.kind is SkillKind.PICK
            self.is_place[action.index] = action.kind is SkillKind.PLACE
            if action.kind in (SkillKind.OPEN, SkillKind.CLOSE):
                self.door_of[action.index] = observer.door_slot.get(action.argument, -1)
                self.is_open[action.index] = action.kind is SkillKind.OPEN
        self.features = 2 * self.places * self.categories + self.categories + self.doors * (len(Door) + 2)

    def initial(self, batch: int) -> MemoryState:
        places, categories, doors = self.places, self.categories, self.doors
        return {"seen": torch.zeros(batch, places, categories), "placed": torch.zeros(batch, places, categories),
                "picked": torch.zeros(batch, categories), "door_seen": torch.full((batch, doors), int(Door.UNKNOWN), dtype=torch.long),
                "opened_by_me": torch.zeros(batch, doors), "closed_by_me": torch.zeros(batch, doors),
                "prev_location": torch.zeros(batch, dtype=torch.long), "prev_holding": torch.zeros(batch, dtype=torch.long)}

    def update(self, state: MemoryState, observation: dict[str, torch.Tensor], episode_start: torch.Tensor) -> MemoryState:
        """The memory after this observation; rows with `episode_start` forget everything first."""
        keep = ~episode_start.bool()
        fresh = self.initial(len(keep))
        state = {key: torch.where(keep.view(-1, *([1] * (value.dim() - 1))), value, fresh[key]) for key, value in state.items()}
        rows = torch.arange(len(keep))
        location, holding = observation["location"].long(), observation["holding"].long()
        last, doors = observation["last_action"].long(), observation["opened"].long()
        previous_location, previous_holding = state["prev_location"], state["prev_holding"]
        seen = state["seen"].clone()
        here = location > 0  # the start pose is not a receptacle
        seen[rows[here], location[here]] = observation["visible"].float()[here]
        picked = state["picked"].clone()
        took = self.is_pick[last] & (previous_holding == 0) & (holding > 0)
        picked[rows[took], holding[took] - 1] += 1
        placed = state["placed"].clone()
        put = self.is_place[last] & (previous_holding > 0) & (holding == 0)
        placed[rows[put], previous_location[put], previous_holding[put] - 1] += 1
        door_seen = torch.where(doors != int(Door.UNKNOWN), doors, state["door_seen"])
        slot = self.door_of[last]
        now = door_seen[rows, slot.clamp(min=0)]
        opened = (slot >= 0) & self.is_open[last] & (now == int(Door.OPEN))
        closed = (slot >= 0) & ~self.is_open[last] & (now == int(Door.CLOSED))
        opened_by_me, closed_by_me = state["opened_by_me"].clone(), state["closed_by_me"].clone()
        opened_by_me[rows[opened], slot[opened]] = 1
        closed_by_me[rows[closed], slot[closed]] = 1
        return {"seen": seen, "placed": placed, "picked": picked, "door_seen": door_seen, "opened_by_me": opened_by_me,
                "closed_by_me": closed_by_me, "prev_location": location, "prev_holding": holding}

    def read(self, state: MemoryState) -> torch.Tensor:
        """The memory as one float vector per row (counts as log(1 + n), door states one-hot)."""
        batch = len(state["picked"])
        return torch.cat([torch.log1p(state["seen"]).view(batch, -1), torch.log1p(state["placed"]).view(batch, -1),
                          torch.log1p(state["picked"]), F.one_hot(state["door_seen"], len(Door)).float().view(batch, -1),
                          state["opened_by_me"], state["closed_by_me"]], dim=1)
