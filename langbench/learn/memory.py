"""The agent's memory of its own episode, computed batched from the observation arrays alone.

What the policy may remember is what it perceived and did: the categories and counts it last saw at
each receptacle, the objects it picked (by category), what it placed and where, the last door state it
saw at each container and which containers it opened or closed. Everything is derived from
TokenObservation's arrays (`location`, `holding`, `visible`, `opened`, `last_action`) step after step,
so it cannot hold the plan, the goal or the contents of a receptacle it has not stood at. The state is
a dict of [N, ...] tensors; rows whose `episode_start` is set start from nothing, so one code path
serves one env (N=1), a batch of envs and a padded batch of training episodes: `update` a step at a time
(acting), `sequence` a whole [N, T] sequence at once (BC's batches, PPO's update), the same values.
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
        """The memory after one step's observation ([N] rows; rows with `episode_start` forget everything first), by
        indexing in place: for one step (acting) cheaper than `sequence`'s running maxima, whose every step it equals."""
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

    def sequence(self, state: MemoryState, observations: dict[str, torch.Tensor], episode_starts: torch.Tensor) -> tuple[MemoryState, MemoryState]:
        """The memory after each of [B, T] observations from `state` (each value [B, T, ...]; training's batches, without a
        loop over the steps), and after the last (the next state). A row forgets everything at each of its episode starts.

        Every entry is "the latest observation of it since the episode began" or "how many times it happened since",
        so each is a running maximum of step indices or a running sum, restarted at the episode's start; a row
        that has not started an episode in this sequence continues `state`. Counts are whole numbers, so the
        sums are exact whatever their order.
        """
        starts = episode_starts.bool()
        batch, steps = starts.shape
        order = torch.arange(steps).expand(batch, -1)
        begin = torch.cummax(torch.where(starts, order, -1), dim=1).values  # [B, T]: the latest episode start so far, -1 if none
        carried = begin < 0  # still in the episode `state` describes
        since = begin.clamp(min=0)[..., None]

        def latest(happened: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
            """For [B, T, K] events: the step of the latest one so far, and whether there is one since the episode began."""
            step = torch.cummax(torch.where(happened, order[..., None], -1), dim=1).values
            return step.clamp(min=0), step >= since

        def per_step(values: torch.Tensor, like: torch.Tensor) -> torch.Tensor:
            return values.view(batch, steps, *[1] * (like.dim() - 2))

        def counted(events: torch.Tensor, before: torch.Tensor) -> torch.Tensor:
            """[B, T, ...] running counts of events since the episode began, on top of `before` [B, ...] while carried."""
            total = events.cumsum(1)
            previous = total.gather(1, per_step((begin - 1).clamp(min=0), total).expand_as(total))  # the count just before the start
            return total - torch.where(per_step(begin > 0, total), previous, 0.0) + torch.where(per_step(carried, total), before[:, None], 0.0)

        location, holding = observations["location"].long(), observations["holding"].long()
        last, doors, visible = observations["last_action"].long(), observations["opened"].long(), observations["visible"].float()
        previous_location = torch.where(starts, 0, torch.cat([state["prev_location"][:, None], location[:, :-1]], dim=1))
        previous_holding = torch.where(starts, 0, torch.cat([state["prev_holding"][:, None], holding[:, :-1]], dim=1))
        rows = torch.arange(batch).view(batch, 1, 1)
        at, known = latest(F.one_hot(location, self.places).bool() & (location > 0)[..., None])  # the start pose is not a receptacle
        seen = torch.where(known[..., None], visible[rows, at], torch.where(carried[..., None, None], state["seen"][:, None], 0.0))
        took = self.is_pick[last] & (previous_holding == 0) & (holding > 0)
        picked = counted(F.one_hot((holding - 1).clamp(min=0), self.categories).float() * took[..., None], state["picked"])
        put = self.is_place[last] & (previous_holding > 0) & (holding == 0)
        where = F.one_hot(previous_location, self.places).float()[..., None] * F.one_hot((previous_holding - 1).clamp(min=0), self.categories).float()[..., None, :]
        placed = counted(where * put[..., None, None], state["placed"])
        door_at, door_known = latest(doors != int(Door.UNKNOWN))
        door_seen = torch.where(door_known, doors.gather(1, door_at), torch.where(carried[..., None], state["door_seen"][:, None], int(Door.UNKNOWN)))
        slot = self.door_of[last]
        now = door_seen.gather(2, slot.clamp(min=0)[..., None])[..., 0]
        acted = F.one_hot(slot.clamp(min=0), self.doors).float() * (slot >= 0)[..., None]
        opened_by_me = counted(acted * (self.is_open[last] & (now == int(Door.OPEN)))[..., None], state["opened_by_me"]).clamp(max=1.0)
        closed_by_me = counted(acted * (~self.is_open[last] & (now == int(Door.CLOSED)))[..., None], state["closed_by_me"]).clamp(max=1.0)
        history = {"seen": seen, "placed": placed, "picked": picked, "door_seen": door_seen, "opened_by_me": opened_by_me,
                   "closed_by_me": closed_by_me}
        return history, {**{key: value[:, -1] for key, value in history.items()}, "prev_location": location[:, -1], "prev_holding": holding[:, -1]}

    def read(self, state: MemoryState) -> torch.Tensor:
        """The memory as one float vector per row (counts as log(1 + n), door states one-hot)."""
        batch = len(state["picked"])
        return torch.cat([torch.log1p(state["seen"]).view(batch, -1), torch.log1p(state["placed"]).view(batch, -1),
                          torch.log1p(state["picked"]), F.one_hot(state["door_seen"], len(Door)).float().view(batch, -1),
                          state["opened_by_me"], state["closed_by_me"]], dim=1)
