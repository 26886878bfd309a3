"""`evaluate --agent llm --observation image|both`: a real chat server receives the camera frame as a base64 PNG part.

The scripted model first walks to a receptacle holding objects (so a text feedback line would name
them), then answers with the stored plan.
"""

from __future__ import annotations

import base64
import io
import json
import re
from pathlib import Path
from typing import Any

from PIL import Image

from langbench.episodes import Episode
from langbench.world import load_catalogue
from langbench.env.llm.loopback import Answer, ChatServer, instruction_of
from tests.env.llm_helpers import evaluate, report_of, stored_plans

CATALOGUE = load_catalogue()
NOUNS = re.compile(r"\b(" + "|".join(sorted({re.escape(w) for c in CATALOGUE.categories.values() for w in (c.noun, c.plural_noun)},
                                            key=len, reverse=True)) + r")\b", re.IGNORECASE)
SIZE = 96


def first_look(episodes: list[Episode]) -> dict[str, str]:
    """Per instruction: a surface of the house with objects on it, where the robot walks first."""
    looks = {}
    for episode in episodes:
        surfaces = {r.name for r in episode.receptacles if r.kind == "surface"}
        looks[episode.instruction] = next(o.receptacle for o in episode.objects if o.receptacle in surfaces)
    return looks


def look_then_solve(episodes: list[Episode]) -> Any:
    plans, looks = stored_plans(episodes), first_look(episodes)

    def respond(body: dict[str, Any]) -> Answer:
        instruction = instruction_of(body)
        if not any(m["role"] == "assistant" for m in body["messages"]):
            return f"nav({looks[instruction]})"
        return "\n".join(plans[instruction])

    return respond


def images(message: dict[str, Any]) -> list[Image.Image]:
    if not isinstance(message["content"], list):
        return []
    found = []
    for part in message["content"]:
        if part["type"] == "image_url":
            url = part["image_url"]["url"]
            assert url.startswith("data:image/png;base64,")
            found.append(Image.open(io.BytesIO(base64.b64decode(url.split(",", 1)[1]))))
    return found


def text_of(message: dict[str, Any]) -> str:
    content = message["content"]
    return content if isinstance(content, str) else " ".join(p["text"] for p in content if p["type"] == "text")


def feedback_texts(body: dict[str, Any]) -> list[str]:
    """The user messages after the instruction: the environment's feedback."""
    users = [m for m in body["messages"] if m["role"] == "user"]
    return [text_of(m) for m in users[1:]]


def run(env_root: Path, env_episodes: list[Episode], observation: str, *extra: str) -> tuple[dict[str, Any], list[dict[str, Any]]]:
    with ChatServer(look_then_solve(env_episodes[:3])) as server:
        report = report_of(evaluate(server, env_root, "--json", "--max-episodes", "3", "--observation", observation,
                                    "--image-size", str(SIZE), "--concurrency", "1", *extra))
        return report, server.bodies


def test_image_mode_sends_a_png_of_the_asked_size_and_no_object_names(env_root: Path, env_episodes: list[Episode]) -> None:
    report, bodies = run(env_root, env_episodes, "image")
    assert report["splits"]["train"]["success_rate"] == 1.0
    assert len(bodies) == 6  # look, then solve, in each of 3 episodes
    for body in bodies:
        frames = [image for m in body["messages"] for image in images(m)]
        assert len(frames) == 1 and frames[0].format == "PNG" and frames[0].size == (SIZE, SIZE)  # --image-history 1
        assert images(body["messages"][-1]), "the newest message carries the current frame"
        assert "picture from the robot's camera" in body["messages"][0]["content"] and "find them in the picture" in body["messages"][0]["content"]
        for text in feedback_texts(body):
            assert "You see" not in text and not NOUNS.search(text), text
    assert any(feedback_texts(body) for body in bodies)  # some requests did carry feedback to check


def test_text_mode_names_the_objects_the_image_mode_leaves_out(env_root: Path, env_episodes: list[Episode]) -> None:
    _, bodies = run(env_root, env_episodes, "text")
    feedback = [text for body in bodies for text in feedback_texts(body)]
    assert feedback and all("You see" in text and NOUNS.search(text) for text in feedback)
    assert not any(images(m) for body in bodies for m in body["messages"])


def test_both_mode_sends_the_frame_and_the_object_list(env_root: Path, env_episodes: list[Episode]) -> None:
    _, bodies = run(env_root, env_episodes, "both")
    assert all(images(body["messages"][-1])[0].size == (SIZE, SIZE) for body in bodies)
    feedback = [text for body in bodies for text in feedback_texts(body)]
    assert feedback and all("You see" in text for text in feedback)
    assert "find them in the picture" not in bodies[0]["messages"][0]["content"]


def test_image_history_and_frames_in_the_log(env_root: Path, env_episodes: list[Episode], tmp_path: Path) -> None:
    log = tmp_path / "log"
    _, bodies = run(env_root, env_episodes, "image", "--image-history", "2", "--log-dir", str(log))
    assert [sum(len(images(m)) for m in body["messages"]) for body in bodies] == [1, 2] * 3
    assert any("no longer shown" not in text_of(m) for body in bodies for m in body["messages"])
    lines = (log / "trajectories.jsonl").read_text().splitlines()
    assert "base64" not in "".join(lines)  # records name frames, the PNGs live apart
    assert json.loads((log / "run.json").read_text())["observation"] == "image"
    for record in map(json.loads, lines):
        directory = log / "frames" / record["split"] / record["episode_id"]
        assert sorted(p.stem for p in directory.glob("*.png")) == sorted(record["frames"]) and len(record["frames"]) == 2
        assert [len(r["frames"]) for r in record["requests"]] == [1, 2]
        assert all(Image.open(directory / f"{name}.png").size == (SIZE, SIZE) for name in record["frames"])
