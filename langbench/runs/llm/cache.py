"""A reply cache on disk: the same request to the same server is answered from a SQLite file, not resent.

The key is the sha256 of a canonical JSON (sorted keys, no spaces) of the base URL and the whole
request body: model, every message, temperature, seed, max tokens and any other field sent, so two
requests share a reply only when the server could not tell them apart. SQLite (the standard library's
`sqlite3`, WAL journal) lets several episodes, and several runs, read and write the file at once. Each row
keeps the sha256 of its value, so a damaged file, or a damaged row, is a `LangbenchError`, never a wrong
reply.
"""

from __future__ import annotations

import enum
import hashlib
import json
import sqlite3
from dataclasses import asdict
from pathlib import Path
from typing import Any

from langbench.runs.llm.reply import Answer
from langbench.errors import LangbenchError

CACHE_FILE = "replies.sqlite"
_SCHEMA = "CREATE TABLE IF NOT EXISTS replies (key TEXT PRIMARY KEY, value TEXT NOT NULL, digest TEXT NOT NULL)"


class CacheMode(enum.Enum):
    READ_WRITE = "read-write"  # answer from the cache, store what the server says
    READ_ONLY = "read-only"  # answer from the cache, never change it
    REFRESH = "refresh"  # ask the server every time and replace what is stored


def request_key(base_url: str, body: dict[str, Any]) -> str:
    """The cache key of one request: everything that decides its reply, hashed."""
    canonical = json.dumps({"base_url": base_url, "body": body}, sort_keys=True, separators=(",", ":"), ensure_ascii=False)
    return hashlib.sha256(canonical.encode()).hexdigest()


def _digest(value: str) -> str:
    return hashlib.sha256(value.encode()).hexdigest()


class ReplyCache:
    """Answers by request key, in DIRECTORY/replies.sqlite; counts its hits."""

    def __init__(self, directory: Path, mode: CacheMode) -> None:
        self.path = directory / CACHE_FILE
        self.mode = mode
        self.hits = 0
        if mode is CacheMode.READ_ONLY and not self.path.is_file():
            raise LangbenchError("no reply cache here; --cache-mode read-only reads one an earlier run wrote", self.path)
        try:
            directory.mkdir(parents=True, exist_ok=True)
            self._db = sqlite3.connect(self.path, timeout=30.0, isolation_level=None)
            self._db.execute("PRAGMA journal_mode=WAL")
            self._db.execute("PRAGMA synchronous=NORMAL")  # WAL stays consistent; a power cut may lose the last replies only
            if mode is not CacheMode.READ_ONLY:
                self._db.execute(_SCHEMA)
            self._db.execute("SELECT key, value, digest FROM replies LIMIT 1").fetchall()
        except sqlite3.DatabaseError as exc:
            raise self._damaged(exc) from None
        except OSError as exc:
            raise LangbenchError(f"cannot open the reply cache ({exc.strerror})", self.path) from None

    def _damaged(self, exc: Exception) -> LangbenchError:
        return LangbenchError(f"not a usable reply cache ({exc}); delete it or use another --cache", self.path)

    def get(self, key: str) -> Answer | None:
        """The stored answer to the request `key`, or None (always None in refresh mode)."""
        if self.mode is CacheMode.REFRESH:
            return None
        try:
            row = self._db.execute("SELECT value, digest FROM replies WHERE key = ?", (key,)).fetchone()
        except sqlite3.DatabaseError as exc:
            raise self._damaged(exc) from None
        if row is None:
            return None
        value, digest = row
        try:
            if not isinstance(value, str) or _digest(value) != digest:
                raise ValueError("a stored reply does not match its checksum")
            answer = Answer(**json.loads(value))
        except (TypeError, ValueError) as exc:
            raise self._damaged(exc) from None
        self.hits += 1
        return answer

    def put(self, key: str, answer: Answer) -> None:
        """Store the server's answer to `key` (not in read-only mode)."""
        if self.mode is CacheMode.READ_ONLY:
            return
        value = json.dumps(asdict(answer), sort_keys=True)
        try:
            self._db.execute("INSERT OR REPLACE INTO replies (key, value, digest) VALUES (?, ?, ?)", (key, value, _digest(value)))
        except sqlite3.DatabaseError as exc:
            raise self._damaged(exc) from None

    def close(self) -> None:
        self._db.close()
