"""A chat client over the official `openai` package that survives real servers.

Timeouts, connection errors, 429 and 5xx are retried with exponential backoff and full jitter, at
most `max_tries` times per request; then the request gives up with a reason (the episode fails, the
run goes on). Bad credentials, an unknown model or a missing endpoint stop the run at once with
`ModelServerError`, and so does a server that could not be reached at all before any reply came. The API key is never part of a message: replies and reasons are scrubbed of it.
"""

from __future__ import annotations

import asyncio
import os
import time
from dataclasses import dataclass
from typing import Any

import numpy as np

from langbench.errors import LangbenchError, ModelServerError, install_hint

DEFAULT_KEY_ENV = "OPENAI_API_KEY"


@dataclass(frozen=True)
class ClientSettings:
    """How to reach the model and how hard to try."""

    model: str
    base_url: str | None = None  # None: the openai client's default (OPENAI_BASE_URL, else api.openai.com)
    api_key_env: str = DEFAULT_KEY_ENV
    temperature: float = 0.0
    seed: int | None = None
    timeout: float = 120.0  # seconds per request
    max_tries: int = 6
    retry_delay: float = 1.0  # seconds before the first retry; doubles each time, capped at 60 s
    max_tokens: int | None = None


@dataclass(frozen=True)
class Reply:
    """One answered request: the raw text and what it cost."""

    text: str
    prompt_tokens: int
    completion_tokens: int
    latency: float  # seconds, retries included
    retries: int
    finish_reason: str | None = None  # the server's: stop, length, content_filter, ...


class GaveUp(Exception):
    """A request that failed `max_tries` times (or was refused for this episode alone); `reason` says why."""

    def __init__(self, reason: str, retries: int) -> None:
        self.reason = reason
        self.retries = retries
        super().__init__(reason)


def _openai() -> Any:
    try:
        import openai
    except ImportError:
        raise LangbenchError(f"--agent llm needs the openai client: {install_hint('llm')}") from None
    return openai


class ChatClient:
    """Sends chat requests for many episodes at once over one AsyncOpenAI connection pool."""

    def __init__(self, settings: ClientSettings) -> None:
        openai = _openai()
        self.settings = settings
        self._key = os.environ.get(settings.api_key_env, "")
        self._errors = openai
        # max_retries=0: retries are ours, bounded and counted into the log
        self._client = openai.AsyncOpenAI(api_key=self._key or "no-key", base_url=settings.base_url, max_retries=0, timeout=settings.timeout)
        self.base_url = str(self._client.base_url)
        self._jitter = np.random.default_rng()
        self._answered = False  # some request of this run got a reply: the server exists

    def scrub(self, text: str) -> str:
        """`text` with the API key replaced, so that no log or message can carry it."""
        return text.replace(self._key, "***") if len(self._key) >= 4 else text

    async def chat(self, messages: list[dict[str, Any]]) -> Reply:
        """The model's answer to `messages`; raises GaveUp after the bounded retries, ModelServerError on refusal."""
        openai, settings = self._errors, self.settings
        started = time.perf_counter()
        extra: dict[str, Any] = {}
        if settings.seed is not None:
            extra["seed"] = settings.seed
        if settings.max_tokens is not None:
            extra["max_tokens"] = settings.max_tokens
        reason, unreachable, wait = "", False, 0.0
        for attempt in range(settings.max_tries):
            try:
                response = await self._client.chat.completions.create(
                    model=settings.model, messages=messages, temperature=settings.temperature, **extra)  # type: ignore[arg-type]
            except (openai.AuthenticationError, openai.PermissionDeniedError) as exc:
                raise ModelServerError(f"the server refused the credentials (HTTP {exc.status_code}); "
                                       f"set ${settings.api_key_env} to a valid key", self.base_url) from None
            except openai.NotFoundError as exc:
                raise ModelServerError(f"model {settings.model!r} or its chat endpoint was not found (HTTP {exc.status_code}): "
                                       "check --model and --base-url", self.base_url) from None
            except (openai.RateLimitError, openai.InternalServerError, openai.APIConnectionError) as exc:
                reason, unreachable = self._reason(exc), isinstance(exc, openai.APIConnectionError) and not isinstance(exc, openai.APITimeoutError)
                wait = _retry_after(exc)
            except openai.APIStatusError as exc:  # other 4xx: this request is wrong, retrying will not help
                if not self._answered:  # before any answer it is the run's settings the server refuses, for every episode
                    raise ModelServerError(f"the server refused the first request ({self._reason(exc)}); check --model, "
                                           "--temperature and --seed against what it accepts", self.base_url) from None
                raise GaveUp(self._reason(exc), attempt) from None
            except openai.APIError as exc:  # a reply that is not a chat completion
                raise GaveUp(self._reason(exc), attempt) from None
            else:
                self._answered = True
                choice = response.choices[0] if response.choices else None
                usage = response.usage
                return Reply(
                    text=self.scrub((choice.message.content or "") if choice else ""),
                    prompt_tokens=usage.prompt_tokens if usage else 0,
                    completion_tokens=usage.completion_tokens if usage else 0,
                    latency=time.perf_counter() - started,
                    retries=attempt,
                    finish_reason=choice.finish_reason if choice else None,
                )
            if attempt + 1 < settings.max_tries:
                await asyncio.sleep(max(wait, self._backoff(attempt)))
        if unreachable and not self._answered:
            raise ModelServerError(f"cannot reach the server after {settings.max_tries} tries ({reason}): check --base-url", self.base_url)
        raise GaveUp(f"gave up after {settings.max_tries} tries: {reason}", settings.max_tries - 1)

    def _backoff(self, attempt: int) -> float:
        """Full jitter: uniform in [0, delay * 2**attempt], the cap at 60 s (a server's Retry-After is waited at least)."""
        return float(self._jitter.uniform(0.0, min(60.0, self.settings.retry_delay * 2**attempt)))

    def _reason(self, exc: Exception) -> str:
        status = getattr(exc, "status_code", None)
        kind = f"HTTP {status}" if status else type(exc).__name__
        return self.scrub(f"{kind}: {exc}")[:300]

    async def close(self) -> None:
        await self._client.close()


def _retry_after(exc: Exception) -> float:
    """The seconds a 429 or 503 reply's Retry-After header asks for (at most 60), else 0."""
    response = getattr(exc, "response", None)
    try:
        return min(60.0, max(0.0, float(response.headers.get("retry-after", 0)))) if response is not None else 0.0
    except ValueError:  # an HTTP date instead of seconds: fall back to our own backoff
        return 0.0
