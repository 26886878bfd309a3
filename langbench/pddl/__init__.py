"""The household domain (langbench.domain) as a unified-planning model, and the PDDL files written from it."""

from langbench.pddl.export import DOMAIN_FILE, ExportedProblem, episode_problem, export_dataset
from langbench.pddl.model import DomainModel, skill_of

__all__ = ["DOMAIN_FILE", "DomainModel", "ExportedProblem", "episode_problem", "export_dataset", "skill_of"]
