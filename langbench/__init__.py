"""langbench: the Language Rearrangement benchmark as a pip-installable generator, validator and environment."""

__version__ = "0.6.0"
