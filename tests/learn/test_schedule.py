"""BC's stopping rule, and that config.json records every setting BC and DAgger train with."""

from __future__ import annotations

import json
from pathlib import Path

from langbench.learn.schedule import Hyperparameters


def test_without_epochs_bc_stops_at_the_sample_budget_or_when_the_held_out_loss_has_stalled_long_enough() -> None:
    rule = Hyperparameters(max_samples=1_000, patience=3, patience_samples=300)
    assert not rule.finished(epochs=5, samples=500, stale=2, since_best=400)  # not stale for 3 epochs yet
    assert not rule.finished(epochs=5, samples=500, stale=3, since_best=200)  # 3 epochs, but a small data set's few samples
    assert rule.finished(epochs=5, samples=500, stale=3, since_best=300)
    assert rule.finished(epochs=5, samples=1_000, stale=0, since_best=0)  # the budget
    fixed = Hyperparameters(epochs=2)
    assert not fixed.finished(epochs=1, samples=10**9, stale=9, since_best=10**9) and fixed.finished(epochs=2, samples=0, stale=0, since_best=0)


def test_config_json_records_the_training_settings_and_a_budget_is_not_part_of_the_identity(bc_run: Path) -> None:
    recorded = json.loads((bc_run / "config.json").read_text())["training"]
    assert recorded == {**Hyperparameters().to_json(), "epochs": 40}
    assert "epochs" not in Hyperparameters(epochs=3).identity() and Hyperparameters(epochs=3).identity() == Hyperparameters().identity()
