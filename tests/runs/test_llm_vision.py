"""`evaluate --agent llm --observation image|both`: a real chat server receives every camera view of a step as a base64 PNG part.

The scripted model first walks to a receptacle holding objects (so a text feedback line would name
them), then answers with the stored plan. Each view comes after a line saying what it shows.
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
from langbench.runs.llm.frames import DROPPED, outgoing, user_message
from langbench.runs.llm.loopback import Answer, ChatServer, instruction_of
from tests.runs.llm_helpers import evaluate, report_of, stored_plans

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


VIEW_LINE = re.compile(r"^View (\d+) of (\d+): (.+)\.$")


def view_lines(message: dict[str, Any]) -> list[tuple[int, int, str]]:
    """The (number, count, label) lines before the message's images (or before the notes that replaced them)."""
    if not isinstance(message["content"], list):
        return []
    return [(int(m[1]), int(m[2]), m[3]) for part in message["content"] if part["type"] == "text" and (m := VIEW_LINE.match(part["text"]))]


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
        newest = body["messages"][-1]
        frames = [image for m in body["messages"] for image in images(m)]
        assert frames == images(newest), "--image-history 1: the newest message's views, and no older ones"
        assert all(f.format == "PNG" and f.size == (SIZE, SIZE) for f in frames)
        lines = view_lines(newest)
        assert [(n, c) for n, c, _ in lines] == [(k, len(frames)) for k in range(1, len(frames) + 1)], lines
        assert "pictures from the robot's camera" in body["messages"][0]["content"] and "find them in the pictures" in body["messages"][0]["content"]
        for text in feedback_texts(body):
            assert "You see" not in text and not NOUNS.search(text), text  # the view lines name places, never objects
    assert any(feedback_texts(body) for body in bodies)  # some requests did carry feedback to check


def test_text_mode_names_the_objects_the_image_mode_leaves_out(env_root: Path, env_episodes: list[Episode]) -> None:
    _, bodies = run(env_root, env_episodes, "text")
    feedback = [text for body in bodies for text in feedback_texts(body)]
    assert feedback and all("You see" in text and NOUNS.search(text) for text in feedback)
    assert not any(images(m) for body in bodies for m in body["messages"])


def test_both_mode_sends_the_frame_and_the_object_list(env_root: Path, env_episodes: list[Episode]) -> None:
    _, bodies = run(env_root, env_episodes, "both")
    assert all(images(body["messages"][-1]) and all(f.size == (SIZE, SIZE) for f in images(body["messages"][-1])) for body in bodies)
    feedback = [text for body in bodies for text in feedback_texts(body)]
    assert feedback and all("You see" in text for text in feedback)
    assert "find them in the pictures" not in bodies[0]["messages"][0]["content"]


def test_image_history_and_frames_in_the_log(env_root: Path, env_episodes: list[Episode], tmp_path: Path) -> None:
    log = tmp_path / "log"
    _, bodies = run(env_root, env_episodes, "image", "--image-history", "2", "--log-dir", str(log))
    for body in bodies:  # --image-history counts steps: every view of the last two messages with views
        with_views = [m for m in body["messages"] if view_lines(m)]
        assert [len(images(m)) for m in with_views[-2:]] == [len(view_lines(m)) for m in with_views[-2:]]
        assert not any(images(m) for m in with_views[:-2])
    assert [sum(bool(images(m)) for m in body["messages"]) for body in bodies] == [1, 2] * 3
    lines = (log / "trajectories.jsonl").read_text().splitlines()
    assert "base64" not in "".join(lines)  # records name frames, the PNGs live apart
    assert json.loads((log / "run.json").read_text())["observation"] == "image"
    for record, (first, second) in zip(map(json.loads, lines), zip(bodies[::2], bodies[1::2])):
        directory = log / "frames" / record["split"] / record["episode_id"]
        assert sorted(p.stem for p in directory.glob("*.png")) == sorted(record["frames"])
        sent = [sum(len(images(m)) for m in body["messages"]) for body in (first, second)]
        assert [len(r["frames"]) for r in record["requests"]] == sent and len(set(record["frames"])) == len(record["frames"])
        assert all(Image.open(directory / f"{name}.png").size == (SIZE, SIZE) for name in record["frames"])
        views = [m for m in record["messages"] if isinstance(m["content"], list)]  # the stored conversation names each view's frame
        urls = [p["image_url"]["url"] for m in views for p in m["content"] if p["type"] == "image_url"]
        assert urls and all(url.startswith("frame:") and url[6:] in record["frames"] for url in urls)


def test_image_history_counts_steps_not_images() -> None:
    frames = {name: name.encode() for name in "abcdef"}
    messages = [{"role": "system", "content": "rules"},
                user_message("Instruction: tidy up", [("the room from above", "a")]),
                {"role": "assistant", "content": "nav(sofa)"},
                user_message("At the sofa.", [("the whole sofa", "b"), ("close-up of the sofa, left", "c"), ("close-up of the sofa, right", "d")]),
                {"role": "assistant", "content": "nav(sink)"},
                user_message("At the sink.", [("the whole sink", "e")])]
    sent, carried = outgoing(messages, frames, history=2)
    assert carried == ["b", "c", "d", "e"]  # every view of the last two steps
    assert view_lines(sent[3]) == [(1, 3, "the whole sofa"), (2, 3, "close-up of the sofa, left"), (3, 3, "close-up of the sofa, right")]
    assert [p["text"] for p in sent[1]["content"]] == ["Instruction: tidy up", "View 1 of 1: the room from above.", DROPPED]
    assert outgoing(messages, frames, history=1)[1] == ["e"]
