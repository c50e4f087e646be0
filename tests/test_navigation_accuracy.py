"""The measured mode's held-out figures (issue: air data, satellite position and an estimator),
each bound asserted: the MS9010 unit, the calibrated air-data computer and the satellite
receiver at 2 m, 5 Hz and 0.2 s latency, fused by the estimator, nothing else fed to the
monitor. Fewer seeds than `python -m app navigation-accuracy` where the note says so (the
light-turbulence flights and the other rates); the command's full figures are in the note.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import pytest

from dynamics.scenario_input import derive, load_scenario
from services.navigation_accuracy import MEASURED, navigation_accuracy, rate_changes
from services.results import ResultsDB
from services.stats_campaign import StatsOptions, run_stats_campaign, stats_summary

ROOT = Path(__file__).resolve().parents[1]
SEEDS = 100  # sets of sensors per case, the count
LIGHT_FLIGHTS = 40  # per light-turbulence case (the command flies 100)
RATE_SEEDS = 30  # per case at 10 and 120 Hz (the command judges 100)


@pytest.fixture(scope="module")
def figures() -> dict[str, Any]:
    out = navigation_accuracy(SEEDS, LIGHT_FLIGHTS, ("wind", "light", "dropout"), workers=2)
    calm = navigation_accuracy(SEEDS, 2, ("calm",), workers=2)["calm"]
    out["table1"] = {k: v for k, v in calm["per_case"].items() if k.startswith("table1_")}
    out["calm_all"] = calm
    out["rates"] = navigation_accuracy(RATE_SEEDS, 2, ("rates",), workers=2)["rates"]
    return out


def test_the_satellite_position_at_the_call(figures: dict[str, Any]) -> None:
    """Satellite position with 2 m noise at 5 Hz and 0.2 s latency, calm: the X error at the
    takeoff-possible call, sigma <= 1 m and max <= 3 m over 100 seeds, each Table-1 case."""
    for name, c in figures["table1"].items():
        x = c["x_error_at_call_m"]
        assert x["n"] >= 90, name
        assert x["std"] <= 1.0, name
        assert abs(x["worst"]) <= 3.0, name


def test_the_mean_wind_from_any_direction_by_v1(figures: dict[str, Any]) -> None:
    """10 m/s from every 45 degrees, not given to the estimator: within 1 m/s by V1."""
    w = figures["wind"]
    assert w["trials"] >= 8 * 6 * 10
    assert w["largest_error_mps"] <= 1.0
    assert set(w["by_direction"]) == {f"{d}" for d in range(0, 360, 45)}


def test_all_sensors_measured_calm(figures: dict[str, Any]) -> None:
    """All sensors measured, calm (Table 1 at sea level), 100 seeds per case: |mean| <= 3 m and
    sigma <= 10 m per scored case; no missed call, no false NO-GO."""
    scored = {k: v for k, v in figures["table1"].items() if v["error_m"]["n"] > 1}
    assert len(scored) == 5  # one Table-1 case is possible from the start
    for name, c in scored.items():
        assert c["error_m"]["n"] == SEEDS, name
        assert abs(c["error_m"]["mean"]) <= 3.0, name
        assert c["error_m"]["std"] <= 10.0, name
        assert c["missed"] == 0 and c["false_nogo"] == 0, name


def test_no_false_no_go_without_gusts(figures: dict[str, Any]) -> None:
    """Hot and high and in wind (no bound on the error there: the note gives it), the measured
    monitor says NO-GO in no takeoff that cleared and misses no call."""
    c = figures["calm_all"]
    assert c["cases"] == 36
    assert c["false_nogo"] == 0 and c["missed"] == 0


def test_light_turbulence_against_the_ideal_sensors(figures: dict[str, Any]) -> None:
    """The same flights in light turbulence: the call's sigma through the sensors within 1.2
    times the ideal sensors' (the envelope's light condition), and no false NO-GO."""
    lt = figures["light"]
    assert lt["all"]["n"] >= 5 * LIGHT_FLIGHTS * 0.9
    assert lt["all"]["ratio"] <= 1.2
    assert lt["false_nogo_measured"] == 0


def test_a_satellite_dropout_moves_nothing_far(figures: dict[str, Any]) -> None:
    """Five seconds without fixes about the call (ending at it, spanning it, before it): the
    X_TVV marker does not jump over 5 m when the fixes return (the issue's bound), and the
    position says it is coasting for most of the gap. The call itself, judged on the coasting
    estimates, moves against the same seed's run without a dropout: up to 6.7 m measured when
    the gap ends at the call (the note), held here within 10 m."""
    for place, d in figures["dropout"].items():
        assert d["trials"] >= 20, place
        assert d["largest_marker_jump_m"] is not None and d["largest_marker_jump_m"] <= 5.0, place
        assert d["largest_shift_m"] <= 10.0, place
        assert d["no_call"] == 0, place
        assert 4.0 <= d["least_coasting_s"] <= 5.0, place


@pytest.mark.parametrize("rate", ["10_hz", "120_hz"])
def test_the_figures_hold_at_other_rates(figures: dict[str, Any], rate: str) -> None:
    """The estimator (and the recording it runs on) at 10 and at 120 Hz: the calm figures and
    the X error at the call hold (30 seeds per case)."""
    c = figures["rates"][rate]
    assert c["scored_cases"] == 5
    assert c["worst_case_abs_mean_m"] <= 3.0
    assert c["worst_case_std_m"] <= 10.0
    assert c["worst_x_std_m"] <= 1.0 and c["worst_x_abs_m"] <= 3.0
    assert c["missed"] == 0 and c["false_nogo"] == 0


def test_a_rate_that_does_not_divide_the_model_s_is_refused() -> None:
    """7 Hz does not divide 120 Hz: refused with what is allowed."""
    assert rate_changes(40.0) == {"sim.control_every": 3, "sim.record_every": 3}
    with pytest.raises(ValueError, match="divides 120"):
        rate_changes(7.0)


def test_the_statistical_test_through_all_sensors(tmp_path: Path) -> None:
    """The paper's 1000-trial statistical test, all sensors measured, light turbulence (each
    trial its own mass, CG, sensors and gusts): its moments are reported and no trial says
    NO-GO before V1 in a takeoff that cleared."""
    nominal = derive(
        load_scenario(ROOT / "scenarios" / "table1_090t_comfortable.toml"),
        {**MEASURED, "random.gust_mps": {"sigma": 1.0}},
    )
    db = ResultsDB(tmp_path / "stats.sqlite")
    camp = run_stats_campaign(nominal, StatsOptions(trials=1000), db, seed=15, workers=2)
    s = stats_summary(db, camp, boot=200)
    assert s["stored"] == 1000 and s["failed"] == 0
    assert s["scored"] >= 900
    for k in ("mean", "std", "skewness", "kurtosis"):
        assert s[k] is not None
    assert s["false_nogo"] == 0
