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
from langbench.files import atomic_write
from langbench.errors import LangbenchError, ShardError
from langbench.episodes.arrow import EPISODE_SCHEMA, episodes_table, row_episode

COMPRESSION = "zstd"  # read by pyarrow, pandas, polars, DuckDB, Spark and the Hugging Face viewer
COMPRESSION_LEVEL = 9  # on a real 500-episode shard: 12% smaller than the default 3 for 0.2 ms more per episode
BATCH_ROWS = 256


def _leaf_columns(data_type: pa.DataType, path: str) -> list[tuple[str, pa.DataType]]:
    """Parquet's leaf column paths (e.g. objects.list.element.position.list.element) with their types."""
    if pa.types.is_struct(data_type):
        return [leaf for member in data_type for leaf in _leaf_columns(member.type, f"{path}.{member.name}")]
    if pa.types.is_list(data_type) or pa.types.is_fixed_size_list(data_type):
        return _leaf_columns(data_type.value_type, f"{path}.list.element")
    return [(path, data_type)]


# Poses are high-entropy doubles: a dictionary of them only grows the file, so they are stored plain.
DICTIONARY_COLUMNS = [path for field in EPISODE_SCHEMA for path, data_type in _leaf_columns(field.type, field.name)
                      if not pa.types.is_floating(data_type)]


def encode_parquet(episodes: list[Episode]) -> bytes:
    """One Parquet file of the episodes; no timestamps, so the bytes depend on content and pyarrow version only."""
    buffer = io.BytesIO()
    pq.write_table(episodes_table(episodes), buffer, compression=COMPRESSION, compression_level=COMPRESSION_LEVEL,
                   use_dictionary=DICTIONARY_COLUMNS)  # one row group per file: a shard is a few hundred KB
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
