"""Behaviours added after a fresh-eyes review: each test fails without its fix."""

from __future__ import annotations

import os
import stat
import subprocess
import sys
from pathlib import Path

import pytest

from app.runner import run_scenario
from dynamics.scenario import Scenario, derive, load_scenario

ROOT = Path(__file__).resolve().parent.parent


def cli(*args: str) -> subprocess.CompletedProcess[str]:
    """Run `python -m app ...` from the project root."""
    return subprocess.run(
        [sys.executable, "-m", "app", *args], cwd=ROOT, capture_output=True, text=True
    )


def test_no_advisory_at_v1_when_v1_is_never_reached() -> None:
    """A rejected takeoff never reaches V1: no advisory or stop margin 'at V1' is invented."""
    s = run_scenario(load_scenario(ROOT / "scenarios" / "rejected_takeoff_90t.toml")).summary
    assert s["x_v1_m"] is None
    assert s["advisory_at_v1"] is None
    assert s["stop_margin_at_v1_m"] is None


def test_failure_after_the_possible_call_is_not_scored() -> None:
    """The engine fails after X_TVV was called: the truth changed afterwards, not scored."""
    s = run_scenario(load_scenario(ROOT / "scenarios" / "engine_failure_v1_90t.toml")).summary
    t_fail = next(e["t_s"] for e in s["events"] if e["name"] == "engine_failure")
    assert s["x_tvv_m"] is not None and s["x_tvv_m"] < s["x_v1_m"]
    assert t_fail is not None
    assert not s["tvv_scored"] and s["tvv_error_m"] is None
    assert "engine failed after" in s["truth_note"]


def test_crosswind_does_not_count_as_airspeed() -> None:
    """The pitot reads along the body axis. In a 25 m/s crosswind VR comes 9 % earlier than
    in still air (the crab turns some wind onto the nose); reading the whole air-velocity
    magnitude made it 19 % earlier."""
    still = run_scenario(Scenario()).summary
    cross = run_scenario(
        derive(Scenario(), {"weather.wind_speed_mps": 25.0, "weather.wind_from_deg": 90.0})
    ).summary
    assert cross["x_vr_m"] == pytest.approx(still["x_vr_m"], rel=0.12)


def test_out_folder_refused_before_running_and_outputs_readable(tmp_path: Path) -> None:
    """--out naming a folder: exit 2 at once; a written file has ordinary permissions."""
    d = tmp_path / "d.csv"
    d.mkdir()
    p = cli("run", "b737_reference", "--out", str(d))
    assert p.returncode == 2 and "is a folder" in p.stderr
    f = tmp_path / "ok.csv"
    assert cli("run", "b737_reference", "--out", str(f)).returncode == 0
    umask = os.umask(0)
    os.umask(umask)
    assert stat.S_IMODE(f.stat().st_mode) == 0o666 & ~umask


def test_plot_path_refused_before_running(tmp_path: Path) -> None:
    """transients --plot to a missing folder or a non-HTML name: exit 2 with a message."""
    for bad in (tmp_path / "missing" / "f.html", tmp_path / "f.png"):
        p = cli("transients", "--plot", str(bad))
        assert p.returncode == 2 and "--plot" in p.stderr


def test_calibrate_refuses_meaningless_sets() -> None:
    """A hold-out of another procedure, or leave-one-out on one run: exit 2, not a fake score."""
    one = "scenarios/calibration/cal_085t_comfortable.toml"
    p = cli("calibrate", one, "--correction", "fixed", "--holdout", "table1_090t_energetic")
    assert p.returncode == 2 and "match no fitting" in p.stderr
    p = cli("calibrate", one, "--correction", "fixed")
    assert p.returncode == 2 and "at least 2" in p.stderr


def test_scenarios_in_subfolders_run_by_name() -> None:
    """`run cal_085t_comfortable` finds scenarios/calibration/; `list` shows the subfolders."""
    from app.cli import resolve_scenario_path

    assert (
        resolve_scenario_path("cal_085t_comfortable")
        == ROOT / "scenarios" / "calibration" / "cal_085t_comfortable.toml"
    )
    out = cli("list").stdout
    assert "calibration/:" in out and "energy_tuning/:" in out
