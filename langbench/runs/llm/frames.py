"""Camera frames for vision-language models: what a message carries (`--observation`), PNG parts, and where logs keep them.

The paper's ZS-Flamingo and the peers used for VLMs (EmbodiedBench, BALROG) send the current frame
as a base64 PNG in an OpenAI `image_url` part. Our camera takes one or more views per step (the
overview, then close-ups of objects it draws too small: env.views()); each is sent as its own
image part after a text part saying what it shows ("View 2 of 3: close-up of the sofa, left.").
`text` sends today's feedback line; `image` sends the views with every feedback message and
leaves the objects seen out of the line (the model must find them in the pictures); `both` sends
the full line and the views. Only the views of the last `history` steps (messages) of a
conversation are sent; earlier ones become a short text note each. A trajectory record names its
frames by digest; the frames themselves are written once per episode under the log directory
(`frames/<split>/<episode id>/<digest>.png`), not inside every record.
"""

from __future__ import annotations

import base64
import enum
import hashlib
import io
from collections.abc import Sequence
from typing import Any

import numpy as np

from langbench.runs.llm.prompt import CAMERA_NOTE, FIND_IN_PICTURE
from langbench.errors import LangbenchError, install_hint

FRAME_SCHEME = "frame:"  # an image part in a stored conversation: frame:<digest>, the PNG is in the frames directory
DROPPED = "(an earlier camera frame, no longer shown)"
VIEW_LINE = "View {number} of {count}: {label}."


class Observation(str, enum.Enum):
    """What each message to the model carries."""

    TEXT = "text"
    IMAGE = "image"
    BOTH = "both"

    @property
    def sends_frames(self) -> bool:
        return self is not Observation.TEXT

    @property
    def lists_objects(self) -> bool:
        return self is not Observation.IMAGE


CAMERA_NOTE_FOR = {Observation.TEXT: "", Observation.IMAGE: CAMERA_NOTE + FIND_IN_PICTURE, Observation.BOTH: CAMERA_NOTE}  # appended to the system prompt


def png(rgb: np.ndarray) -> bytes:
    """A frame (height x width x 3, uint8) as PNG bytes."""
    try:
        from PIL import Image
    except ImportError:
        raise LangbenchError(f"--observation image|both needs Pillow: {install_hint('llm')}") from None
    buffer = io.BytesIO()
    Image.fromarray(np.ascontiguousarray(rgb, dtype=np.uint8), "RGB").save(buffer, format="PNG")
    return buffer.getvalue()


def digest(data: bytes) -> str:
    """The name a frame goes by in records and on disk: the first 16 hex digits of its PNG's sha256."""
    return hashlib.sha256(data).hexdigest()[:16]


def user_message(text: str, views: Sequence[tuple[str, str]] = ()) -> dict[str, Any]:
    """A user message: plain text, or text and, per view (label, digest), a line naming it and a reference to its stored frame."""
    if not views:
        return {"role": "user", "content": text}
    parts: list[dict[str, Any]] = [{"type": "text", "text": text}]
    for number, (label, frame) in enumerate(views, 1):
        parts += [{"type": "text", "text": VIEW_LINE.format(number=number, count=len(views), label=label)},
                  {"type": "image_url", "image_url": {"url": FRAME_SCHEME + frame}}]
    return {"role": "user", "content": parts}


def _frame_of(part: dict[str, Any]) -> str | None:
    url = part.get("image_url", {}).get("url", "") if part.get("type") == "image_url" else ""
    return url[len(FRAME_SCHEME):] if url.startswith(FRAME_SCHEME) else None


def outgoing(messages: list[dict[str, Any]], frames: dict[str, bytes], history: int) -> tuple[list[dict[str, Any]], list[str]]:
    """The messages as sent: the frames of the last `history` messages that carry frames as base64 PNG data URLs, older ones a text note.

    Returns the messages and the digests of the frames they carry, oldest first.
    """
    with_frames = [k for k, m in enumerate(messages) if isinstance(m["content"], list) and any(_frame_of(part) for part in m["content"])]
    keep = set(with_frames[len(with_frames) - history:])
    sent, carried = [], []
    for number, message in enumerate(messages):
        if not isinstance(message["content"], list):
            sent.append(message)
            continue
        parts = []
        for part in message["content"]:
            frame = _frame_of(part)
            if frame is None:
                parts.append(part)
            elif number in keep:
                url = "data:image/png;base64," + base64.b64encode(frames[frame]).decode("ascii")
                parts.append({"type": "image_url", "image_url": {"url": url}})
                carried.append(frame)
            else:
                parts.append({"type": "text", "text": DROPPED})
        sent.append({**message, "content": parts})
    return sent, carried
