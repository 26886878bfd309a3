"""langbench render through the CLI: a top-down plan and an ego view as PNGs; bad input is a one-line user error."""

from __future__ import annotations

from pathlib import Path

from click.testing import CliRunner
import trimesh
from matplotlib import image

from langbench.cli import cli
from langbench.episodes import read_shard
from langbench.scenes.render import ego_views
from langbench.world import Catalogue

PNG = b"\x89PNG\r\n\x1a\n"


def _shard(small_train: Path) -> str:
    return str(sorted(small_train.glob("*.jsonl.gz"))[0])


def test_render_top_and_ego_write_pictures(small_train: Path, tmp_path: Path) -> None:
    shard = _shard(small_train)
    runner = CliRunner()
    for view, extra in (("top", []), ("ego", []), ("ego", ["--at", "fridge", "--size", "96"])):
        out = tmp_path / f"{view}{len(extra)}.png"
        result = runner.invoke(cli, ["render", shard, "--index", "1", "--out", str(out), "--view", view, *extra], catch_exceptions=False)
        assert result.exit_code == 0, result.output
        assert result.output.strip().endswith(str(out) if view == "top" else ")")
        assert f"-> {out}" in result.output and (view == "top" or "1 view: the " in result.output)  # the start, a shut fridge: one view each
        assert out.read_bytes().startswith(PNG)
        pixels = image.imread(out)
        assert pixels.std() > 0.02  # a picture, not a blank canvas
    assert image.imread(tmp_path / "ego0.png").shape[:2] == (336, 336)  # the env's default frame
    assert image.imread(tmp_path / "ego4.png").shape[:2] == (96, 96)  # --size: the frame a smaller rgb_size gives


def test_render_ego_writes_every_view_side_by_side(small_train: Path, catalogue: Catalogue, tmp_path: Path) -> None:
    shard = _shard(small_train)
    episodes = list(read_shard(Path(shard)))
    stands = [(index, o.receptacle) for index, e in enumerate(episodes) for o in e.objects
              if o.receptacle in {r.name for r in e.receptacles if r.kind == "surface"}]
    index, at, views = next((i, at, views) for i, at in stands if len(views := ego_views(episodes[i], catalogue, at, 32)) > 1)
    out = tmp_path / "views.png"
    result = CliRunner().invoke(cli, ["render", shard, "--index", str(index), "--view", "ego", "--at", at, "--size", "64", "--out", str(out)],
                                catch_exceptions=False)
    assert result.exit_code == 0, result.output
    assert f"({len(views)} views, left to right: {'; '.join(v.label for v in views)})" in result.output
    assert image.imread(out).shape[:2] == (64, 64 * len(views) + 4 * (len(views) - 1))


def test_render_draws_real_meshes_when_given(small_train: Path, tmp_path: Path, catalogue: Catalogue) -> None:
    meshes = tmp_path / "meshes"
    meshes.mkdir()
    for category in catalogue.categories:  # every object a tall pyramid: the ego picture must change
        trimesh.creation.cone(radius=1.0, height=4.0, sections=3).export(meshes / f"{category.replace(' ', '_')}.obj")
    shard = _shard(small_train)
    episode = next(read_shard(Path(shard)))
    surfaces = {r.name for r in episode.receptacles if r.kind == "surface"}
    at = next(o.receptacle for o in episode.objects if o.receptacle in surfaces)  # objects there are in view
    pictures = []
    for extra in ([], ["--meshes", str(meshes)]):
        out = tmp_path / f"ego{len(extra)}.png"
        result = CliRunner().invoke(cli, ["render", shard, "--view", "ego", "--at", at, "--out", str(out), *extra], catch_exceptions=False)
        assert result.exit_code == 0, result.output
        pictures.append(image.imread(out))
    assert not (pictures[0][:, :336] == pictures[1][:, :336]).all()  # the overviews (the views may differ in number)


def test_render_user_errors_are_one_line_exit_2(small_train: Path, tmp_path: Path) -> None:
    shard = _shard(small_train)
    out = str(tmp_path / "x.png")
    runner = CliRunner()
    for args, message in (
        (["--index", "999"], "past the last episode"),
        (["--view", "ego", "--at", "bathtub"], "'bathtub' is not a receptacle"),
        (["--at", "sink"], "--at only applies to --view ego"),
        (["--size", "64"], "--size only applies to --view ego"),
    ):
        result = runner.invoke(cli, ["render", shard, "--out", out, *args], catch_exceptions=False)
        assert result.exit_code == 2, result.output
        assert message in result.output and len(result.output.strip().splitlines()) == 1
    result = runner.invoke(cli, ["render", shard, "--out", out, "--meshes", str(tmp_path / "nowhere")], catch_exceptions=False)
    assert result.exit_code == 2 and "mesh directory not found" in result.output
    result = runner.invoke(cli, ["render", str(tmp_path / "missing.jsonl.gz"), "--out", out], catch_exceptions=False)
    assert result.exit_code == 2 and "shard file not found" in result.output
    assert not Path(out).exists()
