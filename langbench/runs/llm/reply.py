"""Read a chat server's HTTP 200 body as a reply, whatever it holds; anything else is a `MalformedReply`.

A body is a chat completion (JSON) or a stream of them (server-sent events, `data: {...}` lines up to
`data: [DONE]`, which streaming-only servers send even when asked for one object). The plan is read from
the message's `content`; a reasoning model's `reasoning_content` (or `reasoning`) is kept apart, and so
is the text of `<think>...</think>` blocks inside the content (servers that leave the model's thinking in
it), so that no skill named while thinking is read as the plan; an empty content is an answer without a
skill (a format error for the caller), never a crash. Each way a
body can be wrong (not UTF-8, not JSON, `choices` not a list, no `message`, `content` an int, token counts
that are not integers, a stream cut off before its end) is a `MalformedReply` naming what was wrong.
"""

from __future__ import annotations

import json
import re
from dataclasses import dataclass
from typing import Any

MAX_BODY = 4 * 1024 * 1024  # bytes of one reply body read at most; a larger one is malformed
MAX_TEXT = 8_000  # characters of a reply kept, sent back and logged (a plan of 32 skills needs under 1,000)
REASONING_FIELDS = ("reasoning_content", "reasoning")
THINK_BLOCK = re.compile(r"<think>(.*?)(?:</think>|\Z)", re.DOTALL | re.IGNORECASE)  # an unclosed block (a reply cut by
# max_tokens) runs to the end
THINK_END = re.compile(r"</think>", re.IGNORECASE)


class MalformedReply(Exception):
    """An HTTP 200 body that is not a chat completion; the message says what was wrong."""


@dataclass(frozen=True)
class Answer:
    """What one reply says and what it cost, as the server reported it."""

    text: str
    reasoning: str
    prompt_tokens: int
    completion_tokens: int
    finish_reason: str | None
    truncated: int = 0  # the reply's length in characters when it was cut to MAX_TEXT, else 0


def read_body(body: bytes) -> Answer:
    """The answer in a chat-completion body, JSON or server-sent events; raises MalformedReply."""
    try:
        text = body.decode("utf-8")
    except UnicodeDecodeError:
        raise MalformedReply("the reply is not UTF-8") from None
    stripped = text.lstrip()
    if not stripped:
        raise MalformedReply("the reply is empty")
    if stripped.startswith(("data:", "event:", ":")):
        return _read_events(stripped)
    return _answer([_json(stripped)], streamed=False)


def _json(text: str) -> dict[str, Any]:
    try:
        value = json.loads(text)
    except ValueError:
        start = text[:40].replace("\n", " ")
        raise MalformedReply(f"the reply is not JSON (it starts {start!r})") from None
    if not isinstance(value, dict):
        raise MalformedReply(f"the reply is a JSON {type(value).__name__}, not an object")
    return value


def _read_events(text: str) -> Answer:
    chunks, done = [], False
    for line in text.splitlines():
        if not line.startswith("data:"):
            continue  # event names, ids, comments and the blank lines between events
        data = line[5:].strip()
        if data == "[DONE]":
            done = True
            break
        chunks.append(_json(data))
    if not done:
        raise MalformedReply("the reply stream ended before data: [DONE]")
    if not chunks:
        raise MalformedReply("the reply stream holds no completion")
    return _answer(chunks, streamed=True)


def _answer(objects: list[dict[str, Any]], streamed: bool) -> Answer:
    """One answer from a completion object, or from the chunks of a stream (deltas joined in order)."""
    texts: list[str] = []
    reasoning: list[str] = []
    finish: str | None = None
    prompt_tokens = completion_tokens = 0
    saw_choice = False
    for obj in objects:
        if "error" in obj and "choices" not in obj:
            raise MalformedReply(f"the reply is an error object: {str(obj['error'])[:200]}")
        choices = obj.get("choices", [] if streamed else None)
        if not isinstance(choices, list):
            raise MalformedReply(f"'choices' is {_kind(choices)}, not a list")
        if choices:
            choice = choices[0]
            if not isinstance(choice, dict):
                raise MalformedReply(f"a choice is {_kind(choice)}, not an object")
            field = "delta" if streamed else "message"
            message = choice.get(field)
            if not isinstance(message, dict):
                raise MalformedReply(f"the choice has no '{field}' object")
            texts.append(_text(message, "content"))
            reasoning.append(next((_text(message, f) for f in REASONING_FIELDS if message.get(f) is not None), ""))
            finish = choice.get("finish_reason") if isinstance(choice.get("finish_reason"), str) else finish
            saw_choice = True
        usage = obj.get("usage")
        if usage is not None:
            prompt_tokens, completion_tokens = _tokens(usage)
    if not saw_choice:
        raise MalformedReply("the reply has no choice")
    content, thought = split_thinking("".join(texts))
    reasoning_text = "\n".join(part for part in ("".join(reasoning), thought) if part)
    return Answer(content[:MAX_TEXT], reasoning_text[:MAX_TEXT], prompt_tokens, completion_tokens, finish,
                  len(content) if len(content) > MAX_TEXT else 0)


def split_thinking(content: str) -> tuple[str, str]:
    """The content without its `<think>...</think>` blocks, and their text: the plan, and the reasoning to log apart.

    A `</think>` with no `<think>` before it closes a block the chat template opened in the prompt (as
    DeepSeek-R1's does), so everything before it is thinking too.
    """
    thoughts = []
    end = THINK_END.search(content)
    if end is not None and "<think>" not in content[:end.start()].lower():
        thoughts.append(content[:end.start()])
        content = content[end.end():]

    def keep(match: re.Match[str]) -> str:
        thoughts.append(match.group(1))
        return ""

    content = THINK_BLOCK.sub(keep, content)
    return content, "\n".join(text.strip() for text in thoughts if text.strip())


def _text(message: dict[str, Any], field: str) -> str:
    value = message.get(field)
    if value is None:
        return ""
    if not isinstance(value, str):
        raise MalformedReply(f"'{field}' is {_kind(value)}, not a string")
    return value


def _tokens(usage: Any) -> tuple[int, int]:
    if not isinstance(usage, dict):
        raise MalformedReply(f"'usage' is {_kind(usage)}, not an object")
    counts = []
    for field in ("prompt_tokens", "completion_tokens"):
        value = usage.get(field, 0)
        if value is None:
            value = 0
        if isinstance(value, bool) or not isinstance(value, int) or value < 0:
            raise MalformedReply(f"'usage.{field}' is {_kind(value)}, not a count")
        counts.append(value)
    return counts[0], counts[1]


def _kind(value: Any) -> str:
    return f"{type(value).__name__} {json.dumps(value)[:40]}" if value is not None else "null"
