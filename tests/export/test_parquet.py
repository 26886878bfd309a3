"""Parquet files: what a reader is refused, in one line naming the file."""

from __future__ import annotations

from pathlib import Path

import pyarrow as pa
import pyarrow.parquet as pq
import pytest

from langbench.episodes import read_shard
from langbench.errors import ShardError
from langbench.episodes.arrow import episodes_table
from langbench.episodes.parquet import encode_parquet, read_parquet, write_parquet


def test_written_files_read_back_and_encode_identically(source_root: Path, tmp_path: Path) -> None:
    episodes = list(read_shard(next((source_root / "train").glob("*.jsonl.gz"))))
    info = write_parquet(tmp_path / "a.parquet", episodes)
    assert list(read_parquet(tmp_path / "a.parquet")) == episodes
    assert info.episodes == len(episodes) and info.bytes == (tmp_path / "a.parquet").stat().st_size
    assert encode_parquet(episodes) == (tmp_path / "a.parquet").read_bytes()


def test_not_parquet_missing_and_foreign_columns_are_refused(source_root: Path, tmp_path: Path) -> None:
    (tmp_path / "junk.parquet").write_bytes(b"PAR1 not really")
    with pytest.raises(ShardError, match="junk.parquet: not a readable Parquet file"):
        list(read_parquet(tmp_path / "junk.parquet"))
    with pytest.raises(ShardError, match="parquet file not found"):
        list(read_parquet(tmp_path / "absent.parquet"))
    episodes = list(read_shard(next((source_root / "train").glob("*.jsonl.gz"))))
    table = episodes_table(episodes).drop_columns(["goal_pddl"])
    pq.write_table(table, tmp_path / "fewer.parquet")
    with pytest.raises(ShardError, match="fewer.parquet: columns differ"):
        list(read_parquet(tmp_path / "fewer.parquet"))


def test_a_bad_row_names_file_and_row(source_root: Path, tmp_path: Path) -> None:
    episodes = list(read_shard(next((source_root / "train").glob("*.jsonl.gz"))))
    table = episodes_table(episodes)
    goals = table.column("goal").to_pylist()
    goals[1][0]["op"] = "xor"
    field = table.schema.field("goal")
    table = table.set_column(table.schema.get_field_index("goal"), field, pa.array(goals, field.type))
    pq.write_table(table, tmp_path / "bad.parquet")
    with pytest.raises(ShardError, match=r"bad.parquet:2: goal node 0: unknown op 'xor'"):
        list(read_parquet(tmp_path / "bad.parquet"))
