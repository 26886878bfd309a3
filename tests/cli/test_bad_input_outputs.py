"""Commands that write an output directory replace only what they wrote (issue 25, item 1).

export, export-pddl and import-llarp record the files they write in OUT/.langbench-output.json; a rerun
replaces those, removes those it no longer writes, keeps .git, .gitattributes and a user's files, and
refuses a non-empty directory that is not an earlier output of the same command, in one line.
"""

from __future__ import annotations

import json
import shutil
from pathlib import Path

import pytest
from click.testing import CliRunner, Result

from langbench.cli import cli
from langbench.env.dataset import EpisodeStore
from langbench.errors import LangbenchError
from langbench.files import OUTPUT_RECORD, output_directory
from tests.importers.release_format import BLACK_TABLE, SINK, ReleaseBuilder, move


def run(*args: str) -> Result:
    return CliRunner().invoke(cli, list(args), catch_exceptions=False)


def assert_refused(result: Result, *says: str) -> None:
    assert result.exit_code == 2, result.output
    assert len(result.output.strip().splitlines()) == 1 and "Traceback" not in result.output, result.output
    for text in says:
        assert text in result.output, result.output


def clone_of_a_dataset_repository(path: Path) -> Path:
    """What `git clone` of a Hugging Face dataset repository leaves: .git and .gitattributes."""
    (path / ".git" / "objects").mkdir(parents=True)
    (path / ".git" / "HEAD").write_text("ref: refs/heads/main\n")
    (path / ".gitattributes").write_text("*.parquet filter=lfs diff=lfs merge=lfs -text\n")
    return path


def files(root: Path) -> dict[str, bytes]:
    return {p.relative_to(root).as_posix(): p.read_bytes() for p in sorted(root.rglob("*")) if p.is_file()}


def test_export_into_a_clone_keeps_git_and_the_users_files_and_replaces_its_own(small_train: Path, tmp_path: Path) -> None:
    repo = clone_of_a_dataset_repository(tmp_path / "repo")
    assert run("export", str(small_train), "--out", str(repo)).exit_code == 0
    first = files(repo)
    assert "README.md" in first and "croissant.json" in first and ".git/HEAD" in first
    (repo / "notes.txt").write_text("mine")
    result = run("export", str(small_train), "--out", str(repo), "--license", "cc-by-4.0")
    assert result.exit_code == 0, result.output
    again = files(repo)
    assert again[".git/HEAD"] == first[".git/HEAD"] and again[".gitattributes"] == first[".gitattributes"]
    assert again["notes.txt"] == b"mine"
    assert b"cc-by-4.0" in again["README.md"] and again["README.md"] != first["README.md"]
    assert set(again) == set(first) | {"notes.txt"}


def test_export_refuses_a_directory_that_is_not_an_earlier_export(small_train: Path, tmp_path: Path) -> None:
    out = tmp_path / "theirs"
    out.mkdir()
    (out / "README.md").write_text("someone's card")
    assert_refused(run("export", str(small_train), "--out", str(out)), str(out), "not an earlier output")
    assert files(out) == {"README.md": b"someone's card"}


def test_export_pddl_into_an_earlier_export_leaves_no_stale_problem(small_train: Path, tmp_path: Path) -> None:
    out = tmp_path / "pddl"
    assert run("export-pddl", str(small_train), "--out", str(out)).exit_code == 0
    assert len(list(out.glob("train-*.pddl"))) >= 12
    (out / "my_planner.sh").write_text("fast-downward ...")
    assert run("export-pddl", str(small_train), "--out", str(out), "--limit", "3").exit_code == 0
    problems = sorted(p.name for p in out.glob("train-*.pddl") if not p.name.endswith(".domain.pddl"))
    assert len(problems) == 3
    recorded = json.loads((out / OUTPUT_RECORD).read_text())["files"]
    assert sorted(p.name for p in out.iterdir() if p.name not in (OUTPUT_RECORD, "my_planner.sh")) == recorded
    assert (out / "my_planner.sh").read_text() == "fast-downward ..."


def test_export_pddl_refuses_someone_elses_directory_and_an_export_of_another_command(small_train: Path, tmp_path: Path) -> None:
    out = tmp_path / "mine"
    out.mkdir()
    (out / "domain.pddl").write_text("(define (domain mine))")
    assert_refused(run("export-pddl", str(small_train), "--out", str(out)), "not an earlier output")
    assert (out / "domain.pddl").read_text() == "(define (domain mine))"
    parquet = tmp_path / "parquet"
    assert run("export", str(small_train), "--out", str(parquet)).exit_code == 0
    assert_refused(run("export-pddl", str(small_train), "--out", str(parquet)), "written by langbench export")


def release_file(path: Path, instruction: str) -> Path:
    builder = ReleaseBuilder()
    move(builder, "024_bowl.object_config.json", "024_bowl_:0000", "bowl", BLACK_TABLE, SINK, instruction=instruction)
    return builder.write(path)


def test_import_llarp_replaces_its_earlier_import_and_refuses_another_directory(tmp_path: Path) -> None:
    release = release_file(tmp_path / "new_scenes.pickle", "Carry the bowl over to the sink.")
    out = tmp_path / "imported"
    assert run("import-llarp", str(release), "--out", str(out)).exit_code == 0
    (out / "new_scenes" / "README.txt").write_text("my notes")
    release_file(release, "Now carry the bowl to the sink.")
    assert run("import-llarp", str(release), "--out", str(out)).exit_code == 0
    assert (out / "new_scenes" / "README.txt").read_text() == "my notes"
    assert EpisodeStore([out / "new_scenes"])[0].instruction == "Now carry the bowl to the sink."
    assert run("validate", str(out / "new_scenes")).exit_code == 0
    other = tmp_path / "other"
    (other / "new_scenes").mkdir(parents=True)
    (other / "new_scenes" / "data.bin").write_bytes(b"x")
    result = run("import-llarp", str(release), "--out", str(other))
    assert result.exit_code == 2 and "not an earlier output" in result.output
    assert files(other) == {"new_scenes/data.bin": b"x"}


def test_a_failed_build_leaves_the_earlier_output_and_no_staging(tmp_path: Path) -> None:
    out = tmp_path / "out"
    with output_directory(out, "report") as staging:
        (staging / "index.html").write_text("one")
    with pytest.raises(RuntimeError), output_directory(out, "report") as staging:
        (staging / "index.html").write_text("two")
        raise RuntimeError("half way")
    assert (out / "index.html").read_text() == "one"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["out"]


def test_a_users_file_where_the_output_would_write_is_refused(tmp_path: Path) -> None:
    out = tmp_path / "out"
    with output_directory(out, "report") as staging:
        (staging / "index.html").write_text("one")
    (out / "style.css").write_text("user's")
    with pytest.raises(LangbenchError, match="style.css is there and an earlier report did not write it"):
        with output_directory(out, "report") as staging:
            (staging / "style.css").write_text("ours")
    assert (out / "style.css").read_text() == "user's"


def test_a_tampered_record_never_deletes_outside_the_output(tmp_path: Path) -> None:
    out = tmp_path / "out"
    with output_directory(out, "report") as staging:
        (staging / "a" / "page.html").parent.mkdir()
        (staging / "a" / "page.html").write_text("x")
    victim = tmp_path / "victim.txt"
    victim.write_text("keep")
    (out / OUTPUT_RECORD).write_text(json.dumps({"command": "report", "files": ["../victim.txt", str(victim), "a/page.html"]}))
    with output_directory(out, "report") as staging:
        (staging / "index.html").write_text("y")
    assert victim.read_text() == "keep"
    assert not (out / "a").exists() and (out / "index.html").is_file()


def test_moving_an_output_keeps_its_record_valid(tmp_path: Path) -> None:
    out = tmp_path / "out"
    with output_directory(out, "report") as staging:
        (staging / "index.html").write_text("one")
    moved = shutil.move(str(out), str(tmp_path / "moved"))
    with output_directory(Path(moved), "report") as staging:
        (staging / "index.html").write_text("two")
    assert (Path(moved) / "index.html").read_text() == "two"
