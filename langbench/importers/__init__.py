"""Importers of datasets made elsewhere into langbench shards: the official LLaRP release's episode pickles."""

from langbench.importers.llarp import FailedFile, ImportedSplit, import_llarp
from langbench.importers.unpickle import UnsafePickleError, safe_load

__all__ = ["FailedFile", "ImportedSplit", "UnsafePickleError", "import_llarp", "safe_load"]
