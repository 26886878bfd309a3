"""A chat client over the official `openai` package that survives real servers.

Timeouts, connection errors, 429, 5xx, malformed HTTP 200 bodies and bodies (or streams) cut off before
their end are retried with exponential backoff and full jitter (a `Retry-After` header is waited at
least), at most `max_tries` times per request; then
the request gives up with a reason (the episode fails, the run goes on). `timeout` bounds a whole
request, body included, so a server that drips one byte at a time cannot hold it. Bad credentials, an
unknown model or a missing endpoint stop the run at once with `ModelServerError`, and so does a server
that could not be reached, or refused the first request, before any reply came. The body is read by
`reply.read_body` (JSON or a stream of events); a cache answers repeated requests and the rate limits and
token budget are asked before each one goes. The API key is never part of a message: replies and reasons
are scrubbed of it.
"""

from __future__ import annotations

import asyncio
import importlib
import os
import time
from collections import Counter
from dataclasses import dataclass
from typing import Any

import numpy as np

from langbench.runs.llm.cache import ReplyCache, request_key
from langbench.runs.llm.limits import RateLimit, TokenBudget, estimate_tokens
from langbench.runs.llm.reply import MAX_BODY, Answer, MalformedReply, read_body
from langbench.errors import LangbenchError, ModelServerError, install_hint

DEFAULT_KEY_ENV = "OPENAI_API_KEY"


@dataclass(frozen=True)
class ClientSettings:
    """How to reach the model, what to ask it with, and how hard to try."""

    model: str
    base_url: str | None = None  # None: the openai client's default (OPENAI_BASE_URL, else api.openai.com)
    api_key_env: str = DEFAULT_KEY_ENV
    temperature: float = 0.0
    seed: int | None = None
    timeout: float = 120.0  # seconds per request, from sending it to the last byte of its reply
    max_tries: int = 6
    retry_delay: float = 1.0  # seconds before the first retry; doubles each time, capped at 60 s
    max_tokens: int | None = None
    stream: bool = False  # ask for a stream of events (for servers that only stream)


@dataclass(frozen=True)
class Reply:
    """One answered request: the raw text, what it cost, and where it came from."""

    text: str
    reasoning: str
    prompt_tokens: int
    completion_tokens: int
    finish_reason: str | None
    latency: float  # seconds, retries included
    retries: int
    cached: bool = False
    truncated: int = 0  # the reply's full length when it was cut, else 0

    @classmethod
    def of(cls, answer: Answer, latency: float, retries: int, cached: bool) -> Reply:
        return cls(answer.text, answer.reasoning, answer.prompt_tokens, answer.completion_tokens, answer.finish_reason,
                   latency, retries, cached, answer.truncated)


class GaveUp(Exception):
    """A request that failed `max_tries` times (or was refused for this episode alone); `reason` says why."""

    def __init__(self, reason: str, retries: int) -> None:
        self.reason = reason
        self.retries = retries
        super().__init__(reason)


class _Retry(Exception):
    """One failed try worth another: why, and how long the server asked us to wait."""

    def __init__(self, reason: str, wait: float = 0.0, unreachable: bool = False) -> None:
        self.reason, self.wait, self.unreachable = reason, wait, unreachable
        super().__init__(reason)


def _openai() -> Any:
    try:
        import openai
    except ImportError:
        raise LangbenchError(f"--agent llm needs the openai client: {install_hint('llm')}") from None
    return openai


def _transport_error(openai: Any) -> type[Exception]:
    """The base error of the HTTP library under openai (httpx, or the fork this openai release ships with): a body
    cut off while it is read raises that library's error, which openai does not wrap."""
    transport = importlib.import_module(openai.DefaultAsyncHttpxClient.__mro__[1].__module__.partition(".")[0])
    return transport.TransportError


class ChatClient:
    """Sends chat requests for many episodes at once over one AsyncOpenAI connection pool."""

    def __init__(self, settings: ClientSettings, cache: ReplyCache | None = None, rate: RateLimit | None = None,
                 budget: TokenBudget | None = None) -> None:
        openai = _openai()
        self._cut_off = _transport_error(openai)
        self.settings = settings
        self.cache, self.rate, self.budget = cache, rate or RateLimit(), budget or TokenBudget(None)
        self._key = os.environ.get(settings.api_key_env, "")
        self._errors = openai
        # max_retries=0: retries are ours, bounded and counted into the log
        self._client = openai.AsyncOpenAI(api_key=self._key or "no-key", base_url=settings.base_url, max_retries=0, timeout=settings.timeout)
        self.base_url = str(self._client.base_url)
        self._completions = self._client.chat.completions.with_streaming_response  # imported now, not on the first request
        self._jitter = np.random.default_rng()
        self._answered = False  # some request of this run got a reply: the server exists
        self.sent = 0  # requests that went to the server, retries included
        self.failures: Counter[str] = Counter()  # failed tries by kind (HTTP 503, timeout, malformed reply, ...)

    def scrub(self, text: str) -> str:
        """`text` with the API key replaced, so that no log or message can carry it."""
        return text.replace(self._key, "***") if len(self._key) >= 4 else text

    def body(self, messages: list[dict[str, Any]], seed: int | None) -> dict[str, Any]:
        """The request body for `messages`: every field that decides the reply (and so the cache key)."""
        settings = self.settings
        body: dict[str, Any] = {"model": settings.model, "messages": messages, "temperature": settings.temperature}
        if seed is not None:
            body["seed"] = seed
        if settings.max_tokens is not None:
            body["max_tokens"] = settings.max_tokens
        if settings.stream:
            body["stream"] = True
            body["stream_options"] = {"include_usage": True}
        return body

    async def chat(self, messages: list[dict[str, Any]], seed: int | None = None) -> Reply:
        """The model's answer to `messages`; raises GaveUp after the bounded retries, ModelServerError on refusal,
        BudgetExhausted when the token budget would not allow the request."""
        settings, started = self.settings, time.perf_counter()
        body = self.body(messages, settings.seed if seed is None else seed)
        key = request_key(self.base_url, body) if self.cache is not None else ""
        if self.cache is not None and (hit := self.cache.get(key)) is not None:
            self.budget.charge(hit.prompt_tokens + hit.completion_tokens)
            return Reply.of(hit, time.perf_counter() - started, 0, cached=True)
        estimate = estimate_tokens(sum(map(characters, messages)), settings.max_tokens)
        reason, unreachable = "", False
        for attempt in range(settings.max_tries):
            reserved = self.budget.reserve(estimate)
            await self.rate.acquire(estimate)
            self.sent += 1
            try:
                answer = await self._send(body)
            except _Retry as failure:
                self.budget.settle(reserved, 0)
                self.failures[failure.reason.split(":")[0]] += 1
                reason, unreachable, wait = failure.reason, failure.unreachable, failure.wait
            except GaveUp as refused:  # refused for this request alone
                self.budget.settle(reserved, 0)
                self.failures[refused.reason.split(":")[0]] += 1
                raise GaveUp(refused.reason, attempt) from None
            except BaseException:
                self.budget.settle(reserved, 0)
                raise
            else:
                spent = answer.prompt_tokens + answer.completion_tokens
                self.budget.settle(reserved, spent)
                self.rate.correct(estimate, spent)
                if self.cache is not None:
                    self.cache.put(key, answer)
                return Reply.of(answer, time.perf_counter() - started, attempt, cached=False)
            if attempt + 1 < settings.max_tries:
                await asyncio.sleep(max(wait, self._backoff(attempt)))
        if unreachable and not self._answered:
            raise ModelServerError(f"cannot reach the server after {settings.max_tries} tries ({reason}): check --base-url", self.base_url)
        raise GaveUp(f"gave up after {settings.max_tries} tries: {reason}", settings.max_tries - 1)

    async def _send(self, body: dict[str, Any]) -> Answer:
        """One try: the parsed answer, or _Retry, GaveUp or ModelServerError."""
        openai, settings = self._errors, self.settings
        try:
            return await asyncio.wait_for(self._exchange(body), settings.timeout)
        except (asyncio.TimeoutError, openai.APITimeoutError):
            raise _Retry(f"timeout: no whole reply within --timeout {settings.timeout:g} s") from None
        except MalformedReply as exc:
            self._answered = True
            raise _Retry(self.scrub(f"malformed reply: {exc}")[:300]) from None
        except (openai.AuthenticationError, openai.PermissionDeniedError) as exc:
            raise ModelServerError(f"the server refused the credentials (HTTP {exc.status_code}: {self._said(exc)}); "
                                   f"set ${settings.api_key_env} to a valid key", self.base_url) from None
        except openai.NotFoundError as exc:
            raise ModelServerError(f"model {settings.model!r} or its chat endpoint was not found (HTTP {exc.status_code}: "
                                   f"{self._said(exc)}): check --model and --base-url", self.base_url) from None
        except (openai.RateLimitError, openai.InternalServerError) as exc:
            raise _Retry(f"HTTP {exc.status_code}: {self._said(exc)}", _retry_after(exc)) from None
        except openai.APIConnectionError as exc:
            raise _Retry(self.scrub(f"{type(exc).__name__}: {exc}")[:300], unreachable=True) from None
        except openai.APIStatusError as exc:  # other 4xx: this request is wrong, retrying will not help
            if not self._answered:  # before any answer it is the run's settings the server refuses, for every episode
                raise ModelServerError(f"the server refused the first request with HTTP {exc.status_code}: {self._said(exc)} "
                                       "(it was made of --model, --temperature, --seed, --max-tokens and the key in "
                                       f"${settings.api_key_env})", self.base_url) from None
            raise GaveUp(f"HTTP {exc.status_code}: {self._said(exc)}", 0) from None
        except openai.APIError as exc:
            raise _Retry(self.scrub(f"{type(exc).__name__}: {exc}")[:300]) from None
        except self._cut_off as exc:  # the connection died with the body (or the stream) unfinished
            self._answered = True
            raise _Retry(self.scrub(f"the reply was cut off: {type(exc).__name__}: {exc}")[:300]) from None

    async def _exchange(self, body: dict[str, Any]) -> Answer:
        """Send `body` and read the whole reply, at most MAX_BODY bytes of it."""
        fields = dict(body)
        request = self._completions.create(
            model=fields.pop("model"), messages=fields.pop("messages"), extra_body=fields)  # every other field as sent
        async with request as response:
            chunks, size = [], 0
            async for chunk in response.iter_bytes():
                size += len(chunk)
                if size > MAX_BODY:
                    raise MalformedReply(f"the reply is over {MAX_BODY // 2**20} MB")
                chunks.append(chunk)
        self._answered = True
        return read_body(b"".join(chunks))

    def _backoff(self, attempt: int) -> float:
        """Full jitter: uniform in [0, delay * 2**attempt], the cap at 60 s (a server's Retry-After is waited at least)."""
        return float(self._jitter.uniform(0.0, min(60.0, self.settings.retry_delay * 2**attempt)))

    def _said(self, exc: Any) -> str:
        """What the server itself said in an error reply (its `error.message`, else the body), scrubbed and short."""
        body = getattr(exc, "body", None)
        if isinstance(body, dict):
            inner = body.get("error", body)
            said = inner.get("message") if isinstance(inner, dict) else inner
        else:
            said = body
        return self.scrub(str(said if said not in (None, "") else getattr(exc, "message", exc))).replace("\n", " ")[:300]

    async def close(self) -> None:
        await self._client.close()
        if self.cache is not None:
            self.cache.close()


def characters(message: dict[str, Any]) -> int:
    """The text length of a message, its text parts summed when its content is a list (an image part counts as none)."""
    content = message["content"]
    if isinstance(content, str):
        return len(content)
    return sum(len(part.get("text", "")) for part in content if isinstance(part, dict))


def _retry_after(exc: Exception) -> float:
    """The seconds a 429 or 503 reply's Retry-After header asks for (at most 60), else 0."""
    response = getattr(exc, "response", None)
    try:
        return min(60.0, max(0.0, float(response.headers.get("retry-after", 0)))) if response is not None else 0.0
    except ValueError:  # an HTTP date instead of seconds: fall back to our own backoff
        return 0.0
