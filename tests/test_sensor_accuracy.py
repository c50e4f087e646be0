"""Issue 14's figures through the inertial unit on the held-out Table-1 cases (calm, sea level)
and the held-out engine failures, 100 units per case: each bound asserted; the measured values
are in the issue's note, and `python -m app sensor-accuracy` gives them for every calm case
(per case with --json)."""

from __future__ import annotations

from typing import Any

import pytest

from services.sensor_accuracy import sensor_accuracy

SEEDS = 100


@pytest.fixture(scope="module")
def table() -> dict[str, Any]:
    return sensor_accuracy(
        SEEDS,
        ("calm", "engine_failure"),
        ("hg9900", "ms9010", "ms9010_no_power_up", "ms9010_warming"),
        workers=2,
    )


def _row(table: dict[str, Any], key: str) -> dict[str, Any]:
    return next(r for r in table["rows"] if r["setup"] == key)


@pytest.mark.parametrize("key", ["hg9900", "ms9010", "ms9010_no_power_up", "ms9010_warming"])
def test_every_unit_makes_the_calls_the_ideal_one_makes(table: dict[str, Any], key: str) -> None:
    """No unit loses a call (its trials are all scored, none left out of the figures), and
    none says NO-GO before V1 in a takeoff that clears."""
    r = _row(table, key)
    assert r["missed_calls"] == 0 and r["scored"] == 5 * SEEDS
    assert r["false_nogo"] == 0


def test_navigation_grade_spread_is_within_3_m(table: dict[str, Any]) -> None:
    """HG9900: the call's standard deviation over 100 units at most 3 m in every case."""
    r = _row(table, "hg9900")
    for case, v in r["per_case"].items():
        assert v["std_m"] <= 3.0, (case, v)


@pytest.mark.parametrize("key", ["ms9010", "ms9010_warming"])
def test_calibrated_mems_unit_mean_within_3_m_spread_within_10_m(
    table: dict[str, Any], key: str
) -> None:
    """MS9010 + STIM-210 calibrated and compensated, and the same warming 10 degC/min from
    power-up (10 degC in the minute standing, about 16 by the call): |mean| <= 3 m and
    std <= 10 m over 100 units in every case."""
    r = _row(table, key)
    for case, v in r["per_case"].items():
        assert abs(v["mean_m"]) <= 3.0 and v["std_m"] <= 10.0, (case, v)


def test_power_up_compensation_pays(table: dict[str, Any]) -> None:
    """Without the power-up compensation the MS9010's spread is several times the compensated
    one (its 1-mg power-up zero and the mounting's tilt stay in n_x)."""
    with_c, without = _row(table, "ms9010"), _row(table, "ms9010_no_power_up")
    assert without["rms_m"] > 3.0 * with_c["rms_m"], (without["rms_m"], with_c["rms_m"])


def test_engine_failure_with_the_mems_unit_says_no_go_within_2_s(table: dict[str, Any]) -> None:
    """An engine failing at 150 km/h, through 100 MS9010 units per case: the advisory says
    NO-GO within 2 s of the failure in every trial."""
    r = _row(table, "ms9010")
    assert r["failure_trials"] == 6 * SEEDS
    assert r["no_nogo_after_failure"] == 0
    assert r["nogo_after_failure_s"]["max"] <= 2.0


def test_a_1_mg_bias_shifts_x_tvv_as_the_method_predicts(table: dict[str, Any]) -> None:
    """A constant 1 mg on n_x moves the call by what the method's own prediction gives for it
    (the change of D at the crossing over D's slope) within 10 % (the issue's bound; 70 t
    comfortable is at 9 %: its call 27 m into the roll, a metre of runway per sample), earlier;
    2.5-8 m per mg on these cases. The issue's 5-7 m per mg is the paper's rough L_obs / n_x,
    which on these cases is 5-21 % below the shift: not asserted."""
    rows = table["sensitivity"]
    assert len(rows) >= 5
    for s in rows:
        assert s["shift_m_per_mg"] < 0.0
        assert s["shift_m_per_mg"] == pytest.approx(s["predicted_m_per_mg"], rel=0.10), s
        assert 2.5 <= -s["shift_m_per_mg"] <= 8.0, s
