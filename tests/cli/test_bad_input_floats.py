"""Float options refuse NaN and infinity at parsing, on the command line and in --config (issue 33, item 12).

Every range lets NaN through (it compares false with any bound), and an infinite timeout or price passes a
lower bound: a NaN --temperature crashed the run, a NaN --requests-per-minute was ignored and a NaN price
made run.json invalid JSON. One click type (cli_evaluate.FiniteFloat) holds every float option to finite values.
"""

from __future__ import annotations

from pathlib import Path

import click
import pytest
from click.testing import CliRunner, Result

from langbench.cli import cli

FLOAT_OPTIONS = ["--step-timeout", "--agent-memory", "--timeout", "--temperature", "--retry-delay", "--requests-per-minute", "--tokens-per-minute",
                 "--price-input", "--price-output"]


def evaluate(tmp_path: Path, *args: str) -> Result:
    return CliRunner().invoke(cli, ["evaluate", "--data", str(tmp_path), *args], catch_exceptions=False)


def assert_refused(result: Result, option: str) -> None:
    assert result.exit_code == 2 and "Traceback" not in result.output, result.output
    assert f"Invalid value for '{option}'" in result.output and ("not a finite number" in result.output or "range" in result.output), result.output


def test_every_float_option_of_evaluate_is_held_to_finite_values() -> None:
    floats = [p for p in cli.commands["evaluate"].params if isinstance(p.type, click.FloatRange)]
    assert sorted(p.opts[0] for p in floats) == sorted(FLOAT_OPTIONS)
    assert all(type(p.type).__name__ == "FiniteFloat" for p in floats)


@pytest.mark.parametrize("value", ["nan", "NaN", "inf", "infinity", "1e400"])
@pytest.mark.parametrize("option", FLOAT_OPTIONS)
def test_a_non_finite_float_on_the_command_line_is_refused(tmp_path: Path, option: str, value: str) -> None:
    assert_refused(evaluate(tmp_path, "--agent", "llm", "--model", "m", option, value), option)


@pytest.mark.parametrize("suffix, text", [(".yaml", "{key}: .nan\n"), (".yaml", "{key}: .inf\n"), (".toml", "{key} = nan\n"),
                                          (".toml", "{key} = inf\n"), (".json", '{{"{key}": NaN}}\n')])
@pytest.mark.parametrize("option", ["--timeout", "--temperature", "--requests-per-minute", "--price-input", "--step-timeout"])
def test_a_non_finite_float_in_a_config_is_refused(tmp_path: Path, option: str, suffix: str, text: str) -> None:
    config = tmp_path / f"run{suffix}"
    config.write_text(f'agent = "llm"\n' if suffix == ".toml" else "" if suffix == ".json" else "agent: llm\n")
    config.write_text(config.read_text() + text.format(key=option.removeprefix("--").replace("-", "_")))
    assert_refused(evaluate(tmp_path, "--model", "m", "--config", str(config)), option)


def test_finite_values_still_parse(tmp_path: Path) -> None:
    result = evaluate(tmp_path, "--agent", "llm", "--model", "m", "--temperature", "0.5", "--timeout", "3", "--requests-per-minute", "1e3")
    assert "Invalid value" not in result.output
