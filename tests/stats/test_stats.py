"""stats per split: numbers checked against a direct computation, tokenizer files, figures, bad input."""

from __future__ import annotations

import gzip
import json
import math
import shutil
import statistics
from collections import Counter
from pathlib import Path

import numpy as np
from click.testing import CliRunner

from langbench.cli import cli
from langbench.stats import dataset_stats
from langbench.stats.counts import histogram_summary
from langbench.stats.text import words
from tests.one_line import assert_one_line_error
from tests.validate.helpers import load_episodes, write_split


def stats_json(*args: str) -> dict:
    result = CliRunner().invoke(cli, ["stats", *args, "--json"], catch_exceptions=False)
    assert result.exit_code == 0, result.output
    return json.loads(result.output)["splits"]


def test_numbers_match_a_direct_computation(small_train: Path) -> None:
    episodes = load_episodes(small_train)
    got = stats_json(str(small_train))["train"]
    lengths = [len(words(e.instruction)) for e in episodes]
    assert got["episodes"] == 12
    assert got["unique_instructions"] == len({e.instruction for e in episodes})
    assert got["words_mean"] == round(statistics.fmean(lengths), 3)
    assert got["words_median"] == statistics.median(lengths)
    assert got["words_max"] == max(lengths)
    assert got["plan_length_histogram"] == {str(k): n for k, n in sorted(Counter(len(e.plan) for e in episodes).items())}
    assert got["objects_max"] == max(len(e.objects) for e in episodes)
    resting = Counter(o.receptacle for e in episodes for o in e.objects)
    assert got["receptacle_usage"]["objects_resting"] == dict(sorted(resting.items()))
    assert got["vocabulary_size"] == len({w for e in episodes for w in words(e.instruction)})
    assert got["tokenizer"] == "whitespace+punctuation" and got["tokens_mean"] > got["words_mean"]


def test_fast_path_agrees_with_the_validated_path(small_train: Path) -> None:
    assert dataset_stats(small_train).to_json() == dataset_stats(small_train, validated=True).to_json()


def test_histogram_summary_matches_statistics() -> None:
    values = np.random.default_rng(0).integers(1, 40, size=1001).tolist()
    summary = histogram_summary(Counter(values), "x")
    ordered = sorted(values)
    assert summary["x_median"] == statistics.median(values)
    assert summary["x_p95"] == ordered[math.ceil(0.95 * len(values)) - 1]
    assert summary["x_mean"] == round(statistics.fmean(values), 3) and summary["x_max"] == max(values)


def test_nouns_and_verbs_come_from_the_lexicons(small_train: Path, tmp_path: Path) -> None:
    episode = load_episodes(small_train)[0]
    episode.instruction = "Open the fridge, then move the apples and a Rubik's cube to the TV stand."
    got = stats_json(str(write_split(tmp_path / "context", "context", [episode])))["context"]
    assert dict(got["top_verbs"]) == {"open": 1, "move": 1}
    assert dict(got["top_nouns"]) == {"fridge": 1, "apples": 1, "rubik's": 1, "cube": 1, "tv": 1, "stand": 1}


def test_dataset_root_reports_every_split(small_train: Path, tmp_path: Path) -> None:
    episodes = load_episodes(small_train)
    write_split(tmp_path / "train", "train", episodes[:5])
    write_split(tmp_path / "novel_objects", "novel_objects", episodes[5:])
    got = stats_json(str(tmp_path))
    assert sorted(got) == ["novel_objects", "train"]
    assert got["train"]["episodes"] == 5 and got["novel_objects"]["episodes"] == 7


def test_a_split_without_its_manifest_fails_in_one_line_as_validate_does(small_train: Path, tmp_path: Path) -> None:
    episodes = load_episodes(small_train)
    write_split(tmp_path / "train", "train", episodes[:5])
    (write_split(tmp_path / "novel_objects", "novel_objects", episodes[5:]) / "manifest.json").unlink()
    for command in ("stats", "validate"):
        result = CliRunner().invoke(cli, [command, str(tmp_path)], catch_exceptions=False)
        assert result.exit_code != 0 and "novel_objects" in result.output and "no manifest.json" in result.output, result.output
    assert_one_line_error(CliRunner().invoke(cli, ["stats", str(tmp_path)], catch_exceptions=False), "novel_objects: holds shards but no manifest.json")


def test_tokenizer_file_trained_here_counts_its_tokens(small_train: Path, tmp_path: Path) -> None:
    from tokenizers import Tokenizer, models, pre_tokenizers, trainers

    episodes = load_episodes(small_train)
    tokenizer = Tokenizer(models.BPE(unk_token="[UNK]"))
    tokenizer.pre_tokenizer = pre_tokenizers.Whitespace()
    tokenizer.train_from_iterator([e.instruction for e in episodes], trainers.BpeTrainer(vocab_size=60, special_tokens=["[UNK]"]))
    path = tmp_path / "bpe.json"
    tokenizer.save(str(path))
    counts = [len(tokenizer.encode(e.instruction, add_special_tokens=False).ids) for e in episodes]
    got = stats_json(str(small_train), "--tokenizer", str(path))["train"]
    assert got["tokenizer"] == "bpe.json"
    assert got["tokens_mean"] == round(statistics.fmean(counts), 3) and got["tokens_max"] == max(counts)


def test_bad_tokenizer_file_is_a_user_error(small_train: Path, tmp_path: Path) -> None:
    path = tmp_path / "broken.json"
    path.write_text("{not json")
    result = CliRunner().invoke(cli, ["stats", str(small_train), "--tokenizer", str(path)], catch_exceptions=False)
    assert result.exit_code == 2 and "broken.json" in result.output and "Traceback" not in result.output


def test_plot_writes_the_four_figures(small_train: Path, tmp_path: Path) -> None:
    result = CliRunner().invoke(cli, ["stats", str(small_train), "--plot", str(tmp_path / "figures")], catch_exceptions=False)
    assert result.exit_code == 0
    names = sorted(p.name for p in (tmp_path / "figures").iterdir())
    assert names == ["noun_frequency.png", "tokens_per_instruction.png", "verb_frequency.png", "word_frequency.png"]
    assert all((tmp_path / "figures" / name).read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" for name in names)


def test_corrupt_line_names_shard_and_line(small_train: Path, tmp_path: Path) -> None:
    copy = tmp_path / "train"
    shutil.copytree(small_train, copy)
    shard = sorted(copy.glob("*.jsonl.gz"))[0]
    lines = gzip.decompress(shard.read_bytes()).splitlines()
    lines[1] = b'{"instruction": "no other fields"}'
    shard.write_bytes(gzip.compress(b"\n".join(lines) + b"\n"))
    result = CliRunner().invoke(cli, ["stats", str(copy), "--no-verify"], catch_exceptions=False)
    assert result.exit_code == 2 and f"{shard.name}:2" in result.output


def test_lines_in_another_key_order_take_the_full_parse_and_agree(small_train: Path, tmp_path: Path) -> None:
    import orjson

    from langbench.stats.reader import fast_facts, scan_facts, validated_facts

    shard = sorted(small_train.glob("*.jsonl.gz"))[0]
    lines = gzip.decompress(shard.read_bytes()).splitlines()
    reordered = [orjson.dumps(dict(reversed(list(orjson.loads(line).items())))) for line in lines]
    assert all(scan_facts(line) is None for line in reordered)
    copy = tmp_path / shard.name
    copy.write_bytes(gzip.compress(b"\n".join(reordered) + b"\n"))
    assert list(fast_facts(copy)) == list(validated_facts(shard)) == list(fast_facts(shard))


def test_shares_per_family_and_task_type_and_plan_mean_match_a_direct_computation(small_train: Path) -> None:
    from langbench.templates import load_library

    episodes = load_episodes(small_train)
    got = stats_json(str(small_train))["train"]
    types = {t.family: t.type for t in load_library()}
    families = Counter(e.family for e in episodes)
    kinds = Counter(types[e.family] for e in episodes)
    assert got["family_shares"] == {f: round(n / 12, 4) for f, n in sorted(families.items(), key=lambda i: (-i[1], i[0]))}
    assert got["type_shares"] == {k: round(n / 12, 4) for k, n in sorted(kinds.items(), key=lambda i: (-i[1], i[0]))}
    assert got["plan_mean"] == round(statistics.fmean(len(e.plan) for e in episodes), 3)


def test_plain_stats_is_one_table_in_evaluates_order_and_detail_has_the_blocks(small_train: Path, tmp_path: Path) -> None:
    from langbench.runs.scores import aggregates, separate_splits
    from langbench.episodes.splits import split_order

    assert split_order() == (*separate_splits(), *aggregates()["paraphrastic_robustness"], *aggregates()["behavior_generalization"])
    episodes = load_episodes(small_train)
    for split, part in (("novel_objects", episodes[:3]), ("train", episodes[3:6]), ("rephrasing", episodes[6:9]), ("mine", episodes[9:])):
        write_split(tmp_path / split, split, [e.model_copy(deep=True) for e in part])
    plain = CliRunner().invoke(cli, ["stats", str(tmp_path)], catch_exceptions=False).output.splitlines()
    assert plain[0].split()[:3] == ["split", "episodes", "unique"]
    assert [line.split()[0] for line in plain[1:]] == ["train", "rephrasing", "novel_objects", "mine"]
    assert all(len(line) <= 120 for line in plain)
    detail = CliRunner().invoke(cli, ["stats", str(tmp_path), "--detail"], catch_exceptions=False).output
    assert [line for line in detail.splitlines() if line.startswith("[")] == ["[train]", "[rephrasing]", "[novel_objects]", "[mine]"]
    assert "type_shares" in detail and "family_shares" in detail and "plan_length_histogram" in detail


def test_plot_titles_fit_inside_their_figures(small_train: Path, tmp_path: Path) -> None:
    from langbench.stats.plots import frequency_figure, tokens_figure

    episodes = load_episodes(small_train)
    for split in ("train", "conditional_instructions"):
        write_split(tmp_path / split, split, [e.model_copy(deep=True) for e in episodes[:2]])
    stats = dataset_stats(tmp_path)
    for figure in (tokens_figure(stats), frequency_figure(Counter(words(episodes[0].instruction)), "Word frequency (function words left out)")):
        figure.canvas.draw()
        renderer = figure.canvas.get_renderer()  # type: ignore[attr-defined]
        box, title = figure.bbox, figure.axes[0].title.get_window_extent(renderer)
        assert box.x0 <= title.x0 and title.x1 <= box.x1 and title.y1 <= box.y1
