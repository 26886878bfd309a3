"""Language-model agents for `langbench evaluate --agent llm`: any OpenAI-compatible chat server.

client (retries, fatal errors) -> prompt (what the model is told) -> frames (camera images in messages) -> parser (its answer as skills)
-> protocols (plan / replan over one episode) -> log (trajectories, resume) -> run (a whole dataset).
Needs the optional `openai` client: pip install 'langbench-rearrangement[llm]'.
"""

from langbench.env.llm.client import ClientSettings
from langbench.env.llm.frames import Observation
from langbench.env.llm.prompt import Prompt
from langbench.env.llm.protocols import Protocol
from langbench.env.llm.run import LLMRun, evaluate_llm

__all__ = ["ClientSettings", "LLMRun", "Observation", "Prompt", "Protocol", "evaluate_llm"]
