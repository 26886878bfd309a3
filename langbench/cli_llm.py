"""The language-model options of `langbench evaluate`: one option decorator, run configs, exit codes, Ctrl-C.

`--config FILE` turns a TOML or YAML file (a run's run.json is one) into the command's defaults through
click's `default_map`, so the command line wins; `config_of` writes the options back in that form.
"""

from __future__ import annotations

import math
import sys
from collections.abc import Callable
from pathlib import Path
from typing import Any

import click

from langbench.errors import LangbenchError


class ConfigError(click.ClickException):
    """A config file that cannot be used: one line on stderr, exit code 2."""

    exit_code = 2


class EnumChoice(click.Choice):
    """The values of an enum as choices, imported when a command is parsed (so `langbench` starts without gymnasium)."""

    def __init__(self, module: str, name: str) -> None:
        self._enum = (module, name)
        super().__init__(())

    @property  # type: ignore[override]
    def choices(self) -> tuple[str, ...]:
        import importlib

        return tuple(member.value for member in getattr(importlib.import_module(self._enum[0]), self._enum[1]))

    @choices.setter
    def choices(self, value: Any) -> None:
        """click's __init__ sets the choices; ours come from the enum."""


class FiniteFloat(click.FloatRange):
    """A float option in a range that refuses NaN and infinity, which every bound lets through (NaN compares false),
    from the command line and from --config alike (click converts default_map values with the option's type)."""

    def convert(self, value: Any, param: click.Parameter | None, ctx: click.Context | None) -> Any:
        number = super().convert(value, param, ctx)
        if not math.isfinite(number):
            self.fail(f"{value!r} is not a finite number", param, ctx)
        return number


LLM_OPTIONS: set[str] = set()  # the parameter names of the language-model options, filled by llm_options
CONFIG_LEFT_OUT = frozenset({"config", "log_dir", "as_json"})  # where a run writes is not part of the run


def llm_options(command: Callable[..., Any]) -> Callable[..., Any]:
    """The options of `evaluate --agent llm`, in --help order; any of them given with another agent is an error."""
    options = [
        click.option("--model", default=None, help="The model name the server knows, e.g. gpt-4o-mini or Qwen/Qwen2.5-7B-Instruct."),
        click.option("--base-url", default=None, help="The OpenAI-compatible endpoint, e.g. http://localhost:8000/v1 [default: $OPENAI_BASE_URL, else OpenAI]."),
        click.option("--api-key-env", default="OPENAI_API_KEY", show_default=True, help="Environment variable holding the API key (a local server needs none); the key is never written anywhere."),
        click.option("--protocol", type=EnumChoice("langbench.runs.llm.protocols", "Protocol"), default="replan", show_default=True, help="plan = one whole plan per episode (ZS-LLaMA); replan = new plans after feedback (ZS-ChatGPT)."),
        click.option("--temperature", type=FiniteFloat(min=0.0), default=0.0, show_default=True, help="Sampling temperature."),
        click.option("--repeats", type=click.IntRange(min=1), default=1, show_default=True, help="Play every episode K times, repeat r sending seed SEED+r (SEED 0 if --seed is not given); success is the mean over repeats, with standard errors over repeats and over episodes."),
        click.option("--concurrency", type=click.IntRange(min=1), default=8, show_default=True, help="Episodes in flight at once; the results do not depend on it."),
        click.option("--prompt", "prompt_file", type=click.Path(path_type=Path, dir_okay=False), default=None, help="Your own prompt template ($receptacles, $containers, $objects, $actions) [default: the built-in one]."),
        click.option("--cache", "cache_dir", type=click.Path(path_type=Path, file_okay=False), default=None, help="Answer repeated requests from a reply cache in this directory (a SQLite file, shared safely by concurrent runs) [default: no cache]."),
        click.option("--cache-mode", type=EnumChoice("langbench.runs.llm.cache", "CacheMode"), default="read-write", show_default=True, help="read-write: use and fill the cache; read-only: use it, never change it; refresh: ask again and replace."),
        click.option("--max-tries", type=click.IntRange(min=1), default=6, show_default=True, help="Tries per request on timeouts, connection errors, 429, 5xx and malformed replies before the episode counts as given up."),
        click.option("--retry-delay", type=FiniteFloat(min=0.0), default=1.0, show_default=True, help="Seconds before the first retry; doubles each time, with jitter (a Retry-After header is waited at least)."),
        click.option("--timeout", type=FiniteFloat(min=0.1), default=120.0, show_default=True, help="Seconds one request may take, from sending it to the last byte of its reply."),
        click.option("--max-tokens", type=click.IntRange(min=1), default=None, help="The most tokens one reply may have [default: the server's]."),
        click.option("--stream", is_flag=True, help="Ask for replies as a stream of events (for servers that only stream); the result is the same."),
        click.option("--requests-per-minute", type=FiniteFloat(min=0.0, min_open=True), default=None, help="Send at most this many requests a minute, across all episodes in flight [default: no limit]."),
        click.option("--tokens-per-minute", type=FiniteFloat(min=0.0, min_open=True), default=None, help="Spend at most about this many tokens a minute, across all episodes in flight [default: no limit]."),
        click.option("--max-total-tokens", type=click.IntRange(min=1), default=None, help="Stop before the run's prompt + completion tokens could pass N; finished episodes are kept and a rerun with a larger N resumes."),
        click.option("--price-input", type=FiniteFloat(min=0.0), default=None, help="Price per million prompt tokens: each split and the run get a cost."),
        click.option("--observation", type=EnumChoice("langbench.runs.llm.frames", "Observation"), default="text", show_default=True,
                     help="text = the feedback line; image = the robot's camera frame (base64 PNG image_url part) with every feedback message, the objects seen left out of the line, as for a vision-language model; both = line and frame."),
        click.option("--image-history", type=click.IntRange(min=1), default=1, show_default=True, help="Camera frames kept in the conversation (--observation image|both)."),
        click.option("--image-size", type=click.IntRange(min=16, max=1024), default=336, show_default=True, help="Side of the frames sent, in pixels (--observation image|both)."),
        click.option("--price-output", type=FiniteFloat(min=0.0), default=None, help="Price per million completion tokens (with --price-input)."),
    ]
    before = len(getattr(command, "__click_params__", []))
    for option in reversed(options):
        command = option(command)
    LLM_OPTIONS.update(param.name for param in command.__click_params__[before:])  # type: ignore[attr-defined]
    return command


def load_config(context: click.Context, param: click.Parameter, value: Path | None) -> Path | None:
    """--config FILE: its options become the command's defaults (click's default_map), so the command line wins."""
    if value is None:
        return None
    from langbench.runs.llm.config import load_config as read

    try:
        options = read(value)
    except LangbenchError as exc:
        raise ConfigError(str(exc)) from None
    by_name = {opt.lstrip("-").replace("-", "_"): p for p in context.command.params for opt in (*p.opts, p.name or "")}
    defaults: dict[str, Any] = {}
    for key, given in options.items():
        target = by_name.get(key.replace("-", "_"))
        if target is None or target.name in CONFIG_LEFT_OUT:
            raise ConfigError(f"{value}: {key!r} is not an option of {context.command.name} that a config may set")
        multiple = getattr(target, "multiple", False)
        defaults[target.name] = [given] if multiple and isinstance(given, str) else given  # type: ignore[index]
    context.default_map = {**(context.default_map or {}), **defaults}
    return value


def config_of(context: click.Context) -> dict[str, Any]:
    """The command's options in config form (long option names, no unset ones), as run.json records them."""
    config: dict[str, Any] = {}
    for param in context.command.params:
        value = context.params.get(param.name or "")
        if param.name in CONFIG_LEFT_OUT or value is None or not isinstance(param, click.Option):
            continue
        name = max(param.opts, key=len).lstrip("-").replace("-", "_")
        config[name] = str(value) if isinstance(value, Path) else list(value) if isinstance(value, tuple) else value
    return config


INCOMPLETE = 3  # exit code of a language-model run that left plays given up or unplayed


def evaluate_model(data: Path, splits: tuple[str, ...], max_episodes: int | None, harder: bool, seed: int | None, verify: bool,
                   config: dict[str, Any], model: str | None, log_dir: Path | None, prompt_file: Path | None, cache_dir: Path | None,
                   cache_mode: str, protocol: str, repeats: int, concurrency: int, requests_per_minute: float | None,
                   tokens_per_minute: float | None, max_total_tokens: int | None, price_input: float | None,
                   price_output: float | None, observation: str, image_history: int, image_size: int, **client: Any) -> Any:
    """evaluate --agent llm: the run from the options, played with a progress bar; Ctrl-C is one line and a resumable log."""
    from tqdm import tqdm

    from langbench.runs.llm import ClientSettings, LLMRun, Observation, Prompt, Protocol, evaluate_llm
    from langbench.runs.llm.cache import CacheMode

    if not model:
        raise LangbenchError("--agent llm needs --model NAME")
    if (price_input is None) != (price_output is None):
        raise LangbenchError("--price-input and --price-output go together")
    run = LLMRun(ClientSettings(model=model, seed=seed, **client), Protocol(protocol), Prompt.load(prompt_file), harder, concurrency,
                 max_episodes, verify, repeats, cache_dir, CacheMode(cache_mode), (requests_per_minute, tokens_per_minute),
                 max_total_tokens, (price_input, price_output) if price_input is not None else None, config,  # type: ignore[arg-type]
                 Observation(observation), image_history, image_size)
    try:
        with tqdm(unit="ep", desc=model, disable=None, dynamic_ncols=True) as bar:
            return evaluate_llm(data, run, splits, log_dir, on_episode=bar.update, on_note=lambda line: bar.write(line, file=sys.stderr))
    except KeyboardInterrupt:
        kept = f"the finished episodes are in {log_dir}: rerun the same command to resume" if log_dir else "nothing was kept (no --log-dir)"
        click.echo(f"interrupted: {kept}", err=True)
        raise SystemExit(130) from None


def incomplete(run: dict[str, Any], gave_up: int, log_dir: Path | None) -> None:
    """Say on stderr, and with exit code 3, that a language-model run's score does not cover every play."""
    again = "rerun with the same --log-dir to play them" if log_dir else "rerun with --log-dir to keep what finishes"
    if run.get("stopped_by_token_budget"):
        click.echo(f"incomplete: {run['unfinished']} episodes not played before --max-total-tokens "
                   f"({run['total_tokens']} tokens spent); raise it and {again}", err=True)
    if gave_up:
        click.echo(f"incomplete: {gave_up} episodes gave up (the server kept failing: see gave_up in --json or the log; "
                   f"requests that failed: {run.get('failed_requests')}); {again}", err=True)
    if gave_up or run.get("stopped_by_token_budget"):
        raise SystemExit(INCOMPLETE)
