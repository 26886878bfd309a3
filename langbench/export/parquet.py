"""Parquet files of episodes: deterministic bytes, atomic writes, reads that check the declared schema."""

from __future__ import annotations

import hashlib
import io
from collections.abc import Iterator
from pathlib import Path

import pyarrow as pa
import pyarrow.parquet as pq
from pydantic import ValidationError

from langbench.episodes import Episode, ShardInfo
from langbench.episodes.shards import atomic_write
from langbench.errors import LangbenchError, ShardError
from langbench.export.arrow import EPISODE_SCHEMA, episodes_table, row_episode

COMPRESSION = "zstd"  # read by pyarrow, pandas, polars, DuckDB, Spark and the Hugging Face viewer
BATCH_ROWS = 256


def encode_parquet(episodes: list[Episode]) -> bytes:
    """One Parquet file of the episodes; no timestamps, so the bytes depend on content and pyarrow version only."""
    buffer = io.BytesIO()
    pq.write_table(episodes_table(episodes), buffer, compression=COMPRESSION, row_group_size=BATCH_ROWS)
    return buffer.getvalue()


def write_parquet(path: Path, episodes: list[Episode]) -> ShardInfo:
    data = encode_parquet(episodes)
    atomic_write(path, data)
    return ShardInfo(file=path.name, episodes=len(episodes), sha256=hashlib.sha256(data).hexdigest(), bytes=len(data))


def read_parquet(path: Path) -> Iterator[Episode]:
    """Stream the episodes of a Parquet file; a wrong schema or row raises ShardError naming file:row."""
    try:
        parquet = pq.ParquetFile(path)
    except FileNotFoundError:
        raise ShardError("parquet file not found", path) from None
    except (pa.ArrowException, OSError) as exc:
        raise ShardError(f"not a readable Parquet file ({exc})", path) from None
    with parquet:
        schema = parquet.schema_arrow
        if not schema.remove_metadata().equals(EPISODE_SCHEMA.remove_metadata()):
            raise ShardError("columns differ from the langbench episode schema (langbench schema prints it)", path)
        number = 0
        try:
            for batch in parquet.iter_batches(batch_size=BATCH_ROWS):
                for row in batch.to_pylist():
                    number += 1
                    yield row_episode(row)
        except ValidationError as exc:
            error = exc.errors()[0]
            field = ".".join(str(part) for part in error["loc"])
            raise ShardError(f"{field}: {error['msg']}", f"{path}:{number}") from None
        except LangbenchError as exc:
            raise ShardError(exc.message, f"{path}:{number}") from None
        except (pa.ArrowException, OSError) as exc:
            raise ShardError(f"corrupt Parquet data ({exc})", path) from None
