"""Check a dataset directory: checksums, schema, and every stored plan replayed through the goal evaluator."""

from langbench.validate.checks import CheckTally, ValidationReport, validate_dataset

__all__ = ["CheckTally", "ValidationReport", "validate_dataset"]
