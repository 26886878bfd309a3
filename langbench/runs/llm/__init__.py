"""Language-model agents for `langbench evaluate --agent llm`: any OpenAI-compatible chat server.

reply (a body read as an answer) -> cache (replies on disk) and limits (rates, token budget) -> client
(retries, fatal errors) -> prompt (what the model is told) -> frames (camera images in messages) -> parser (its answer as skills) -> protocols
(plan / replan over one episode) -> player (the harness's player: concurrency, seeds per repeat, the
budget) -> config (run.json read back as options). loopback is a scripted chat server on 127.0.0.1 for tests and
benchmarks.
Needs the optional `openai` client: pip install 'langbench-rearrangement[llm]'.
"""

from langbench.runs.llm.client import ClientSettings
from langbench.runs.llm.frames import Observation
from langbench.runs.llm.prompt import Prompt
from langbench.runs.llm.protocols import Protocol
from langbench.runs.llm.player import LLMPlayer, LLMRun

__all__ = ["ClientSettings", "LLMPlayer", "LLMRun", "Observation", "Prompt", "Protocol"]
