"""Which player `langbench evaluate --agent NAME` plays: one builder a kind, registered in `PLAYERS`.

A builder gets the agent's name and the command's options by parameter name (each kind reads the
options of its own group, cli_evaluate.py) and returns a `Player` (runs/player.py). `--agent` names a
registered kind, else a built-in agent (random, oracle, explorer) or a `module:Class`, which runs
sandboxed. A new kind of player is a subclass of `Player` in a file of its own and one line here.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from pathlib import Path
from typing import Any

from langbench.errors import LangbenchError, install_hint
from langbench.runs.agents import BASELINES, agent_factory
from langbench.runs.player import AgentPlayer, Player
from langbench.sandbox.seal import Containment, Seal

Options = Mapping[str, Any]
Builder = Callable[[str, Options], Player]

BUILT_IN = "built-in"  # random, oracle, explorer
SANDBOXED = "module:Class"


def agent_player(agent: str, options: Options) -> Player:
    """A built-in agent by name, or a user's `module:Class` in its own process, contained as the options say."""
    if options.get("sealed") and options.get("no_seal"):
        raise LangbenchError("--sealed and --no-seal contradict each other")
    seal = Seal.REQUIRED if options.get("sealed") else Seal.OFF if options.get("no_seal") else Seal.AUTO
    hidden = tuple(Path(path) for path in (options.get("data"), options.get("log_dir")) if path is not None)
    containment = Containment(seal, bool(options.get("agent_network")), int(options["agent_memory"] * 2**30), hidden=hidden)
    return AgentPlayer(agent_factory(agent, options["step_timeout"], containment), agent, options.get("seed") or 0)


def learned_player(agent: str, options: Options) -> Player:
    """A run directory `langbench train` wrote, played in this process (greedy, or sampled with --sample)."""
    checkpoint, greedy = options.get("checkpoint"), not options.get("sample")
    if checkpoint is None:
        raise LangbenchError("--agent learned needs --checkpoint RUN (a directory `langbench train` wrote)")
    try:
        from langbench.learn.rundir import is_llarp_run

        if is_llarp_run(Path(checkpoint)):  # only a LLaRP run needs its module (and the batched env's numba)
            from langbench.learn.llarp_run import llarp_agent_factory

            return AgentPlayer(llarp_agent_factory(Path(checkpoint), greedy=greedy), agent, options.get("seed") or 0)
        from langbench.learn.agent import learned_agent_factory
    except ImportError as exc:
        raise LangbenchError(f"--agent learned needs {install_hint('learn')} ({exc.name} is missing)") from None
    return AgentPlayer(learned_agent_factory(Path(checkpoint), greedy=greedy), agent, options.get("seed") or 0)


def llm_player(agent: str, options: Options) -> Player:
    """A language model behind an OpenAI-compatible server, as the --model ... options say."""
    from langbench.runs.llm import ClientSettings, LLMPlayer, LLMRun, Observation, Prompt, Protocol
    from langbench.runs.llm.cache import CacheMode

    if not options.get("model"):
        raise LangbenchError("--agent llm needs --model NAME")
    prices = options.get("price_input"), options.get("price_output")
    if (prices[0] is None) != (prices[1] is None):
        raise LangbenchError("--price-input and --price-output go together")
    client = ClientSettings(model=options["model"], seed=options.get("seed"), base_url=options.get("base_url"),
                            api_key_env=options["api_key_env"], temperature=options["temperature"], max_tries=options["max_tries"],
                            retry_delay=options["retry_delay"], timeout=options["timeout"], max_tokens=options.get("max_tokens"),
                            stream=options["stream"])
    run = LLMRun(client, Protocol(options["protocol"]), Prompt.load(options.get("prompt_file")), options["concurrency"],
                 options["repeats"], options.get("cache_dir"), CacheMode(options["cache_mode"]),
                 (options.get("requests_per_minute"), options.get("tokens_per_minute")), options.get("max_total_tokens"),
                 prices if prices[0] is not None else None, Observation(options["observation"]),  # type: ignore[arg-type]
                 options["image_history"], options["image_size"])
    return LLMPlayer(run, on_note=options.get("on_note"))


PLAYERS: dict[str, Builder] = {
    "learned": learned_player,
    "llm": llm_player,
}


def kind_of(agent: str) -> str:
    """The kind of player `--agent` names: a registered one, a built-in agent, or a user's module:Class."""
    if agent in PLAYERS:
        return agent
    return BUILT_IN if agent in BASELINES or ":" not in agent or agent.startswith("langbench.") else SANDBOXED


def build_player(agent: str, options: Options) -> Player:
    """The player `--agent agent` names, built from the command's options."""
    return PLAYERS.get(agent, agent_player)(agent, options)
