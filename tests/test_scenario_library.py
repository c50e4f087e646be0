"""The scenario library: scenarios found by name in the shipped folder and its subfolders."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

from app.inputs import resolve_scenario_path

ROOT = Path(__file__).resolve().parent.parent


def test_scenarios_in_subfolders_run_by_name() -> None:
    """`run cal_085t_comfortable` finds scenarios/calibration/; `list` shows the subfolders."""
    assert (
        resolve_scenario_path("cal_085t_comfortable")
        == ROOT / "scenarios" / "calibration" / "cal_085t_comfortable.toml"
    )
    out = subprocess.run(
        [sys.executable, "-m", "app", "list"], cwd=ROOT, capture_output=True, text=True
    ).stdout
    assert "calibration/:" in out and "energy_tuning/:" in out
