"""Language-model agents for `langbench evaluate --agent llm`: any OpenAI-compatible chat server.

reply (a body read as an answer) -> cache (replies on disk) and limits (rates, token budget) -> client
(retries, fatal errors) -> prompt (what the model is told) -> frames (camera images in messages) -> parser (its answer as skills) -> protocols
(plan / replan over one episode) -> log (trajectories, run.json, resume) -> config (run.json read back as
options) -> run (a whole dataset, repeats). loopback is a scripted chat server on 127.0.0.1 for tests and
benchmarks.
Needs the optional `openai` client: pip install 'langbench-rearrangement[llm]'.
"""

from langbench.runs.llm.client import ClientSettings
from langbench.runs.llm.frames import Observation
from langbench.runs.llm.prompt import Prompt
from langbench.runs.llm.protocols import Protocol
from langbench.runs.llm.run import LLMRun, evaluate_llm

__all__ = ["ClientSettings", "LLMRun", "Observation", "Prompt", "Protocol", "evaluate_llm"]
