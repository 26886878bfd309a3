"""The paper's two zero-shot protocols, one episode at a time (appendix, Zero-Shot Baseline Details).

`plan` (ZS-LLaMA): one request; the whole plan runs until STOP, its end, or the 32-skill budget.
`replan` (ZS-ChatGPT): a chat. After a failed skill, and when a plan runs out without success, the
environment's feedback line goes back as a user message and the model answers with a new plan; an
answer without a skill is a format error, fed back the same way. The budget counts executed skills;
requests are bounded by it too, so a model that only ever answers prose still ends. Repeat r of a run
asks with seed `seed + r`, and its record says which repeat it is.
"""

from __future__ import annotations

import enum
from typing import Any

from langbench.env.env import LanguageRearrangementEnv
from langbench.runs.llm.client import ChatClient, GaveUp
from langbench.runs.llm.frames import CAMERA_NOTE_FOR, Observation, digest, outgoing, png, user_message
from langbench.runs.llm.parser import SkillParser
from langbench.runs.llm.prompt import AFTER_FAILURE, AFTER_FORMAT_ERROR, AFTER_PLAN, Prompt
from langbench.runs.recording import EpisodeRecorder
from langbench.runs.trajectory import Message, RequestRecord, TrajectoryRecord


class Protocol(enum.Enum):
    PLAN = "plan"
    REPLAN = "replan"


async def play_episode(
    env: LanguageRearrangementEnv, index: int, protocol: Protocol, client: ChatClient, prompt: Prompt, parser: SkillParser,
    seeing: Observation = Observation.TEXT, image_history: int = 1, frames: dict[str, bytes] | None = None,
    repeat: int = 0, seed: int | None = None,
) -> TrajectoryRecord:
    """Play episode `index` of `env` and return its trajectory record.

    The record's `messages` is the conversation after the system prompt (run.json holds its template);
    request i sent the system prompt and the first `requests[i].sent - 1` of them. With `seeing` image
    or both, the instruction and every feedback message carry the current step's views (env.views());
    the record names frames by digest (`requests[i].frames`, sent with request i) and `frames`,
    when given, receives their PNGs by digest. Requests carry `seed`; a BudgetExhausted from the client
    goes through: the episode is not finished and has no record.
    """
    observation, info = env.reset(options={"episode_index": index})
    episode = env.episode
    recorder = EpisodeRecorder(env, repeat)
    action_index = {name: i for i, name in enumerate(env.action_names)}
    pictures: dict[str, bytes] = {} if frames is None else frames

    def views() -> list[tuple[str, str]]:
        """The current step's views as (label, digest), their PNGs kept in `pictures`."""
        if not seeing.sends_frames:
            return []
        named = []
        for view in env.views():
            data = png(view.rgb)
            named.append((view.label, digest(data)))
            pictures.setdefault(named[-1][1], data)
        return named

    messages: list[dict[str, Any]] = list(prompt.messages(episode, env.catalogue, CAMERA_NOTE_FOR[seeing], env.domain))
    messages[-1] = user_message(messages[-1]["content"], views())
    requests: list[RequestRecord] = []
    format_errors = retries = 0
    done, gave_up = False, None
    max_requests = 1 if protocol is Protocol.PLAN else env.domain.budget
    while not done and len(requests) < max_requests:
        sent, carried = outgoing(messages, pictures, image_history)
        try:
            reply = await client.chat(sent, seed)
        except GaveUp as exc:
            gave_up, retries = exc.reason, retries + exc.retries
            break
        retries += reply.retries
        parsed = parser.parse(reply.text)
        requests.append(RequestRecord(
            sent=len(messages), reply=reply.text, skills=list(parsed.skills), unknown=list(parsed.unknown),
            format_error=parsed.format_error, finish_reason=reply.finish_reason, prompt_tokens=reply.prompt_tokens,
            completion_tokens=reply.completion_tokens, latency=round(reply.latency, 4), retries=reply.retries,
            frames=carried if seeing.sends_frames else None, cached=reply.cached, reasoning=reply.reasoning or None,
            reply_characters=reply.truncated or None,
        ))
        messages = [*messages, {"role": "assistant", "content": reply.text}]
        follow = AFTER_FORMAT_ERROR if parsed.format_error else AFTER_PLAN
        format_errors += parsed.format_error
        for skill in parsed.skills:
            observation, reward, terminated, truncated, step_info = env.step(action_index[skill])
            recorder.step(skill, reward, terminated, truncated, step_info)
            if terminated or truncated:
                done = True
                break
            if step_info["invalid"] and protocol is Protocol.REPLAN:
                follow = AFTER_FAILURE
                break
        if not done and protocol is Protocol.REPLAN:
            messages.append(user_message(follow.format(feedback=observation["feedback"]), views()))
    return recorder.finish(
        gave_up=gave_up, messages=[Message(**m) for m in messages[1:]], requests=requests, format_errors=format_errors,
        retries=retries, prompt_tokens=sum(r.prompt_tokens for r in requests),
        completion_tokens=sum(r.completion_tokens for r in requests), frames=list(pictures) if seeing.sends_frames else None,
    )
