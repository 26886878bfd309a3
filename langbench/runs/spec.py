"""The run spec: what decides a run's score, typed, as `run.json` records it and `report` and `compare` read it.

A run.json holds the command's options at its top, in the form `evaluate --config run.json` reads, and the
spec under `recorded`. Resuming a log directory compares the spec field by field: what only describes
where the run was (the data's path, the server's URL, the prompt file's name, the episode limit, each
split's digest, what was spent) may change; anything else refused in one line. run.json files of
version 0.4.0 (settings at the top for built-in agents, a language model's settings flat) are read too.
"""

from __future__ import annotations

from typing import Any

from pydantic import BaseModel, ConfigDict, model_validator

RECORDED = "recorded"  # the key of run.json that holds the spec; every other key is an option
MAY_CHANGE = frozenset({"base_url", "prompt", "data", "max_episodes", "dataset", "spent"})  # on resume


class ModelSettings(BaseModel):
    """What decides a language model's replies (the API key is not a setting and is never written)."""

    model_config = ConfigDict(extra="forbid", frozen=True)

    model: str
    base_url: str
    protocol: str
    prompt_digest: str
    prompt: str | None = None  # the prompt file's path, None for the built-in prompt
    prompt_template: str
    temperature: float
    max_tokens: int | None = None
    observation: str | None = None  # with the camera: what is sent, how many frames are kept, their side
    image_history: int | None = None
    image_size: int | None = None


class RunSpec(BaseModel):
    """One run: the player, the variant and the data it was scored on."""

    model_config = ConfigDict(extra="forbid", frozen=True)

    agent: str  # random, oracle, explorer, learned, llm, or module:Class
    harder: bool = False
    seed: int | None = None  # of the agent's random choices; a language model's requests carry it
    privileged: bool = False  # the agent was handed the stored plan, goal and subgoals
    sealed: bool | None = None  # a user's agent ran sealed or not; None: langbench's own, in our process
    repeats: int = 1
    max_episodes: int | None = None
    data: str
    dataset: dict[str, str]  # split -> digest of its shards (runs/runlog.py)
    langbench_version: str
    model: ModelSettings | None = None  # a language-model run
    spent: dict[str, Any] | None = None  # what a language-model run sent, read from its cache and spent

    @model_validator(mode="before")
    @classmethod
    def _version_0_4(cls, data: Any) -> Any:
        """A 0.4.0 spec: a language model's settings flat beside the others; a user's agent from before sealing."""
        if not isinstance(data, dict):
            return data
        data = dict(data)
        if isinstance(data.get("model"), str):
            data["model"] = {key: data.pop(key) for key in list(data) if key in ModelSettings.model_fields}
        agent = str(data.get("agent", ""))
        if "sealed" not in data and ":" in agent and not agent.startswith("langbench."):
            data["sealed"] = False
        return data

    @property
    def name(self) -> str:
        """The model's name for a language-model run, the agent's otherwise."""
        return self.model.model if self.model is not None else self.agent

    def compared(self) -> dict[str, Any]:
        """The fields a resumed run must keep, flat (a language model's settings beside the others)."""
        flat = {key: value for key, value in self.model_dump(exclude={"model"}).items()}
        if self.model is not None:
            flat.update(self.model.model_dump())
        return {key: value for key, value in flat.items() if key not in MAY_CHANGE}


class RunFile(BaseModel):
    """run.json: the options (as `--config` reads them) and the spec."""

    model_config = ConfigDict(frozen=True)

    options: dict[str, Any]
    spec: RunSpec

    @classmethod
    def parse(cls, data: dict[str, Any]) -> RunFile:
        """From run.json's JSON value; one of 0.4.0 without options holds the spec at its top."""
        if isinstance(data.get(RECORDED), dict):
            return cls(options={key: value for key, value in data.items() if key != RECORDED}, spec=RunSpec.model_validate(data[RECORDED]))
        return cls(options={}, spec=RunSpec.model_validate(data))

    def written(self) -> dict[str, Any]:
        return {**self.options, RECORDED: self.spec.model_dump(mode="json", exclude_none=True)}
