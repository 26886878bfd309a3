"""The paper's two zero-shot protocols, one episode at a time (appendix, Zero-Shot Baseline Details).

`plan` (ZS-LLaMA): one request; the whole plan runs until STOP, its end, or the 32-skill budget.
`replan` (ZS-ChatGPT): a chat. After a failed skill, and when a plan runs out without success, the
environment's feedback line goes back as a user message and the model answers with a new plan; an
answer without a skill is a format error, fed back the same way. The budget counts executed skills;
requests are bounded by it too, so a model that only ever answers prose still ends.
"""

from __future__ import annotations

import enum
from typing import Any

from langbench.env.env import LanguageRearrangementEnv
from langbench.env.evaluate import EpisodeOutcome
from langbench.env.llm.client import ChatClient, GaveUp
from langbench.env.llm.frames import CAMERA_NOTE_FOR, Observation, digest, outgoing, png, user_message
from langbench.env.llm.parser import SkillParser
from langbench.env.llm.prompt import AFTER_FAILURE, AFTER_FORMAT_ERROR, AFTER_PLAN, Prompt
from langbench.planning.solve import MAX_STEPS


class Protocol(enum.Enum):
    PLAN = "plan"
    REPLAN = "replan"


async def play_episode(
    env: LanguageRearrangementEnv, index: int, protocol: Protocol, client: ChatClient, prompt: Prompt, parser: SkillParser,
    seeing: Observation = Observation.TEXT, image_history: int = 1, frames: dict[str, bytes] | None = None,
) -> dict[str, Any]:
    """Play episode `index` of `env` and return its trajectory record (see `outcome` for the score).

    `messages` is the whole conversation; request i sent its first `requests[i]["sent"]` messages.
    With `seeing` image or both (`env` made with rgb=True), the instruction and every feedback message
    carry the current frame; the record names frames by digest (`requests[i]["frames"]`, sent with
    request i) and `frames`, when given, receives their PNGs by digest.
    """
    observation, info = env.reset(options={"episode_index": index})
    episode = env.episode
    action_index = {name: i for i, name in enumerate(env.action_names)}
    pictures: dict[str, bytes] = {} if frames is None else frames

    def frame_of(current: dict[str, Any]) -> str | None:
        if not seeing.sends_frames:
            return None
        data = png(current["rgb"])
        name = digest(data)
        pictures.setdefault(name, data)
        return name

    messages: list[dict[str, Any]] = list(prompt.messages(episode, env.catalogue, CAMERA_NOTE_FOR[seeing]))
    messages[-1] = user_message(messages[-1]["content"], frame_of(observation))
    requests: list[dict[str, Any]] = []
    steps: list[dict[str, Any]] = []
    format_errors = retries = 0
    success, done, gave_up = False, False, None
    max_requests = 1 if protocol is Protocol.PLAN else MAX_STEPS
    while not done and len(requests) < max_requests:
        sent, carried = outgoing(messages, pictures, image_history)
        try:
            reply = await client.chat(sent)
        except GaveUp as exc:
            gave_up, retries = exc.reason, retries + exc.retries
            break
        retries += reply.retries
        parsed = parser.parse(reply.text)
        requests.append({
            "sent": len(messages), "reply": reply.text, "skills": list(parsed.skills), "unknown": list(parsed.unknown),
            "prompt_tokens": reply.prompt_tokens, "completion_tokens": reply.completion_tokens,
            "latency": round(reply.latency, 4), "retries": reply.retries,
            **({"frames": carried} if seeing.sends_frames else {}),
        })
        messages = [*messages, {"role": "assistant", "content": reply.text}]
        follow = AFTER_FORMAT_ERROR if parsed.format_error else AFTER_PLAN
        format_errors += parsed.format_error
        for skill in parsed.skills:
            observation, reward, terminated, truncated, step_info = env.step(action_index[skill])
            steps.append({"skill": skill, "reward": round(reward, 4), "invalid": step_info["invalid"], "feedback": step_info["feedback"]})
            if terminated or truncated:
                success, done = step_info["success"], True
                break
            if step_info["invalid"] and protocol is Protocol.REPLAN:
                follow = AFTER_FAILURE
                break
        if not done and protocol is Protocol.REPLAN:
            messages.append(user_message(follow.format(feedback=observation["feedback"]), frame_of(observation)))
    return {
        "episode_id": episode.episode_id, "split": episode.split, "instruction": episode.instruction,
        "messages": messages, "requests": requests, "steps": steps,
        "success": success, "steps_taken": len(steps) if success else MAX_STEPS, "format_errors": format_errors, "retries": retries,
        "prompt_tokens": sum(r["prompt_tokens"] for r in requests), "completion_tokens": sum(r["completion_tokens"] for r in requests),
        "latency": round(sum(r["latency"] for r in requests), 4), "gave_up": gave_up,
        **({"frames": list(pictures)} if seeing.sends_frames else {}),
    }


def outcome(record: dict[str, Any]) -> EpisodeOutcome:
    """The score of one trajectory record (fresh or read back from a log)."""
    return EpisodeOutcome(
        episode_id=record["episode_id"], success=bool(record["success"]), steps=int(record["steps_taken"]),
        format_errors=int(record["format_errors"]), prompt_tokens=int(record["prompt_tokens"]),
        completion_tokens=int(record["completion_tokens"]), gave_up=record.get("gave_up"),
    )
