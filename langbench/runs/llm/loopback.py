"""A real OpenAI-compatible chat server on 127.0.0.1: for tests, benchmarks and trying a setup without a model.

It runs http.server in a thread on a real socket; the real `openai` client talks to it over HTTP.
`respond(body)` gets each request's JSON body and returns the reply text, (status, JSON body) to play an
error, (status, JSON body, extra headers), or a `Raw` body sent as it is (malformed, streamed, dripped).
It counts and keeps every request it received.
"""

from __future__ import annotations

import json
import threading
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from http.server import BaseHTTPRequestHandler, ThreadingHTTPServer
from typing import Any



@dataclass(frozen=True)
class Raw:
    """A 200 reply sent byte for byte: `drip` seconds between single bytes plays a server that trickles; `cut` bytes
    of it, then the connection closed (its Content-Length still the whole body's), one that dies mid-body."""

    body: bytes
    content_type: str = "application/json"
    drip: float = 0.0
    headers: dict[str, str] = field(default_factory=dict)
    cut: int | None = None


Answer = str | Raw | tuple[int, dict[str, Any]] | tuple[int, dict[str, Any], dict[str, str]]


def completion(text: str, prompt_tokens: int = 7, completion_tokens: int = 3) -> dict[str, Any]:
    return {
        "id": "chatcmpl-test", "object": "chat.completion", "created": 0, "model": "scripted",
        "choices": [{"index": 0, "message": {"role": "assistant", "content": text}, "finish_reason": "stop"}],
        "usage": {"prompt_tokens": prompt_tokens, "completion_tokens": completion_tokens, "total_tokens": prompt_tokens + completion_tokens},
    }


def events(text: str, reasoning: str = "", prompt_tokens: int = 7, completion_tokens: int = 3) -> Raw:
    """`text` as a server-sent event stream, eight characters a chunk, usage in the last chunk, then data: [DONE]."""
    def chunk(delta: dict[str, Any], finish: str | None = None, usage: dict[str, int] | None = None) -> bytes:
        choices = [{"index": 0, "delta": delta, "finish_reason": finish}] if usage is None else []
        obj = {"id": "chatcmpl-test", "object": "chat.completion.chunk", "created": 0, "model": "scripted", "choices": choices}
        if usage is not None:
            obj["usage"] = usage
        return b"data: " + json.dumps(obj).encode() + b"\n\n"

    parts = [chunk({"role": "assistant", "reasoning_content": reasoning} if reasoning else {"role": "assistant"})]
    parts += [chunk({"content": text[start:start + 8]}) for start in range(0, len(text), 8)]
    parts += [chunk({}, "stop"), chunk({}, usage={"prompt_tokens": prompt_tokens, "completion_tokens": completion_tokens,
                                                   "total_tokens": prompt_tokens + completion_tokens}), b"data: [DONE]\n\n"]
    return Raw(b"".join(parts), "text/event-stream")


def error(status: int, message: str) -> tuple[int, dict[str, Any]]:
    return status, {"error": {"message": message, "type": "test", "code": None}}


class _QuietServer(ThreadingHTTPServer):
    def handle_error(self, request: Any, client_address: Any) -> None:
        """A client that hangs up (a cancelled or killed run) is normal here."""


class ChatServer:
    """Serves /v1/chat/completions from `respond`; keeps every request body it received."""

    def __init__(self, respond: Callable[[dict[str, Any]], Answer], latency: float = 0.0) -> None:
        self.respond = respond
        self.latency = latency
        self.bodies: list[dict[str, Any]] = []
        self.headers: list[dict[str, str]] = []
        self.arrivals: list[float] = []  # time.monotonic() of each request
        self._lock = threading.Lock()
        self.closed = threading.Event()  # set on exit: a dripping reply stops
        server = self

        class Handler(BaseHTTPRequestHandler):
            protocol_version = "HTTP/1.1"
            disable_nagle_algorithm = True  # headers and body go out in two writes: no 40 ms delayed-ACK stall

            def do_POST(self) -> None:  # noqa: N802 (http.server's name)
                body = json.loads(self.rfile.read(int(self.headers["Content-Length"])))
                with server._lock:
                    server.bodies.append(body)
                    server.headers.append({k.lower(): v for k, v in self.headers.items()})
                    server.arrivals.append(time.monotonic())
                if server.latency:
                    time.sleep(server.latency)
                answer = server.respond(body)
                if isinstance(answer, Raw):
                    self._send(200, answer.body, answer.content_type, answer.headers, answer.drip, answer.cut)
                    return
                status, payload, *extra = (200, completion(answer)) if isinstance(answer, str) else answer
                self._send(status, json.dumps(payload).encode(), "application/json", extra[0] if extra else {}, 0.0)

            def _send(self, status: int, data: bytes, content_type: str, headers: dict[str, str], drip: float,
                      cut: int | None = None) -> None:
                self.send_response(status)
                for name, value in headers.items():
                    self.send_header(name, value)
                self.send_header("Content-Type", content_type)
                self.send_header("Content-Length", str(len(data)))
                self.end_headers()
                if cut is not None:
                    self.wfile.write(data[:cut])
                    self.wfile.flush()
                    self.close_connection = True  # the server closes the socket with the body unfinished
                    return
                if not drip:
                    self.wfile.write(data)
                    return
                for index in range(len(data)):
                    self.wfile.write(data[index:index + 1])
                    self.wfile.flush()
                    if server.closed.wait(drip):
                        return

            def log_message(self, format: str, *args: Any) -> None:  # quiet
                return None

        self._httpd = _QuietServer(("127.0.0.1", 0), Handler)
        self._httpd.daemon_threads = True
        self._thread = threading.Thread(target=self._httpd.serve_forever, daemon=True)

    @property
    def url(self) -> str:
        return f"http://127.0.0.1:{self._httpd.server_address[1]}/v1"

    def __enter__(self) -> ChatServer:
        self._thread.start()
        return self

    def __exit__(self, *exc: object) -> None:
        self.closed.set()
        self._httpd.shutdown()
        self._httpd.server_close()


def instruction_of(body: dict[str, Any]) -> str:
    """The episode's instruction, from the first user message."""
    first = next(m["content"] for m in body["messages"] if m["role"] == "user")
    if isinstance(first, list):  # text and image parts (--observation image|both)
        first = next(part["text"] for part in first if part["type"] == "text")
    return first.removeprefix("Instruction: ")
