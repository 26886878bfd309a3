"""The Gymnasium environment over langbench shards: one episode at a time, or N at once (env/vector.py).

It imports nothing of the evaluation harness (langbench.runs) that plays agents on it.

Importing this package registers `langbench/LanguageRearrangement-v0` and
`langbench/LanguageRearrangementHarder-v0`; without the import, use
gymnasium.make("langbench.env:langbench/LanguageRearrangement-v0", data=DIR).
The spec's max_episode_steps is the skill table's budget (32 skills); `langbench.env.wrappers.TokenObservation` gives
fixed-shape arrays and action masks for RL libraries.
"""

import gymnasium

from langbench.env.actions import STOP, action_space_names
from langbench.env.env import LanguageRearrangementEnv
from langbench.domain import DOMAIN

ENV_IDS = ("langbench/LanguageRearrangement-v0", "langbench/LanguageRearrangementHarder-v0")

for _env_id, _harder in zip(ENV_IDS, (False, True)):
    if _env_id not in gymnasium.registry:
        gymnasium.register(id=_env_id, entry_point="langbench.env.env:LanguageRearrangementEnv", kwargs={"harder": _harder},
                           max_episode_steps=DOMAIN.budget)

__all__ = ["ENV_IDS", "STOP", "LanguageRearrangementEnv", "action_space_names"]
