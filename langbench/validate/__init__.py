"""Check a dataset: checksums, schema, plans replayed, entities present, physics, split hygiene."""

from langbench.episodes.discovery import split_directories
from langbench.validate.dataset import ValidateOptions, validate_dataset
from langbench.validate.report import CheckTally, ValidationReport

__all__ = ["CheckTally", "ValidateOptions", "ValidationReport", "split_directories", "validate_dataset"]
