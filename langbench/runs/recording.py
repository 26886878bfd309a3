"""Build the trajectory record of an episode while it is played, whichever agent plays it.

`EpisodeRecorder.start` after `env.reset`, `step` after each `env.step`, `finish` at the end: the
record gets the episode's identity, every step, how the episode ended, the goal facts and the failure
label (runs/failures.py). The evaluation loop and the language-model protocols share it, so every run
writes the same record.
"""

from __future__ import annotations

from typing import Any

from langbench.env.env import LanguageRearrangementEnv
from langbench.runs.failures import diagnose
from langbench.runs.trajectory import EndReason, StepRecord, TrajectoryRecord, now
from langbench.domain import DOMAIN


class EpisodeRecorder:
    """The steps of the episode being played, and its record when it ends."""

    def __init__(self, env: LanguageRearrangementEnv, repeat: int = 0) -> None:
        self.env = env
        self.repeat = repeat
        self.started = now()
        self.steps: list[StepRecord] = []
        self.success = False
        self.stopped = self.invalid_end = False
        self.disturbed: list[str] = []

    def step(self, skill: str, reward: float, terminated: bool, truncated: bool, info: dict[str, Any]) -> None:
        failure = info["failure"]
        self.steps.append(StepRecord(skill=skill, valid=failure is None, failure=None if failure is None else failure.value,
                                     feedback=info["feedback"], reward=round(reward, 4), subgoals_reached=info["subgoals_reached"]))
        self.success = info["success"]
        self.stopped = skill == "STOP"
        self.invalid_end = terminated and failure is not None
        self.disturbed = list(info["disturbed"])

    def end_reason(self, gave_up: bool = False) -> EndReason:
        """Why the episode ended, from its last step (a model whose plan ran out ends with none of these)."""
        if self.success:
            return EndReason.SUCCESS
        if gave_up:
            return EndReason.GAVE_UP
        if self.invalid_end:
            return EndReason.INVALID
        if self.stopped:
            return EndReason.STOP
        return EndReason.BUDGET if len(self.steps) >= self.env.domain.budget else EndReason.NO_MORE_SKILLS

    def finish(self, gave_up: str | None = None, **model: Any) -> TrajectoryRecord:
        """The record; `model` adds a language-model run's fields (messages, requests, tokens, format errors)."""
        episode = self.env.episode
        end = self.end_reason(gave_up is not None)
        requests = model.get("requests") or []
        diagnosis = diagnose(self.env.compiled, self.env.facts(), self.steps, end, self.success, model.get("format_errors", 0),
                             len(requests), bool(requests) and requests[-1].format_error, gave_up)
        return TrajectoryRecord(
            split=episode.split, episode_id=episode.episode_id, repeat=self.repeat, instruction=episode.instruction,
            house_id=episode.house_id, goal_pddl=episode.goal_pddl, reference_steps=len(episode.plan), subgoals=len(episode.subgoals),
            steps=self.steps, steps_taken=len(self.steps), success=self.success, end=end,
            subgoals_reached=self.steps[-1].subgoals_reached if self.steps else 0, goal_facts=diagnosis.goal_facts,
            label=diagnosis.label, explanation=diagnosis.explanation, disturbed=self.disturbed, goal_instances=episode.goal_instances,
            budget=self.env.domain.budget if self.env.domain.budget != DOMAIN.budget else None,
            started=self.started, finished=now(), gave_up=gave_up, **model,
        )
