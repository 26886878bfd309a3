"""The one trajectory record every agent's run writes: what it did, step by step, and why the episode ended.

One `TrajectoryRecord` per played episode, whatever the agent (random, oracle, explorer, a user's
class, a learned policy, a language model): the episode it played (instruction, house, goal as PDDL,
the reference plan's length), each skill it ran with whether it was valid, the precondition that
failed, the feedback, the reward and the subgoals reached so far; how it ended (`EndReason`), the
goal's ground facts at the start and the end, its failure label with a sentence that explains it, and
timestamps. A language-model run adds the conversation (without the system prompt, which `run.json`
holds once as a template), each request's reply, parsed skills, tokens and the server's
`finish_reason`. `repeat` numbers the plays of one episode in a run that plays each several times.
Written one JSON line per episode into `trajectories.jsonl` (runs/runlog.py), read back by resume,
`report` and `compare`.
"""

from __future__ import annotations

import enum
from datetime import datetime, timezone
from typing import Any

from pydantic import BaseModel, ConfigDict, Field

from langbench.episodes.names import EPISODE_ID_PATTERN, SPLIT_NAME_PATTERN


FRAMES_DIR = "frames"  # a log's camera frames: frames/<split>/<episode id>/<digest>.png


class FailureLabel(str, enum.Enum):
    """Why a failed episode failed, read off the goal tree and the domain (runs/failures.py decides which)."""

    GAVE_UP = "gave_up"  # the model server failed; nothing the agent did
    FORMAT_ERROR = "format_error"  # a language model answered without a skill
    INVALID_SKILL = "invalid_skill"  # a skill whose precondition failed ended the episode, or most skills did
    WRONG_BRANCH = "wrong_branch"  # a conditional: did what the other branch asks
    DISTURBED = "disturbed"  # undid a part of the goal that held (what must stay, or what it had done)
    WRONG_RECEPTACLE = "wrong_receptacle"  # put a goal object somewhere the goal does not allow
    WRONG_OBJECT = "wrong_object"  # moved an object the goal does not name
    PARTIAL = "partial"  # k of n goal parts held at the end
    NEVER_FOUND_TARGET = "never_found_target"  # never stood where a goal object could be seen
    BUDGET = "budget"  # the skill table's budget (32 skills) ran out
    STOPPED_EARLY = "stopped_early"  # STOP, or the end of a model's plan, with the goal false


class EndReason(str, enum.Enum):
    """Why an episode ended."""

    SUCCESS = "success"  # the goal held (on STOP in the harder variant)
    STOP = "stop"  # the agent said STOP with the goal false
    BUDGET = "budget"  # the skill table's budget (32 skills) ran out
    INVALID = "invalid"  # the harder variant ends on the first invalid skill
    NO_MORE_SKILLS = "no_more_skills"  # a language model's plan (or its requests) ran out before STOP
    GAVE_UP = "gave_up"  # the model server failed too often; the episode was abandoned


class StepRecord(BaseModel):
    """One skill the agent ran."""

    model_config = ConfigDict(extra="forbid")

    skill: str
    valid: bool
    failure: str | None = Field(default=None, description="the precondition that failed, e.g. 'pick: closed' (env.state.Failure)")
    feedback: str
    reward: float
    subgoals_reached: int = Field(description="subgoals of the reference plan reached so far, in order")


class GoalFact(BaseModel):
    """One ground fact the goal mentions, with its truth at the start and at the end of the episode."""

    model_config = ConfigDict(extra="forbid")

    fact: str
    start: bool
    end: bool


class Message(BaseModel):
    """One chat message (the system prompt is in run.json, rendered per house): text, or text and image parts
    whose image_url names a stored frame (`frame:<digest>`, the PNG under the log's frames directory)."""

    model_config = ConfigDict(extra="forbid")

    role: str
    content: str | list[dict[str, Any]]

    def text(self) -> str:
        """The message's text, with a stored frame named where it was sent."""
        if isinstance(self.content, str):
            return self.content
        return " ".join(part.get("text") or f"[{part.get('image_url', {}).get('url', 'image')}]" for part in self.content)


class RequestRecord(BaseModel):
    """One answered request of a language-model run: what was sent, what came back and what it cost."""

    model_config = ConfigDict(extra="forbid")

    sent: int = Field(description="the request sent the system prompt and the first `sent` - 1 messages of `messages`")
    reply: str
    skills: list[str]
    unknown: list[str]
    format_error: bool
    finish_reason: str | None = Field(description="the server's finish_reason: stop, length, ...")
    prompt_tokens: int
    completion_tokens: int
    latency: float
    retries: int
    frames: list[str] | None = Field(default=None, description="digests of the camera frames this request sent")
    cached: bool = Field(default=False, description="the reply came from the reply cache (--cache), not the server")
    reasoning: str | None = Field(default=None, description="a reasoning model's reasoning_content, kept apart from the plan")
    reply_characters: int | None = Field(default=None, description="the reply's full length when it was cut to its first 8,000 characters")


class TrajectoryRecord(BaseModel):
    """One played episode, for every kind of agent."""

    model_config = ConfigDict(extra="forbid")

    split: str = Field(pattern=SPLIT_NAME_PATTERN)  # split and episode id become path parts of what report writes
    episode_id: str = Field(pattern=EPISODE_ID_PATTERN)
    repeat: int = Field(default=0, ge=0)
    instruction: str
    house_id: str
    goal_pddl: str
    reference_steps: int = Field(description="length of the stored optimal plan")
    subgoals: int = Field(description="subgoals along the stored optimal plan")
    steps: list[StepRecord]
    steps_taken: int = Field(description="skills actually run (STOP included)")
    success: bool
    end: EndReason
    subgoals_reached: int
    goal_facts: list[GoalFact]
    label: FailureLabel | None = None
    explanation: str | None = None
    disturbed: list[str] = Field(default_factory=list, description="objects the goal does not name left off their receptacle at the end")
    goal_instances: int | None = Field(default=None, description="\"all the X\" episodes: how many X the goal covers")
    budget: int | None = Field(default=None, ge=1, description="the skill table's budget, when it is not the paper's 32")
    started: datetime
    finished: datetime
    # language-model runs only
    messages: list[Message] | None = None
    requests: list[RequestRecord] | None = None
    format_errors: int = 0
    prompt_tokens: int = 0
    completion_tokens: int = 0
    retries: int = 0
    gave_up: str | None = None
    frames: list[str] | None = Field(default=None, description="digests of every camera frame of the episode (frames/ under the log)")

    @property
    def key(self) -> tuple[str, str, int]:
        """What identifies the play in a run: split, episode and repeat."""
        return self.split, self.episode_id, self.repeat

    def line(self) -> str:
        """The record as one JSON line of trajectories.jsonl (without the newline); unset llm fields are left out."""
        return self.model_dump_json(exclude_none=True)


def now() -> datetime:
    """The current time in UTC, as records stamp it."""
    return datetime.now(timezone.utc)
