"""What a run may spend: request and token rates shared by every episode in flight, and a total token budget.

`RateLimit` paces requests on the event loop, so a run against a hosted API stays under its quota
instead of living on 429s: requests are spaced `60 / requests_per_minute` seconds apart, and tokens
flow from a bucket refilled at `tokens_per_minute / 60` a second that starts empty and holds at most one second's worth
(a request is charged an estimate when it goes and corrected by the usage its reply reports).
`TokenBudget` stops a run before its total (prompt + completion, finished episodes read back from the
log included) could pass `max_total_tokens`: a request is not sent when the tokens spent, those
reserved by requests in flight and the largest request seen so far would together exceed it.
A wait longer than `LONG_WAIT` is said (through `on_long_wait`, one line) when it starts: a rate of 0.001 a
minute would otherwise hold a run for 1,000 minutes in silence.
"""

from __future__ import annotations

import asyncio
import time
from collections.abc import Callable
from dataclasses import dataclass

LONG_WAIT = 60.0  # seconds: a longer wait of the rate limits is said when it starts


def estimate_tokens(characters: int, max_tokens: int | None) -> int:
    """A request's tokens before its reply says: about four characters a prompt token, plus the reply's cap."""
    return characters // 4 + (max_tokens or 0)


@dataclass
class RateLimit:
    """Requests and tokens per minute across all episodes of a run (None: no limit)."""

    requests_per_minute: float | None = None
    tokens_per_minute: float | None = None
    on_long_wait: Callable[[str], None] | None = None  # gets one line for each wait longer than LONG_WAIT

    def __post_init__(self) -> None:
        self._next_request = 0.0
        self._tokens = 0.0  # starts empty: no burst beyond the rate at the start of a run
        self._refilled: float | None = None  # the bucket starts filling at the first request, not at setup
        self._lock = asyncio.Lock()

    async def acquire(self, tokens: int) -> None:
        """Wait until one more request of about `tokens` tokens fits both rates, and take its share."""
        async with self._lock:  # one waiter at a time keeps the order fair and the spacing exact
            if self.requests_per_minute:
                now = time.monotonic()
                wait = self._next_request - now
                if wait > 0:
                    await self._wait(wait, f"--requests-per-minute {self.requests_per_minute:g}")
                self._next_request = max(now, self._next_request) + 60.0 / self.requests_per_minute
            if self.tokens_per_minute:
                self._refill()
                if self._tokens < 0:  # in debt after a reply larger than estimated: wait until it is paid back
                    await self._wait(-self._tokens / (self.tokens_per_minute / 60.0), f"--tokens-per-minute {self.tokens_per_minute:g}")
                    self._refill()
                self._tokens -= tokens

    async def _wait(self, seconds: float, rate: str) -> None:
        if seconds > LONG_WAIT and self.on_long_wait is not None:
            self.on_long_wait(f"{rate}: waiting {seconds / 60:,.1f} minutes before the next request")
        await asyncio.sleep(seconds)

    def correct(self, estimated: int, actual: int) -> None:
        """Charge the difference between what a request was thought to cost and what its reply reported."""
        if self.tokens_per_minute:
            self._tokens -= actual - estimated

    def _refill(self) -> None:
        now = time.monotonic()
        if self._refilled is None:
            self._refilled = now
        per_second = float(self.tokens_per_minute or 0) / 60.0
        self._tokens = min(per_second, self._tokens + (now - self._refilled) * per_second)
        self._refilled = now


class BudgetExhausted(Exception):
    """The next request could take the run past --max-total-tokens; the episode stops unfinished."""


@dataclass
class TokenBudget:
    """The run's token total against its limit (None: no limit)."""

    limit: int | None
    spent: int = 0  # finished episodes read back, plus every reply of this invocation
    largest: int = 0  # the most tokens one request took so far
    reserved: int = 0
    exhausted: bool = False

    def reserve(self, estimate: int) -> int:
        """Reserve tokens for one request, or raise BudgetExhausted; returns what was reserved."""
        amount = max(self.largest, estimate)
        if self.limit is not None and self.spent + self.reserved + amount > self.limit:
            self.exhausted = True
            raise BudgetExhausted
        self.reserved += amount
        return amount

    def charge(self, tokens: int) -> None:
        """Count a reply whose tokens are known before it is used (a cached one), or raise BudgetExhausted."""
        if self.limit is not None and self.spent + self.reserved + tokens > self.limit:
            self.exhausted = True
            raise BudgetExhausted
        self.spent += tokens

    def settle(self, reserved: int, actual: int) -> None:
        """Replace a reservation by the tokens the reply reported (0 for a request that failed)."""
        self.reserved -= reserved
        self.spent += actual
        self.largest = max(self.largest, actual)
