"""The langbench command line: thin commands over the library; library errors become one-line messages."""

from __future__ import annotations

import functools
import json
import os
import sys
from collections.abc import Callable
from pathlib import Path
from typing import Any

import click

from langbench import __version__
from langbench.cli_evaluate import (
    GroupedCommand, check_groups, config_of, incomplete, learned_options, llm_options, load_config, sandbox_options,
)
from langbench.episodes.names import DEFAULT_SHARD_SIZE, MAX_SHARD_SIZE
from langbench.errors import LangbenchError, install_hint
from langbench.pipeline.executors import ExecutorKind
from langbench.pipeline.seeds import MAX_SEED


class UserError(click.ClickException):
    """A user error: one line on stderr and exit code 2, never a traceback."""

    exit_code = 2


def user_errors(command: Callable[..., Any]) -> Callable[..., Any]:
    @functools.wraps(command)
    def wrapper(*args: Any, **kwargs: Any) -> Any:
        try:
            return command(*args, **kwargs)
        except LangbenchError as exc:
            agent_traceback = getattr(exc, "agent_traceback", "")
            if agent_traceback:
                click.echo("The agent's own traceback (its code, not langbench's):", err=True)
                click.echo("  " + agent_traceback.rstrip().replace("\n", "\n  "), err=True)
            raise UserError(str(exc)) from None

    return wrapper


def emit_json(data: Any) -> None:
    click.echo(json.dumps(data, indent=2, sort_keys=True))


dataset_dir = click.argument("directory", type=click.Path(path_type=Path, file_okay=False))
json_option = click.option("--json", "as_json", is_flag=True, help="Print the result as JSON for machines.")
no_verify_option = click.option("--no-verify", is_flag=True,
                                help="Read shards even when their sha256 or episode count differs from manifest.json.")


@click.group(context_settings={"help_option_names": ["-h", "--help"]})
@click.version_option(__version__, prog_name="langbench")
def cli() -> None:
    """Generate, validate and inspect the Language Rearrangement benchmark."""


@cli.command()
@click.option("--split", default="train", show_default=True, help="Split to generate, or 'all' for every split in the splits file.")
@click.option("--num-episodes", type=click.IntRange(min=1), help="Episodes per split [default: the split's size: 150,000 train, 100 evaluation].")
@click.option("--out", type=click.Path(path_type=Path, file_okay=False), default=Path("data/datasets/default"), show_default=True, help="Dataset root; each split goes to OUT/<split>.")
@click.option("--seed", type=click.IntRange(min=0, max=MAX_SEED), default=0, show_default=True, help="Master seed; the same seed and version give identical shards.")
@click.option("--workers", type=click.IntRange(min=1), default=None, help="Worker processes (or Ray CPUs) [default: all cores].")
@click.option("--shard-size", type=click.IntRange(min=1, max=MAX_SHARD_SIZE), default=DEFAULT_SHARD_SIZE, show_default=True, help="Episodes per shard.")
@click.option("--splits-file", type=click.Path(path_type=Path, dir_okay=False), default=None, help="YAML split definitions [default: the packaged data/splits.yaml].")
@click.option("--executor", type=click.Choice([kind.value for kind in ExecutorKind]), default="local", show_default=True, help=f"Run shards in local processes or as Ray tasks ({install_hint('ray')}).")
@click.option("--ray-address", default=None, help="Address of a running Ray cluster [default: start a local Ray instance].")
@click.option("--meshes", type=click.Path(path_type=Path, file_okay=False), default=None, help="Directory of real meshes (<category>.obj or .glb) that replace the primitive object shapes.")
@user_errors
def generate(
    split: str, num_episodes: int | None, out: Path, seed: int, workers: int | None, shard_size: int,
    splits_file: Path | None, executor: str, ray_address: str | None, meshes: Path | None,
) -> None:
    """Generate planner-validated episodes as gzip JSONL shards plus manifest.json.

    Objects are placed exactly at rest poses of their shapes, so scenes need no simulation; pybullet
    settles a scene only where objects would touch and contact needs it.

    Rerunning the same command resumes: complete shards are kept, partial ones rebuilt.
    """
    from tqdm import tqdm

    from langbench.pipeline.generate import GenerateSettings, generate_split
    from langbench.episodes.splits import load_splits

    splits = load_splits(splits_file)
    if split != "all" and split not in splits:
        raise UserError(f"--split: unknown split {split!r}; known: all, {', '.join(splits)}")
    for spec in splits.values() if split == "all" else [splits[split]]:
        total = num_episodes or spec.episodes
        with tqdm(total=total, unit="ep", desc=spec.name, disable=None, dynamic_ncols=True) as bar:
            settings = GenerateSettings(spec, total, seed, shard_size=shard_size, mesh_dir=meshes, workers=workers or os.cpu_count() or 1,
                                        executor=ExecutorKind(executor), ray_address=ray_address)
            manifest = generate_split(settings, out / spec.name, bar.update)
        rejected = sum(manifest.rejections.values())
        click.echo(f"{spec.name}: {manifest.episodes} episodes in {len(manifest.shards)} shards -> {out / spec.name} ({rejected} candidates rejected)")


@cli.command()
@dataset_dir
@json_option
@click.option("--physics", is_flag=True, help="Also settle every scene again in pybullet for 0.5 s and fail any object that moves over 5 mm or tilts over 2 degrees (slow).")
@click.option("--replan", is_flag=True, help="Also search each episode again and check the stored plan is optimal (slow).")
@click.option("--meshes", type=click.Path(path_type=Path, file_okay=False), default=None,
              help="With --physics or --rederive: the real meshes the data was generated with (checked against the manifest's digest).")
@click.option("--rederive", is_flag=True, help="Also regenerate episodes from their seed records and compare them byte for byte (slow).")
@click.option("--sample", type=click.IntRange(min=1), default=None, help="With --rederive: episodes per shard to regenerate [default: all].")
@click.option("--against", type=click.Path(path_type=Path, file_okay=False, exists=True), default=None,
              help="Another dataset root (say made with another seed): no evaluation instruction or house here may be in its train split.")
@user_errors
def validate(directory: Path, as_json: bool, physics: bool, replan: bool, meshes: Path | None, rederive: bool,
             sample: int | None, against: Path | None) -> None:
    """Check a split directory, or every split under a dataset root: checksums, schema, plans, entities, split hygiene.

    Exits 1 when any check fails. Episodes imported from the LLaRP release also get the release's own
    defects, reported apart under release_* names with every episode id; those do not fail validation.
    With --against TRAIN_ROOT, no evaluation instruction or house may be in that root's train split
    (against_* checks): the evaluation splits stay unseen for an agent trained on another seed's train.
    """
    from langbench.validate import ValidateOptions, validate_dataset

    if sample is not None and not rederive:
        raise UserError("--sample: only applies with --rederive")
    options = ValidateOptions(physics=physics, replan=replan, mesh_dir=meshes, rederive=rederive, sample=sample, against=against)
    report = validate_dataset(directory, options=options)
    if as_json:
        emit_json(report.to_json())
    else:
        for name, tally in sorted(report.checks.items()):
            click.echo(f"{name:<28} passed {tally.passed:>7}  failed {tally.failed:>5}")
            for example in tally.examples:
                click.echo(f"  {example}")
        for name, defect in sorted(report.release_defects.items()):
            click.echo(f"{name:<35} checked {defect.checked:>6}  found {len(defect.episodes):>5}  (the release's own defect)")
            for example in defect.episodes:
                click.echo(f"  {example}")
        for line in report.summary_lines():
            click.echo(line)
    if not report.ok:
        raise SystemExit(1)


@cli.command()
@dataset_dir
@json_option
@click.option("--tokenizer", "tokenizer_file", type=click.Path(path_type=Path, dir_okay=False, exists=True),
              help="A tokenizers-library JSON file to count tokens with [default: whitespace+punctuation].")
@click.option("--plot", "plot_dir", type=click.Path(path_type=Path, file_okay=False),
              help="Write PNG figures (tokens per instruction per split; word, noun, verb frequencies) here.")
@click.option("--detail", is_flag=True, help="Every figure of every split (vocabulary, parts of speech, shares per family and task type, ...), one block per split.")
@no_verify_option
@user_errors
def stats(directory: Path, as_json: bool, tokenizer_file: Path | None, plot_dir: Path | None, detail: bool,
          no_verify: bool) -> None:
    """One row per split, in evaluate's order: episodes, unique instructions, mean words, tokens, plan length, objects, task types.

    --detail adds vocabulary, nouns and verbs, plan-length histogram, shares per family and task type.
    """
    from langbench.stats import dataset_stats
    from langbench.stats.summary import summary_lines, table_lines

    result = dataset_stats(directory, tokenizer_file, verify=not no_verify)
    if plot_dir is not None:
        from langbench.stats.plots import write_figures

        figures = write_figures(result, plot_dir)
        if not as_json:
            click.echo(f"{len(figures)} figures -> {plot_dir}")
    if as_json:
        emit_json(result.to_json())
        return
    for line in (summary_lines if detail else table_lines)(result.to_json()):
        click.echo(line)


@cli.command()
def schema() -> None:
    """Print the JSON Schema of an episode (one line of a shard)."""
    from langbench.episodes import Episode

    emit_json(Episode.model_json_schema())


@cli.command(cls=GroupedCommand)
@click.option("--config", type=click.Path(path_type=Path, dir_okay=False), is_eager=True, expose_value=False, callback=load_config,
              help="A TOML or YAML file of these options (a run's run.json is one); options on the command line win.")
@click.option("--agent", default="explorer", show_default=True, help="random, oracle, explorer, llm (a language model, see --model), learned (a trained run, see --checkpoint), or module:Class built as Class(action_names, rng).")
@click.option("--data", type=click.Path(path_type=Path, file_okay=False), required=True, help="Dataset root with split subdirectories, or one split directory.")
@click.option("--split", "splits", multiple=True, help="Evaluate only this split of the dataset root (repeatable) [default: all].")
@click.option("--max-episodes", type=click.IntRange(min=1), default=None, help="Evaluate at most the first N episodes of each split.")
@click.option("--harder", is_flag=True, help="The harder variant: an invalid skill ends the episode and success needs STOP.")
@click.option("--seed", type=click.IntRange(min=0, max=2**32 - 1), default=None, help="Seed of the agent's random choices [default: 0], and sent with every request of --agent llm [default: none].")
@click.option("--repeats", type=click.IntRange(min=1), default=1, show_default=True, help="Play every episode K times (an agent's generator goes on; --agent llm sends seed SEED+r, SEED 0 if --seed is not given); success is the mean over repeats, with standard errors over repeats and over episodes.")
@click.option("--log-dir", type=click.Path(path_type=Path, file_okay=False), default=None, help="Write run.json and one trajectory record per play (trajectories.jsonl) here, for any agent; rerunning with the same directory resumes.")
@no_verify_option
@json_option
@sandbox_options
@learned_options
@llm_options
@user_errors
def evaluate(agent: str, data: Path, splits: tuple[str, ...], max_episodes: int | None, harder: bool, seed: int | None, repeats: int,
             log_dir: Path | None, no_verify: bool, as_json: bool, **options: Any) -> None:
    """Run an agent on every episode and print success and efficiency per split, per aggregate and in total.

    Each kind of agent has its options below; one given with another kind is an error. Exits 3 (after the
    table) when some episode gave up or the token budget stopped a language-model run, 130 after Ctrl-C (the
    log resumes).
    """
    from tqdm import tqdm

    from langbench.runs.loop import evaluate as evaluate_run
    from langbench.runs.players import build_player, kind_of

    context = click.get_current_context()
    kind = kind_of(agent)
    check_groups(context, kind)
    with tqdm(unit="ep", desc=options.get("model") or agent, disable=None, dynamic_ncols=True) as bar:
        player = build_player(agent, {**options, "seed": seed, "repeats": repeats, "data": data, "log_dir": log_dir,
                                      "on_note": lambda line: bar.write(line, file=sys.stderr)})
        try:
            result = evaluate_run(data, player, splits, max_episodes, harder, repeats, not no_verify, log_dir,
                                  options=config_of(context, kind), on_play=bar.update)
        except KeyboardInterrupt:
            kept = f"the finished episodes are in {log_dir}: rerun the same command to resume" if log_dir else "nothing was kept (no --log-dir)"
            click.echo(f"interrupted: {kept}", err=True)
            raise SystemExit(130) from None
    emit_json(result.to_json()) if as_json else click.echo(result.table())
    incomplete(result.run or {}, sum(r.gave_up for r in result.splits.values()), log_dir)


@cli.command()
@click.argument("runs", nargs=-1, required=True, type=click.Path(path_type=Path, file_okay=False, exists=True))
@click.option("--out", type=click.Path(path_type=Path, file_okay=False), required=True, help="Directory of the site (replaced only if empty or a previous report).")
@click.option("--data", type=click.Path(path_type=Path, file_okay=False, exists=True), default=None, help="The dataset the runs played [default: the one each run.json names].")
@user_errors
def report(runs: tuple[Path, ...], out: Path, data: Path | None) -> None:
    """Write a static site over evaluate --log-dir runs: leaderboard, charts, failure shares, one page per episode.

    Open OUT/index.html in a browser; no server is needed.
    """
    from tqdm import tqdm

    from langbench.report.site import write_report

    with tqdm(unit="ep", desc="report", disable=None, dynamic_ncols=True) as bar:
        site = write_report(list(runs), out, data, bar.update)
    click.echo(f"{site.episodes} episodes of {site.runs} runs in {site.files} files -> {out / 'index.html'}")


@cli.command()
@click.argument("run_a", type=click.Path(path_type=Path, file_okay=False, exists=True))
@click.argument("run_b", type=click.Path(path_type=Path, file_okay=False, exists=True))
@click.option("--seed", type=click.IntRange(min=0), default=0, show_default=True, help="Seed of the bootstrap resampling.")
@json_option
@user_errors
def compare(run_a: Path, run_b: Path, seed: int, as_json: bool) -> None:
    """Compare two evaluate --log-dir runs over the same episodes, per split and in total.

    Both success rates, A - B with a paired bootstrap 95% interval, McNemar's exact p-value, and the
    episodes exactly one of them solved. Runs over different episodes are refused.
    """
    from langbench.report.compare import compare_runs
    from langbench.report.runs import load_run

    comparison = compare_runs(load_run(run_a), load_run(run_b), seed)
    if as_json:
        emit_json(comparison.to_json())
    else:
        click.echo(comparison.table())


@cli.command()
@click.option("--algo", type=click.Choice(["bc", "dagger", "ppo"]), required=True,
              help="bc: clone the stored optimal plans; dagger: the planner labels the states the learner reaches; ppo: masked PPO on the reward.")
@click.option("--data", type=click.Path(path_type=Path, file_okay=False), required=True, help="Dataset root with a train split, or the train split directory.")
@click.option("--out", type=click.Path(path_type=Path, file_okay=False), required=True, help="Run directory to write; rerunning the same command resumes it.")
@click.option("--seed", type=click.IntRange(min=0, max=2**31 - 1), default=0, show_default=True, help="Seed of the weights, the batch order and the rollouts.")
@click.option("--episodes", type=click.IntRange(min=1), default=None, help="Train on the first N train episodes [default: all].")
@click.option("--epochs", type=int, default=None, help="bc: epochs [default: until the loss on held-out train episodes stops improving, or 2,500,000 samples]; dagger: rounds, round 0 being bc [default: 4].")
@click.option("--steps", type=click.IntRange(min=1), default=None, help="ppo: environment steps [default: 100,000]; dagger: labelled learner steps per round [default: 2,000].")
@click.option("--init", "init", type=click.Path(path_type=Path, file_okay=False), default=None, help="Start from this run's policy and vocabulary (e.g. ppo from a bc run, which trains bc's episode policy).")
@click.option("--text-encoder", default=None, help="bag (hashed words and word pairs; bc and dagger's default), scratch (a GRU learned on the train vocabulary; ppo's default) or hf:NAME (a frozen Hugging Face encoder, from local files only).")
@click.option("--policy", type=click.Choice(["recurrent", "feedforward", "bag", "llarp"]), default=None,
              help="bc, dagger: recurrent (a GRU state carried across the episode's steps; the default) or feedforward (none); "
                   "ppo: bag, a cheap bag-of-words feed-forward policy (learn/ppo_policy.py; the default without --init), the episode policy "
                   "(recurrent or feedforward, as bc trains it; with --init of a bc run, the default), or llarp (a transformer LM over "
                   "the instruction and the episode's observations; needs --llm).")
@click.option("--memory/--no-memory", default=True, show_default=True, help="bc, dagger, and ppo with the episode policy: give the policy its memory of the episode (what it saw where, picked, placed, opened).")
@click.option("--mentions/--no-mentions", default=None,
              help="bc, dagger, and ppo with the episode policy: score each skill by where the instruction names its object or receptacle and the words around the name "
                   "[default: with the bag encoder, which it needs].")
@click.option("--detours/--no-detours", default=True, show_default=True,
              help="bc, dagger: also train on each stored plan replayed with detours to other receptacles before its empty-handed navigations.")
@click.option("--workers", type=click.IntRange(min=1), default=2, show_default=True, help="Processes that replay the stored plans into the step cache.")
@click.option("--envs", type=click.IntRange(min=1, max=65_536), default=None, help="ppo: copies of the batched env stepped at once [default: the run's, else 256; 128 for --policy llarp].")
@click.option("--device", type=click.Choice(["auto", "cpu", "cuda"]), default="auto", show_default=True, help="ppo: where the policy runs (auto: the GPU when torch sees one); the env stays on the CPU.")
@click.option("--tensorboard", type=click.Path(path_type=Path, file_okay=False), default=None, help="ppo: write TensorBoard logs here (needs the tensorboard package).")
@click.option("--llm", default=None, help="--policy llarp: scratch:LAYERS:WIDTH (LLaRP-Scratch, trained whole) or hf:PATH (a local pretrained causal LM, frozen).")
@click.option("--observation", type=click.Choice(["text", "image"]), default="text", show_default=True,
              help="--policy llarp: text = the symbolic view and the feedback line; image = also the robot's camera overview through --image-encoder.")
@click.option("--image-encoder", default=None, help="--observation image: hf:PATH, a local pretrained vision model (ViT, CLIP or SigLIP vision, DINOv2), frozen.")
@click.option("--image-size", type=click.IntRange(min=16, max=1024), default=None, help="--observation image: the camera frames' side in pixels [default: the image encoder's input size].")
@json_option
@user_errors
def train(algo: str, data: Path, out: Path, seed: int, episodes: int | None, epochs: int | None, steps: int | None, init: Path | None,
          text_encoder: str | None, policy: str | None, memory: bool, mentions: bool | None, detours: bool, workers: int, envs: int | None, device: str, tensorboard: Path | None,
          llm: str | None, observation: str, image_encoder: str | None, image_size: int | None, as_json: bool) -> None:
    """Train a policy on the train split (behaviour cloning, DAgger or PPO) into a run directory for `evaluate --agent learned`.

    Needs pip install 'langbench-rearrangement[learn]' (PyTorch, stable-baselines3, sb3-contrib, transformers, numba, tensorboard).
    """
    try:
        from langbench.learn.train import Algo, TrainSettings, train as train_run
    except ImportError as exc:
        raise UserError(f"train needs {install_hint('learn')} ({exc.name} is missing)") from None

    bars: dict[str, Any] = {}

    def progress(phase: str, done: int, total: int) -> None:
        from tqdm import tqdm

        bar = bars.get(phase) or bars.setdefault(phase, tqdm(total=total, desc=phase, disable=None, dynamic_ncols=True, leave=False))
        bar.update(done - bar.n)

    try:
        result = train_run(TrainSettings(Algo(algo), data, out, seed, episodes, epochs, steps, init, text_encoder, workers=workers,
                                         policy=policy, memory=memory, mentions=mentions, detours=detours, envs=envs, device=device, tensorboard=tensorboard, llm=llm,
                                         observation=observation, image_encoder=image_encoder, image_size=image_size), progress)
    finally:
        for bar in bars.values():
            bar.close()
    last = result.metrics[-1] if result.metrics else {}
    if as_json:
        emit_json({"run": str(result.run), "resumed": result.resumed, "last": last})
    else:
        click.echo(f"{result.run}: {'resumed, ' if result.resumed else ''}" + ", ".join(f"{k} {v}" for k, v in last.items()))


@cli.command("export-pddl")
@dataset_dir
@click.option("--out", type=click.Path(path_type=Path, file_okay=False), required=True, help="Directory for domain.pddl and the problem files.")
@click.option("--limit", type=click.IntRange(min=1), default=None, help="Export at most this many episodes per split.")
@no_verify_option
@user_errors
def export_pddl(directory: Path, out: Path, limit: int | None, no_verify: bool) -> None:
    """Write domain.pddl and one STRIPS problem per episode (goals compiled as needed) for other planners.

    DIRECTORY is a split directory (files go to OUT) or a dataset root (files go to OUT/<split>).
    """
    from langbench.pddl import export_dataset
    from langbench.world import load_catalogue

    exported = export_dataset(directory, out, load_catalogue(), limit, verify=not no_verify)
    compiled = sum(item.compiled for item in exported)
    click.echo(f"{len(exported)} problems -> {out} ({compiled} with a compiled goal in their own domain file)")


@cli.command()
@dataset_dir
@click.option("--format", "output_format", default="parquet", show_default=True, help="File format of the exported episodes: parquet, the one export writes.")
@click.option("--out", type=click.Path(path_type=Path, file_okay=False), required=True, help="Directory to write: empty, new, or an earlier export (only its files are replaced; .git and your files stay).")
@click.option("--license", "license_id", default="mit", show_default=True, help="License declared in the card and croissant.json: mit, apache-2.0, cc-by-4.0, cc-by-sa-4.0, cc-by-nc-4.0, cc0-1.0.")
@click.option("--name", default=None, help="Dataset name (pretty_name) in the card and Croissant [default: Language Rearrangement (langbench regeneration)].")
@click.option("--citation", "citation_file", type=click.Path(path_type=Path, dir_okay=False, exists=True), default=None,
              help="A BibTeX file cited in the card and croissant.json instead of the default: the LLaRP paper and langbench.")
@click.option("--date", "date_published", default=None, help="Publication date YYYY-MM-DD for croissant.json [default: none, so the export depends on its input alone].")
@user_errors
def export(directory: Path, output_format: str, out: Path, license_id: str, name: str | None, citation_file: Path | None,
           date_published: str | None) -> None:
    """Export a dataset as users load datasets: Parquet per split, a Hugging Face README.md card, croissant.json.

    Needs pip install 'langbench-rearrangement[export]'. The result loads with datasets.load_dataset(OUT), validates with
    langbench validate OUT, and plays with gymnasium.make(..., data=OUT/<split>).
    """
    try:
        from langbench.export.publish import export_dataset
    except ImportError as exc:
        raise UserError(f"export needs {install_hint('export')} ({exc.name} is missing)") from None
    from tqdm import tqdm

    from langbench.stats import dataset_stats

    citation = citation_file.read_text(encoding="utf-8") if citation_file else None
    with tqdm(unit="ep", desc="export", disable=None, dynamic_ncols=True) as bar:
        result = export_dataset(directory, out, license_id, name, bar.update, date_published, citation,
                                lambda: dataset_stats(directory).to_json()["splits"], output_format)
    click.echo(f"{sum(result.episodes.values())} episodes of {len(result.episodes)} splits in {result.files} Parquet files "
               f"({result.bytes:,} bytes) -> {out}, with README.md, export_manifest.json and croissant.json")


@cli.group()
def templates() -> None:
    """Check and count the instruction template library."""


template_dir = click.option("--dir", "directory", type=click.Path(path_type=Path, file_okay=False, exists=True), default=None, help="Template directory [default: the packaged library].")


@templates.command("lint")
@template_dir
@user_errors
def templates_lint(directory: Path | None) -> None:
    """Report every template problem as file:line: message; exits 1 when there is any."""
    from langbench.episodes.splits import load_splits
    from langbench.grounding.lint import lint_library

    findings = lint_library(directory, splits=load_splits())
    for finding in findings:
        click.echo(str(finding))
    click.echo(f"{len(findings)} problems" if findings else "OK: no problems")
    if findings:
        raise SystemExit(1)


@templates.command("count")
@template_dir
@json_option
@user_errors
def templates_count(directory: Path | None, as_json: bool) -> None:
    """Count families and phrasings per split (those its mix gives episodes) and the distinct instructions the train families can produce."""
    from langbench.episodes.splits import load_splits
    from langbench.templates import load_library
    from langbench.grounding.space import library_counts
    from langbench.world import load_catalogue

    counts = library_counts(load_library(directory).templates, load_catalogue(), load_splits())
    if as_json:
        emit_json(counts)
        return
    for split, entry in counts["by_split"].items():  # type: ignore[union-attr]
        click.echo(f"{split:<26} families {entry['families']:>3}  phrasings {entry['phrasings']:>4}")
    click.echo(f"{'total':<26} families {counts['families']:>3}  phrasings {counts['phrasings']:>4}")
    click.echo(f"distinct train instructions {counts['distinct_train_instructions']:,}")


@cli.command()
@click.argument("shard", type=click.Path(path_type=Path, dir_okay=False))
@click.option("--index", type=click.IntRange(min=0), default=0, show_default=True, help="Episode number within the shard, from 0.")
@click.option("--out", type=click.Path(path_type=Path, dir_okay=False), required=True, help="PNG file to write.")
@click.option("--view", type=click.Choice(["top", "ego"]), default="top", show_default=True,
              help="top: plan with route and caption; ego: the robot's views side by side, the env's camera (what the agent receives).")
@click.option("--at", "at", default=None, help="ego only: receptacle the robot stands at [default: its start pose].")
@click.option("--size", type=click.IntRange(min=16, max=4096), default=None, help="ego only: side of each square view in pixels, like the env's rgb_size [default: 336].")
@click.option("--meshes", type=click.Path(path_type=Path, file_okay=False), default=None,
              help="Directory of real meshes (<category>.obj or .glb) drawn instead of the primitives.")
@no_verify_option
@user_errors
def render(shard: Path, index: int, out: Path, view: str, at: str | None, size: int | None, meshes: Path | None, no_verify: bool) -> None:
    """Draw one episode of a shard (or an exported Parquet file) as a PNG: a top-down plan or the robot's egocentric view."""
    from itertools import islice

    from langbench.episodes.reader import read_episodes, shard_listing
    from langbench.scenes.render import View, render_episode
    from langbench.world import load_catalogue

    episode = next(islice(read_episodes(shard, None if no_verify else shard_listing(shard)), index, None), None)
    if episode is None:
        raise UserError(f"{shard}: --index {index} is past the last episode")
    labels = render_episode(episode, load_catalogue(), out, View(view), at, meshes, size)
    shown = f" ({len(labels)} view{'s, left to right' if len(labels) > 1 else ''}: {'; '.join(labels)})" if labels else ""
    click.echo(f"{episode.episode_id} -> {out}{shown}")


@cli.command("import-llarp")
@click.argument("files", nargs=-1, required=True, type=click.Path(path_type=Path, dir_okay=False, exists=True))
@click.option("--out", type=click.Path(path_type=Path, file_okay=False), required=True, help="Dataset root to write one split directory per file into.")
@click.option("--split", default=None, help="Name the dataset of a single file instead of reading it off the contents and file name.")
@json_option
@user_errors
def import_llarp(files: tuple[Path, ...], out: Path, split: str | None, as_json: bool) -> None:
    """Convert official LLaRP release episode pickles into langbench split directories (loaded with a restricted unpickler).

    Each file is imported on its own: the good ones are written, each failure is one line on
    stderr. Exits 1 when some files failed, 2 when none could be imported.
    """
    from langbench.importers import import_llarp as convert

    imported, failed = convert(list(files), out, split)
    if as_json:
        emit_json({"imported": [{**vars(i), "directory": str(i.directory)} for i in imported],
                   "failed": [{"file": str(f.path), "error": str(f.error)} for f in failed]})
    for item in imported if not as_json else ():
        click.echo(f"{item.split}: {item.episodes} episodes -> {item.directory} (named by {item.mapped_by}; our optimal plans "
                   f"{item.plan_steps} skills, the release's {item.release_steps}; {item.shortened} shorter than the release's replayed)")
    for failure in failed:
        click.echo(f"error: {failure.error}", err=True)
    if failed:
        raise SystemExit(1 if imported else 2)


def main() -> None:
    cli(prog_name="langbench")
