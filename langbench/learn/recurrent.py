"""The episode policy: a GRU state carried from skill to skill (the paper's LSTM baselines) over what the agent perceives.

Each step's input is the instruction (through the pluggable text encoder, encoded once per episode and
kept in the state), the feedback line, the symbolic view and the agent's memory of its episode
(learn.memory). With `recurrent` off the same network has no GRU: a feed-forward policy reading the
same memory. Three more paths reach the skill logits beside the step MLP, each measured on BC (README,
"Train a baseline"): the instruction through one linear map (`instruction_to_skills`), since which
object to pick is named by the instruction alone and the MLP over a thousand state features learnt it
slowly; and, for each receptacle's navigation, whether the agent stands there and whether it has stood
there, weighed by two state-dependent scalars (`nav_terms`), one rule for every receptacle, so going
back to a receptacle just seen is learnt once rather than once per receptacle; and (`mentions`, with the
bag encoder) a pointer: each skill's argument's mention features (learn.mentions: named or not, in which
order, the words around the name) weighed by the state per skill kind, so "pick the object the
instruction names" is one rule for every object, not one per pick skill. The interface is the one
recurrent RL code uses (sb3-contrib's RecurrentPPO passes lstm_states and episode_starts): `initial_state(batch)`, `step(observation, state, episode_start, masks)` for acting, and
`sequence(...)` over [batch, time] for training; both return masked logits and values.
"""

from __future__ import annotations

import torch
from gymnasium import spaces
from torch import nn
from torch.nn import functional as F

from langbench.env.actions import SkillKind, build_actions
from langbench.env.observe import Door, Observer
from langbench.learn.encoders import text_module
from langbench.learn.memory import EpisodeMemory
from langbench.learn.mentions import ArgumentMentions
from langbench.learn.policy import PolicySpec
from langbench.world import Catalogue

State = dict[str, torch.Tensor]
MASKED = -1e9  # a masked skill's logit: zero probability without the NaNs -inf gives an all-masked padding row


class EpisodePolicy(nn.Module):
    """Masked actor-critic over episodes; its Adam optimizer is `optimizer` (learning rate from the spec)."""

    def __init__(self, spec: PolicySpec, space: spaces.Dict, actions: int, catalogue: Catalogue) -> None:
        super().__init__()
        self.spec = spec
        self.places, self.categories = int(space["location"].n), int(space["holding"].n)
        self.doors, self.actions = len(space["opened"].nvec), actions
        self.text = text_module(spec.text_encoder, int(space["instruction"].high.max()) + 1, spec.embed, spec.hidden)
        self.feedback = nn.EmbeddingBag(int(space["feedback"].high.max()) + 1, spec.embed, mode="mean", padding_idx=0)
        self.memory = EpisodeMemory(catalogue) if spec.memory else None
        view = 4 * self.places + self.categories + (self.categories - 1) + self.doors * len(Door) + actions + 1
        inputs = self.text.output_dim + spec.embed + view + (self.memory.features if self.memory else 0)
        self.encode_step = nn.Sequential(nn.Linear(inputs, spec.core), nn.ReLU(), nn.Dropout(spec.dropout), nn.Linear(spec.core, spec.core),
                                         nn.ReLU(), nn.Dropout(spec.dropout))
        self.core = nn.GRUCell(spec.core, spec.core) if spec.architecture == "recurrent" else None
        heads = 2 * spec.core if self.core is not None else spec.core
        self.actor = nn.Sequential(nn.Linear(heads, spec.head), nn.ReLU(), nn.Linear(spec.head, actions))
        self.instruction_to_skills = nn.Linear(self.text.output_dim, actions)
        self.mentions = ArgumentMentions(catalogue, spec.instruction_length) if spec.mentions else None
        if self.mentions is not None:  # a skill's argument's features, weighed per skill kind by the state
            self.pointer = nn.Linear(heads, len(SkillKind) * self.mentions.pointer_width)
        places = Observer(catalogue).receptacle_index
        navs = sorted((places[a.argument], a.index) for a in build_actions(catalogue) if a.kind is SkillKind.NAV)
        self.register_buffer("nav_place", torch.tensor([place for place, _ in navs]), persistent=False)
        self.register_buffer("nav_action", torch.tensor([index for _, index in navs]), persistent=False)
        self.nav_terms = nn.Linear(heads, 2)  # how much standing at, and having stood at, a receptacle weighs on going there
        self.critic = nn.Sequential(nn.Linear(heads, spec.head), nn.ReLU(), nn.Linear(spec.head, 1))
        self.optimizer = torch.optim.Adam(self.parameters(), lr=spec.learning_rate, fused=True)  # one kernel: 1.5x BC's samples/s

    def initial_state(self, batch: int) -> State:
        """The state before any episode (every row is reset at its first step anyway)."""
        state = {"core": torch.zeros(batch, self.spec.core if self.core is not None else 0),
                 "instruction": torch.zeros(batch, self.text.output_dim + (self.mentions.width if self.mentions else 0))}
        return {**state, **(self.memory.initial(batch) if self.memory else {})}

    def step(self, observation: dict[str, torch.Tensor], state: State, episode_start: torch.Tensor,
             masks: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor, State]:
        """One step of N rows: masked logits [N, A], values [N] and the next state."""
        logits, values, state = self.sequence({key: value[:, None] for key, value in observation.items()}, state,
                                              episode_start[:, None], masks[:, None])
        return logits[:, 0], values[:, 0], state

    def sequence(self, observations: dict[str, torch.Tensor], state: State, episode_starts: torch.Tensor,
                 masks: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor, State]:
        """[B, T] steps from `state`: masked logits [B, T, A], values [B, T] and the state after the last step."""
        starts = episode_starts.bool()
        batch, steps = starts.shape
        encoded = self._instructions(observations["instruction"], starts, state["instruction"])
        instruction = encoded[..., : self.text.output_dim]
        parts = [instruction, self.feedback(observations["feedback"].long().flatten(0, 1)).view(batch, steps, -1), self._view(observations)]
        memory = {key: state[key] for key in self.memory.initial(0)} if self.memory else {}
        if self.mentions:
            named = encoded[..., self.text.output_dim :].view(batch, steps, self.mentions.arguments, self.mentions.features)[..., 0]
        history: dict[str, torch.Tensor] | None = None
        if self.memory and steps == 1:  # acting
            memory = history = self.memory.update(memory, {key: value[:, 0] for key, value in observations.items()}, starts[:, 0])
        elif self.memory:
            steps_memory, memory = self.memory.sequence(memory, observations, starts)
            history = {key: value.flatten(0, 1) for key, value in steps_memory.items()}  # one row a step
        if history is not None:
            parts.append(self.memory.read(history).view(batch, steps, -1))
        features = self.encode_step(torch.cat(parts, dim=2))
        core = state["core"]
        if self.core is not None:
            outputs = []
            for t in range(steps):
                core = self.core(features[:, t], torch.where(starts[:, t, None], torch.zeros_like(core), core))
                outputs.append(core)
            features = torch.cat([torch.stack(outputs, 1), features], dim=2)
        weights = self.nav_terms(features)
        here = (observations["location"].long()[..., None] == self.nav_place).float()
        stood = observations["visited"][..., self.nav_place].float()
        logits = (self.actor(features) + self.instruction_to_skills(instruction)).index_add(2, self.nav_action, weights[..., :1] * here
                                                                                            + weights[..., 1:] * stood)
        if self.mentions is not None:
            now = {key: value.flatten(0, 1) for key, value in observations.items()}
            argument_state = self.mentions.argument_state(now, history, named.flatten(0, 1)).view(batch, steps, self.mentions.arguments, -1)
            logits = logits + self._pointer(features, encoded[..., self.text.output_dim :], argument_state)
        logits = logits.masked_fill(~masks.bool(), MASKED)
        return logits, self.critic(features)[..., 0], {"core": core, "instruction": encoded[:, -1], **memory}

    def _pointer(self, features: torch.Tensor, mentions: torch.Tensor, argument_state: torch.Tensor) -> torch.Tensor:
        """[B, T, A]: each skill's weighing (by its kind, from the state) of its argument's mention features and state."""
        assert self.mentions is not None
        batch, steps = features.shape[:2]
        said = mentions.view(batch, steps, self.mentions.arguments, self.mentions.features)
        per_argument = torch.cat([said, argument_state, said[..., :1] * argument_state], dim=3)
        per_argument = F.pad(per_argument, (0, 0, 0, 1))  # the last row: a skill without an argument (STOP)
        weights = self.pointer(features).view(batch, steps, len(SkillKind), self.mentions.pointer_width)
        return (weights[:, :, self.mentions.kind_of] * per_argument[:, :, self.mentions.argument_of]).sum(3)

    def encode_instruction(self, ids: torch.Tensor) -> torch.Tensor:
        """[N, D]: what the state keeps of [N, L] instruction ids for the episode (the text encoding, then the mention features)."""
        ids = ids.long()
        encoded = self.text(ids)
        return torch.cat([encoded, self.mentions(ids)], dim=1) if self.mentions is not None else encoded

    def _instructions(self, ids: torch.Tensor, starts: torch.Tensor, carried: torch.Tensor) -> torch.Tensor:
        """[B, T, D]: the encoding of each row's instruction (and its mention features), computed once at each episode start."""
        if not bool(starts.any()):
            return carried[:, None].expand(-1, starts.shape[1], -1)
        encoded = self.encode_instruction(ids[starts])
        index = torch.full(starts.shape, -1, dtype=torch.long)
        index[starts] = torch.arange(len(encoded))
        latest = torch.cummax(index, dim=1).values  # the row's latest episode start so far, -1 before the first
        return torch.where(latest[..., None] >= 0, encoded[latest.clamp(min=0)], carried[:, None])

    def _view(self, observations: dict[str, torch.Tensor]) -> torch.Tensor:
        """The symbolic view as one-hot codes and log counts, [B, T, ...]."""
        places, o = self.places, observations
        return torch.cat([F.one_hot(o["location"].long(), places), F.one_hot(o["holding"].long(), self.categories),
                          torch.log1p(o["visible"].float()), F.one_hot(o["opened"].long(), len(Door)).flatten(2),
                          F.one_hot(o["left"].long(), places), F.one_hot(o["right"].long(), places), o["visited"].float(),
                          F.one_hot(o["last_action"].long(), self.actions + 1)], dim=2).float()
