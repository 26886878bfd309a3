"""Bind template placeholders to catalogue entities under their constraints and write the instruction."""

from langbench.grounding.bind import GroundedTask, GroundingContext, ground_template
from langbench.grounding.surface import realise

__all__ = ["GroundedTask", "GroundingContext", "ground_template", "realise"]
