"""Where the instruction names each skill's argument, and the words around the name: the episode policy's pointer features.

Every pick, place, nav, open and close skill acts on an object category or a receptacle whose English
noun the instruction may say ("the pair of scissors", "the TV stand"). Read from the bag encoder's
hashed ids (learn.encoders.HashedNgrams: word, word pair, next word, ...), each argument gets: whether it
is named; the order of its first mention among the named arguments (first, second, third, later); and
the learned embeddings of the words and word pairs just before and just after each mention ("from the",
"onto the", "to its left"). A skill's pointer logit is a state-dependent weighing of its argument's
features (learn.recurrent), one rule for every argument, so "pick what the instruction names, put it
where the words before a receptacle say it goes" is learnt once, for objects and receptacles train
rarely names too. A name is matched by its head noun: a one-word noun by the word (singular or
plural), a longer one by its last word pair, which tells "left counter" from "right counter". Only the
instruction and the action names are read: nothing privileged.
"""

from __future__ import annotations

import zlib

import torch
from torch import nn
from torch.nn import functional as F

from langbench.env.actions import SkillKind, build_actions
from langbench.env.observe import Observer
from langbench.env.wrappers import words
from langbench.learn.encoders import NGRAM_BUCKETS
from langbench.world import Catalogue

WINDOW = 3  # words (with their pairs) read on each side of a mention
CONTEXT_EMBED = 8  # the words beside a name mostly say its role (source, destination): a few dimensions hold it, and Adam's cost stays small
ORDINALS = 4  # first, second, third, fourth or later named argument
ARGUMENT_STATE = 9  # an object's: seen here, held, picked, placed, seen anywhere; a receptacle's: stood at now, before, placed at,
# and how many named objects it was last seen holding that the agent did not put there (where to go back for the next one)


def _gram_id(gram: str) -> int:
    return zlib.crc32(gram.encode("utf-8")) % NGRAM_BUCKETS + 1  # HashedNgrams' id of a word or word pair


def _keys(noun: str) -> tuple[int, int, int, int]:
    """(hashed id, parity, ids the name spans before the matched id, after it) of a noun's head."""
    said = words(noun)
    if len(said) == 1:
        return _gram_id(said[0]), 0, 0, 0
    return _gram_id(" ".join(said[-2:])), 1, 2 * len(said) - 3, 1


class ArgumentMentions(nn.Module):
    """Per skill argument, [N, arguments, features] from [N, L] hashed instruction ids; `argument_of` maps each action to its argument."""

    def __init__(self, catalogue: Catalogue, length: int, embed: int = CONTEXT_EMBED) -> None:
        super().__init__()
        actions = build_actions(catalogue)
        arguments = sorted({a.argument for a in actions if a.kind not in (None, SkillKind.STOP)}, key=lambda a: (a not in catalogue.categories, a))
        nouns: list[tuple[int, str]] = []
        for number, name in enumerate(arguments):
            nouns.append((number, catalogue.noun(name)))
            if name in catalogue.categories:
                nouns.append((number, catalogue.categories[name].plural_noun))
        keys = sorted({(number, *_keys(noun)) for number, noun in nouns})
        self.arguments = len(arguments)
        self.features = 1 + ORDINALS + 2 * embed
        self.width = self.arguments * self.features
        self.pointer_width = self.features + 2 * ARGUMENT_STATE  # the features, the argument's state, and both where it is named
        observer = Observer(catalogue)
        self.register_buffer("category_of", torch.tensor([observer.category_index.get(a, -1) for a in arguments]), persistent=False)
        self.register_buffer("is_object", torch.tensor([a in catalogue.categories for a in arguments]), persistent=False)
        self.register_buffer("place_of", torch.tensor([observer.receptacle_index.get(a, -1) if a not in catalogue.categories else -1
                                                        for a in arguments]), persistent=False)
        self.register_buffer("key_id", torch.tensor([k[1] for k in keys]), persistent=False)
        self.register_buffer("parity", torch.tensor([k[2] for k in keys]), persistent=False)
        self.register_buffer("span_before", torch.tensor([k[3] for k in keys]), persistent=False)
        self.register_buffer("span_after", torch.tensor([k[4] for k in keys]), persistent=False)
        self.register_buffer("owner", torch.tensor([k[0] for k in keys]), persistent=False)
        index = {name: number for number, name in enumerate(arguments)}
        self.register_buffer("argument_of", torch.tensor([index.get(a.argument, len(arguments)) for a in actions]), persistent=False)
        self.register_buffer("kind_of", torch.tensor([list(SkillKind).index(a.kind) if a.kind else 0 for a in actions]), persistent=False)
        self.before = nn.Embedding(NGRAM_BUCKETS + 1, embed, padding_idx=0)
        self.after = nn.Embedding(NGRAM_BUCKETS + 1, embed, padding_idx=0)
        nn.init.zeros_(self.before.weight)  # an n-gram train never saw beside a name adds nothing
        nn.init.zeros_(self.after.weight)

    def forward(self, ids: torch.Tensor) -> torch.Tensor:
        """[N, arguments * features]: named, the order of the first mention, and the words before and after the mentions."""
        ids = ids.long()
        batch, length = ids.shape
        positions = torch.arange(length)
        hits = (ids[:, None, :] == self.key_id[None, :, None]) & (positions % 2 == self.parity[:, None])[None]  # [N, K, L]: a name matched here
        counts = F.pad(hits.float().cumsum(2), (1, 0))  # [N, K, L + 1]: mentions matched before each position
        # q is before a mention matched at p when p - span_before - 2 * WINDOW <= q < p - span_before, after it when
        # p + span_after < q <= p + span_after + 2 * WINDOW: both are counts of hits in a window of p, read off `counts`
        near = []
        for low, high in ((self.span_before + 1, self.span_before + 2 * WINDOW), (-self.span_after - 2 * WINDOW, -self.span_after - 1)):
            start = (positions[None] + low[:, None]).clamp(0, length)  # [K, L]
            end = (positions[None] + high[:, None] + 1).clamp(0, length)
            within = counts.gather(2, end.expand(batch, -1, -1)) - counts.gather(2, start.expand(batch, -1, -1))
            near.append(torch.zeros(batch, self.arguments, length).index_add_(1, self.owner, within).clamp(max=1.0))
        contexts = [torch.bmm(weight, table(ids)) for table, weight in zip((self.before, self.after), near)]  # [N, X, D] each
        named = torch.zeros(batch, self.arguments, length).index_add_(1, self.owner, hits.float()).clamp(max=1.0)
        first = torch.where(named.bool(), torch.arange(length).expand_as(named), length).amin(2)  # [N, X]
        mentioned = first < length
        rank = (first[:, :, None] > first[:, None, :]).sum(2).clamp(max=ORDINALS - 1)
        ordinal = F.one_hot(rank, ORDINALS).float() * mentioned[..., None]
        parts = [mentioned[..., None].float(), ordinal, *contexts]
        return torch.cat(parts, dim=2).flatten(1)

    def argument_state(self, observation: dict[str, torch.Tensor], memory: dict[str, torch.Tensor] | None,
                       named: torch.Tensor) -> torch.Tensor:
        """[N, arguments, ARGUMENT_STATE]: what this step's view and the episode's memory (learn.memory; None: none) say of each
        argument; `named` [N, arguments] is 1 where the instruction names it."""
        visible, location = observation["visible"].float(), observation["location"].long()
        batch, categories = visible.shape
        places = observation["visited"].shape[1]
        zeros = torch.zeros(batch, categories)
        picked = torch.log1p(memory["picked"]) if memory else zeros
        placed = torch.log1p(memory["placed"].sum(1)) if memory else zeros
        seen = (memory["seen"] > 0).any(1).float() if memory else zeros
        held = F.one_hot(observation["holding"].long(), categories + 1)[:, 1:].float()
        objects = torch.stack([torch.log1p(visible), held, picked, placed, seen], dim=2)  # [N, C, 5]
        placed_at = torch.log1p(memory["placed"].sum(2)) if memory else torch.zeros(batch, places)
        if memory:
            is_named = torch.zeros(batch, categories).index_add_(1, self.category_of[self.is_object], named[:, self.is_object])
            left_there = ((memory["seen"] - memory["placed"]).clamp(min=0) * is_named[:, None]).sum(2)
        named_there = torch.log1p(left_there) if memory else torch.zeros(batch, places)
        receptacles = torch.stack([F.one_hot(location, places).float(), observation["visited"].float(), placed_at, named_there], dim=2)
        is_object, is_place = (self.category_of >= 0).float()[None, :, None], (self.place_of >= 0).float()[None, :, None]
        return torch.cat([objects[:, self.category_of.clamp(min=0)] * is_object, receptacles[:, self.place_of.clamp(min=0)] * is_place], dim=2)
