"""The options of `langbench evaluate`, grouped by the kind of player they go with, run configs and exit codes.

Every option belongs to one group: the run's own (any player), or one kind of player's
(runs/players.py: a module:Class agent, a learned run, a language model). `--help` shows them group by
group, and one rule holds for all of them: an option of another kind's group than `--agent`'s, given
on the command line or by --config at a value other than its default, is an error naming both.
`--config FILE` turns a TOML or YAML file (a run's run.json is one) into the command's defaults through
click's `default_map`, so the command line wins; `config_of` writes the options back in that form.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from pathlib import Path
from typing import Any

import click

from langbench.errors import LangbenchError


class OptionError(click.ClickException):
    """An option or a config file that cannot be used: one line on stderr, exit code 2."""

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


RUN = "run"  # the group of the options every player takes
SANDBOXED = "module:Class"  # the kinds of player (runs/players.py's kind_of) that have options of their own
GROUPS = {  # group -> the --help section's title, and what an option of it goes with
    RUN: ("Run options (any agent)", "any agent"),
    SANDBOXED: ("A module:Class agent (run in its own process, sealed where the kernel allows)", "a module:Class agent"),
    "learned": ("--agent learned (a run directory `langbench train` wrote)", "--agent learned"),
    "llm": ("--agent llm (a language model behind an OpenAI-compatible server)", "--agent llm"),
}
CONFIG_LEFT_OUT = frozenset({"config", "log_dir", "as_json"})  # where a run writes is not part of the run


class GroupedOption(click.Option):
    """An option of one group of GROUPS."""

    def __init__(self, *args: Any, group: str = RUN, **kwargs: Any) -> None:
        super().__init__(*args, **kwargs)
        self.group = group


def group_of(param: click.Parameter) -> str:
    return getattr(param, "group", RUN)


class GroupedCommand(click.Command):
    """A command whose --help lists its options group by group."""

    def format_options(self, ctx: click.Context, formatter: click.HelpFormatter) -> None:
        rows: dict[str, list[tuple[str, str]]] = {}
        for param in self.get_params(ctx):
            if (row := param.get_help_record(ctx)) is not None:
                rows.setdefault(group_of(param), []).append(row)
        for group, (title, _) in GROUPS.items():
            if group in rows:
                with formatter.section(title):
                    formatter.write_dl(rows[group])


def check_groups(context: click.Context, kind: str) -> None:
    """One line for the first option given that goes with another kind of player than `kind`."""
    for param in context.command.params:
        group = group_of(param)
        if group not in (RUN, kind) and option_given(context, param):
            raise OptionError(f"{param.opts[0]} goes with {GROUPS[group][1]} only")


def option_given(context: click.Context, param: click.Parameter) -> bool:
    """Whether the user set this option: on the command line, or in a --config file at a value other than its default."""
    source = context.get_parameter_source(param.name or "")
    if source is click.core.ParameterSource.DEFAULT_MAP:
        return context.params.get(param.name or "") != param.get_default(context)
    return source is not click.core.ParameterSource.DEFAULT


def grouped(group: str, *options: Callable[..., Any]) -> Callable[[Callable[..., Any]], Callable[..., Any]]:
    """A decorator adding `options` (click.option's arguments, as `option(...)` below) to a command, in --help order."""
    def decorate(command: Callable[..., Any]) -> Callable[..., Any]:
        for decls, attrs in reversed(options):  # type: ignore[misc]
            command = click.option(*decls, cls=GroupedOption, group=group, **attrs)(command)
        return command

    return decorate


def option(*decls: str, **attrs: Any) -> tuple[tuple[str, ...], dict[str, Any]]:
    return decls, attrs


sandbox_options = grouped(
    SANDBOXED,
    option("--step-timeout", type=FiniteFloat(min=0.0, min_open=True), default=60.0, show_default=True,
           help="Seconds the agent may take for one reset() or act()."),
    option("--sealed", is_flag=True, help="Refuse to run the agent unsealed (sealing is the default wherever the kernel allows it)."),
    option("--no-seal", is_flag=True, help="Run the agent unsealed, as our user beside us (the run records sealed: false)."),
    option("--agent-network", is_flag=True, help="Let the sealed agent reach the network (e.g. its own model server)."),
    option("--agent-memory", type=FiniteFloat(min=0.0625, max=4096), default=4.0, show_default=True,
           help="GiB of address space the agent's process may map."),
)
learned_options = grouped(
    "learned",
    option("--checkpoint", type=click.Path(path_type=Path, file_okay=False), default=None, help="The run directory `langbench train` wrote."),
    option("--sample", is_flag=True, help="Draw each skill from the policy instead of taking the most likely one (greedy, the default)."),
)


def llm_options(command: Callable[..., Any]) -> Callable[..., Any]:
    """The options of `evaluate --agent llm`, in --help order."""
    return grouped("llm", *[
        option("--model", default=None, help="The model name the server knows, e.g. gpt-4o-mini or Qwen/Qwen2.5-7B-Instruct."),
        option("--base-url", default=None, help="The OpenAI-compatible endpoint, e.g. http://localhost:8000/v1 [default: $OPENAI_BASE_URL, else OpenAI]."),
        option("--api-key-env", default="OPENAI_API_KEY", show_default=True, help="Environment variable holding the API key (a local server needs none); the key is never written anywhere."),
        option("--protocol", type=EnumChoice("langbench.runs.llm.protocols", "Protocol"), default="replan", show_default=True, help="plan = one whole plan per episode (ZS-LLaMA); replan = new plans after feedback (ZS-ChatGPT)."),
        option("--temperature", type=FiniteFloat(min=0.0), default=0.0, show_default=True, help="Sampling temperature."),
        option("--concurrency", type=click.IntRange(min=1), default=8, show_default=True, help="Episodes in flight at once; the results do not depend on it."),
        option("--prompt", "prompt_file", type=click.Path(path_type=Path, dir_okay=False), default=None, help="Your own prompt template ($receptacles, $containers, $objects, $actions) [default: the built-in one]."),
        option("--cache", "cache_dir", type=click.Path(path_type=Path, file_okay=False), default=None, help="Answer repeated requests from a reply cache in this directory (a SQLite file, shared safely by concurrent runs) [default: no cache]."),
        option("--cache-mode", type=EnumChoice("langbench.runs.llm.cache", "CacheMode"), default="read-write", show_default=True, help="read-write: use and fill the cache; read-only: use it, never change it; refresh: ask again and replace."),
        option("--max-tries", type=click.IntRange(min=1), default=6, show_default=True, help="Tries per request on timeouts, connection errors, 429, 5xx and malformed replies before the episode counts as given up."),
        option("--retry-delay", type=FiniteFloat(min=0.0), default=1.0, show_default=True, help="Seconds before the first retry; doubles each time, with jitter (a Retry-After header is waited at least)."),
        option("--timeout", type=FiniteFloat(min=0.1), default=120.0, show_default=True, help="Seconds one request may take, from sending it to the last byte of its reply."),
        option("--max-tokens", type=click.IntRange(min=1), default=None, help="The most tokens one reply may have [default: the server's]."),
        option("--stream", is_flag=True, help="Ask for replies as a stream of events (for servers that only stream); the result is the same."),
        option("--requests-per-minute", type=FiniteFloat(min=0.0, min_open=True), default=None, help="Send at most this many requests a minute, across all episodes in flight [default: no limit]."),
        option("--tokens-per-minute", type=FiniteFloat(min=0.0, min_open=True), default=None, help="Spend at most about this many tokens a minute, across all episodes in flight [default: no limit]."),
        option("--max-total-tokens", type=click.IntRange(min=1), default=None, help="Stop before the run's prompt + completion tokens could pass N; finished episodes are kept and a rerun with a larger N resumes."),
        option("--price-input", type=FiniteFloat(min=0.0), default=None, help="Price per million prompt tokens: each split and the run get a cost."),
        option("--observation", type=EnumChoice("langbench.runs.llm.frames", "Observation"), default="text", show_default=True,
                     help="text = the feedback line; image = the robot's camera frame (base64 PNG image_url part) with every feedback message, the objects seen left out of the line, as for a vision-language model; both = line and frame."),
        option("--image-history", type=click.IntRange(min=1), default=1, show_default=True, help="Camera frames kept in the conversation (--observation image|both)."),
        option("--image-size", type=click.IntRange(min=16, max=1024), default=336, show_default=True, help="Side of the frames sent, in pixels (--observation image|both)."),
        option("--price-output", type=FiniteFloat(min=0.0), default=None, help="Price per million completion tokens (with --price-input)."),
    ])(command)


def load_config(context: click.Context, param: click.Parameter, value: Path | None) -> Path | None:
    """--config FILE: its options become the command's defaults (click's default_map), so the command line wins."""
    if value is None:
        return None
    from langbench.runs.llm.config import load_config as read

    try:
        options = read(value)
    except LangbenchError as exc:
        raise OptionError(str(exc)) from None
    by_name = {opt.lstrip("-").replace("-", "_"): p for p in context.command.params for opt in (*p.opts, p.name or "")}
    defaults: dict[str, Any] = {}
    for key, given in options.items():
        target = by_name.get(key.replace("-", "_"))
        if target is None or target.name in CONFIG_LEFT_OUT:
            raise OptionError(f"{value}: {key!r} is not an option of {context.command.name} that a config may set")
        multiple = getattr(target, "multiple", False)
        defaults[target.name] = [given] if multiple and isinstance(given, str) else given  # type: ignore[index]
    context.default_map = {**(context.default_map or {}), **defaults}
    return value


def config_of(context: click.Context, kind: str) -> dict[str, Any]:
    """The options of the run's group and of the player's `kind` in config form (long option names, no unset ones), as
    run.json records them."""
    config: dict[str, Any] = {}
    for param in context.command.params:
        value = context.params.get(param.name or "")
        if param.name in CONFIG_LEFT_OUT or value is None or not isinstance(param, click.Option) or group_of(param) not in (RUN, kind):
            continue
        name = max(param.opts, key=len).lstrip("-").replace("-", "_")
        config[name] = str(value) if isinstance(value, Path) else list(value) if isinstance(value, tuple) else value
    return config


INCOMPLETE = 3  # exit code of a language-model run that left plays given up or unplayed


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
