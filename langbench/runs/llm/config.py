"""Run configs: a TOML or YAML (or JSON) file of `evaluate` options, the form run.json is written in.

A config is one mapping of option names (`model`, `max-episodes` or `max_episodes`, ...) to values; its
`recorded` key, which run.json adds, is what a run measured and is ignored. The command line turns the
mapping into its defaults (click's `default_map`), so any option given on the command line wins.
"""

from __future__ import annotations

import tomllib
from pathlib import Path
from typing import Any

import yaml

from langbench.runs.spec import RECORDED
from langbench.errors import LangbenchError

MAX_CONFIG_BYTES = 1 << 20


def load_config(path: Path) -> dict[str, Any]:
    """The options in `path` by name as written (dashes and underscores both allowed); `recorded` left out."""
    try:
        if not path.is_file() or path.stat().st_size > MAX_CONFIG_BYTES:
            raise LangbenchError("not a config file (a TOML, YAML or JSON file under 1 MB)", path)
        text = path.read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as exc:
        raise LangbenchError(f"cannot read the config ({exc.__class__.__name__})", path) from None
    try:
        data = tomllib.loads(text) if path.suffix == ".toml" else yaml.safe_load(text)
    except tomllib.TOMLDecodeError as exc:
        raise LangbenchError(f"not valid TOML ({exc})", path) from None
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        where = f"{path}:{mark.line + 1}" if mark is not None else path
        raise LangbenchError(f"not valid YAML ({getattr(exc, 'problem', None) or exc})", where) from None
    if data is None:
        return {}
    if not isinstance(data, dict) or not all(isinstance(key, str) for key in data):
        raise LangbenchError("a config is a mapping of option names to values", path)
    return {key: value for key, value in data.items() if key != RECORDED}
