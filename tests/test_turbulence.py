"""The prediction in gusty air: the truth and the monitor reckoned in the mean air mass, the
floor's re-flight, no false NO-GO at a standstill, and the accuracy command end to end."""

from __future__ import annotations

import functools
import json
import math
import subprocess
import sys
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

from app.fit_commands import accuracy_lines
from dynamics.air_data import air_data_wind_mps
from dynamics.energy_height import energy_height_m, required_energy_m
from dynamics.pilot import takeoff_roll_start_s
from dynamics.preflight import new_takeoff, prepare_takeoff
from dynamics.scenario import Scenario
from dynamics.scenario_input import derive, load_scenario
from predictors.correction import Constants
from predictors.monitor import AirMotion, MeanWind, Monitor, MonitorConfig, predict_series
from predictors.nx_filter import TRACK_S, NxFilter
from services.results import ResultsDB
from services.stats_campaign import StatsOptions, run_stats_campaign, stats_summary
from services.takeoff_run import RunResult, event_times_s, run_scenario
from ui.stats_setup import check_setup

ROOT = Path(__file__).resolve().parent.parent
HELD = ROOT / "scenarios" / "heldout"


@functools.cache
def _gusty(case: str, seed: int) -> RunResult:
    sc = load_scenario(HELD / f"{case}.toml")
    return run_scenario(derive(sc, {"weather.turbulence_seed": seed}))


@pytest.mark.parametrize(
    "wind",
    [
        {},
        {"weather.wind_speed_mps": 10.0},
        {"weather.wind_speed_mps": 15.0, "weather.wind_from_deg": 90.0},
    ],
)
def test_the_mean_air_truth_is_the_true_airspeed_truth_in_steady_air(
    wind: dict[str, float],
) -> None:
    """Without gusts the speed relative to the mean air mass is the true airspeed: the two
    energy points agree (to 1 m; they agree to the millimetre)."""
    s = run_scenario(
        derive(load_scenario(ROOT / "scenarios" / "table1_105t_energetic.toml"), wind)
    ).summary
    assert s["x_energy_m"] is not None and s["x_energy_tas_m"] is not None
    assert abs(s["x_energy_m"] - s["x_energy_tas_m"]) <= 1.0
    assert s["tvv_error_m"] == pytest.approx(s["tvv_error_tas_m"], abs=1.0)


def test_air_data_give_the_steady_wind() -> None:
    """Ground velocity minus the air velocity from TAS, alpha, beta and attitude: a 10 m/s
    wind from 30 deg off the runway's right is -8.66 along and -5.0 across, on the roll and in
    the climb."""
    sc = derive(Scenario(), {"weather.wind_speed_mps": 10.0, "weather.wind_from_deg": 30.0})
    sim = new_takeoff(sc)
    seen = []
    while sim.advance(1):
        st = sim.state
        if st is not None and (30.0 < st.cas_mps < 31.5 or 40.0 < st.h_cg_m < 45.0):
            seen.append(air_data_wind_mps(st))
    assert len(seen) >= 2
    for along, across in seen:
        assert along == pytest.approx(-10.0 * math.cos(math.radians(30.0)), abs=1e-6)
        assert across == pytest.approx(-10.0 * math.sin(math.radians(30.0)), abs=1e-6)


def test_the_mean_wind_is_the_air_path_weighted_mean() -> None:
    """V dt weights; nothing below the valid airspeed; a constant wind is found exactly."""
    mw = MeanWind(valid_above_mps=15.0)
    assert mw.update(0.0, 10.0, -3.0, 1.0) is None  # too slow: not yet valid
    assert mw.update(1.0, 20.0, -2.0, 0.0) == pytest.approx((-2.0, 0.0))
    # 40 m/s for 1 s weighs twice 20 m/s for 1 s
    assert mw.update(2.0, 40.0, -5.0, 3.0) == pytest.approx(((-2.0 * 20 - 5.0 * 40) / 60, 2.0))


def test_the_floor_reflight_keeps_the_gusts_before_the_cut() -> None:
    """Cut at a coordinate, the re-flight is the same flight up to it and another after."""
    r = _gusty("light_105t_comfortable", 3)
    cut = r.summary["x_dp_true_m"]
    sc = derive(load_scenario(HELD / "light_105t_comfortable.toml"), {"weather.turbulence_seed": 3})
    c = run_scenario(derive(sc, {"weather.gust_until_m": cut}))
    a, b = r.series, c.series
    n = int(np.searchsorted(a["x_m"], cut))
    assert n > 100
    assert np.array_equal(a["tas_mps"][:n], b["tas_mps"][:n])
    m = min(len(a["t_s"]), len(b["t_s"]))
    assert not np.array_equal(a["tas_mps"][n + 30 : m], b["tas_mps"][n + 30 : m])
    # past the cut the air data read the mean wind alone (calm here)
    late = b["x_m"] > cut + 200.0
    assert np.max(np.abs(b["wind_along_mps"][late])) < 1e-6


def test_reckoning_in_the_mean_air_mass_cuts_the_spread() -> None:
    """Light turbulence, 24 seeds: reckoned in the mean air mass the error spreads at most 75 %
    as much as reckoned with the gusty true airspeed (these seeds: 15.4 against 23.2 m; the
    bound was 60 % while the climb-out was the fitted drop, which spread the true-airspeed
    reckoning more: about half then)."""
    mean_air, true_air = [], []
    for seed in range(1, 25):
        r = _gusty("light_090t_comfortable", seed)
        s = r.summary
        if s["tvv_error_m"] is None:
            continue
        mean_air.append(s["tvv_error_m"])
        cfg = replace(r.config, air_speed="true")
        nx = r.series["nx_measured"]
        p = predict_series(
            r.constants, r.series, nx, takeoff_roll_start_s(event_times_s(s["events"])), cfg
        )
        assert p.x_tvv_m is not None
        true_air.append(p.x_tvv_m - s["x_dp_true_m"])
    assert len(mean_air) >= 20
    assert np.std(mean_air) < 0.75 * np.std(true_air), (np.std(mean_air), np.std(true_air))


def test_no_nogo_at_a_standstill_in_gusts() -> None:
    """At brake release in gusts the air data read the wind; the advisory waits for a valid
    airspeed, so a takeoff that clears says no NO-GO (these seeds did at 0.2 m before)."""
    for seed in (1, 2, 4, 6, 7):
        s = _gusty("light_105t_energetic", seed).summary
        assert s["outcome"] == "cleared"
        assert s["first_nogo_x_m"] is None and not s["false_nogo"], (seed, s["first_nogo_x_m"])


def test_a_campaign_counts_false_nogo(tmp_path: Path) -> None:
    """The statistical test in gusts reports its false NO-GO count."""
    sc = derive(
        load_scenario(ROOT / "scenarios" / "table1_105t_comfortable.toml"),
        {"random.gust_mps": {"sigma": 1.0, "kind": "normal"}},
    )
    db = ResultsDB(tmp_path / "r.sqlite")
    camp = run_stats_campaign(sc, StatsOptions(trials=4), db, seed=2, workers=1)
    out = stats_summary(db, camp)
    assert out["false_nogo"] == 0 and out["stored"] == 4


def test_the_statistics_tab_takes_gusts() -> None:
    """The panel's gust sigma is checked against the scenario's bound, named by its label."""
    ok, probs = check_setup(10, 5, 10, "normal", "", 1, 1.5)
    assert probs == [] and ok is not None and ok.gust_mps == 1.5
    bad, probs = check_setup(10, 5, 10, "normal", "", 1, 40)
    assert bad is None and probs == ["Gusts σ: 40 (allowed: 0 to 15 m/s)"]


def test_the_accuracy_command_runs_end_to_end(tmp_path: Path) -> None:
    """Every condition of the held-out set, with the floor in turbulence; strict JSON."""
    plot = tmp_path / "acc.html"
    p = subprocess.run(
        [
            sys.executable,
            "-m",
            "app",
            "accuracy",
            "--seeds",
            "2",
            "--json",
            "--no-progress",
            "--plot",
            str(plot),
        ],
        cwd=ROOT,
        capture_output=True,
        text=True,
        timeout=600,
    )
    assert p.returncode == 0, p.stderr
    rows = {r["condition"]: r for r in json.loads(p.stdout)}
    assert list(rows) == ["calm", "hot_high", "winds", "light", "moderate", "engine_failure"]
    calm = rows["calm"]
    assert calm["scored"] == 5 and abs(calm["worst_m"]) <= 10.0  # Table 1's criterion
    for k in ("light", "moderate"):
        assert rows[k]["trials"] == 12 and rows[k]["floor_std_m"] is not None
        assert rows[k]["false_nogo"] == 0
    assert rows["engine_failure"]["deficit_call_after_failure_s"] is not None
    assert plot.stat().st_size > 10_000
    # the text table: a line per condition, per case in turbulence, the failure's call times
    text = accuracy_lines(list(rows.values()), 2, 2)
    for r in rows.values():
        assert sum(line.startswith(r["label"]) for line in text) == 1
    assert any(line.strip().startswith("light_105t_comfortable") for line in text)
    assert any("after the failure: energy call" in line for line in text)


def test_crosswind_energy_is_reckoned_along_the_track() -> None:
    """Rolling at 40 m/s along the runway in a steady 12 m/s crosswind: the energy is
    |V|^2/2g of the air velocity, gained at n_x per metre of air path, i.e. n_x |V| / V_track
    per metre of ground track; the monitor's raw S is that, exact to rounding."""
    c = Constants(60.0, 65.0, 70.0, 100.0, 1000.0, 3000.0, 340.3)
    n, vg, cross = 0.2, 40.0, 12.0
    t = np.arange(0.0, 2.0, 0.1)
    k = len(t)
    v_air = math.hypot(vg, cross)
    m = Monitor(c, MonitorConfig("raw", {}, 0.0, 0.5, "mean_air"))
    m.thrust_set(0.0)
    out = m.update_many(
        t,
        vg * t,
        np.zeros(k),
        np.full(k, v_air),
        np.full(k, vg),
        np.full(k, n),
        np.ones(k),
        np.zeros(k),
        air=AirMotion(np.zeros(k), np.zeros(k), np.zeros(k), np.full(k, cross)),
    )
    rate_per_track_m = n * v_air / vg
    s = (
        required_energy_m(c.h_obs_m, c.v2_tas_mps) - energy_height_m(0.0, v_air)
    ) / rate_per_track_m
    # the first sample has no mean wind yet (no air path flown): from the second on
    assert out["s_raw_m"][1:] == pytest.approx(np.full(k - 1, s), rel=1e-12)
    # reckoned with the true airspeed instead, the rate per track metre would be n_x
    assert abs(out["s_raw_m"][0] - s) > 0.2 * s * (1 - vg / v_air)


def test_nx_filter_follows_a_thrust_loss_at_once_on_the_ground_only() -> None:
    """The slow filter (1 s) is exact for piecewise-constant n_x; once a 0.1 g fall on the
    ground has put the fast companion (0.25 s) 0.02 g below it, it is the measured n_x itself
    for TRACK_S; then it filters slowly again. The same fall in the air and a gust-sized
    0.01 g fall on the ground leave it alone."""
    dt, tau, fast = 1.0 / 15.0, 1.0, 0.25
    t = np.arange(0, 16) * dt  # 1 s after the fall

    def run(drop_g: float, on_ground: bool, times: np.ndarray = t) -> float:
        f = NxFilter(tau)
        f.update(-dt, 0.3, on_ground)
        y = 0.3
        for ti in times:
            y = f.update(float(ti), 0.3 - drop_g, on_ground)
        return y

    t_end = float(t[-1]) + dt
    slow = lambda d: 0.3 - d * (1 - math.exp(-t_end / tau))  # noqa: E731
    quick = lambda d, te=t_end: 0.3 - d * (1 - math.exp(-te / fast))  # noqa: E731
    assert run(0.1, on_ground=False) == pytest.approx(slow(0.1), abs=1e-12)
    assert run(0.01, on_ground=True) == pytest.approx(slow(0.01), abs=1e-12)
    # on the ground it is the measured n_x, well below its slow value and below the companion
    y = run(0.1, on_ground=True)
    assert y == pytest.approx(0.2, abs=1e-12)
    assert y < quick(0.1) and y < slow(0.1) - 0.03
    # TRACK_S after the trigger it runs slowly again, from where the fast one had brought it
    later = np.arange(0, int((TRACK_S + 1.0) / dt)) * dt
    y_end = run(0.1, on_ground=True, times=later)
    assert y_end == pytest.approx(0.2, abs=1e-6)  # settled at the new level either way
    f = NxFilter(tau)
    f.update(-dt, 0.3, True)
    for ti in later:
        f.update(float(ti), 0.2, True)
    step_t = float(later[-1]) + dt
    y_step = f.update(step_t, 0.3, True)  # a rise after the tracking ends: the slow filter
    assert y_step == pytest.approx(0.2 + 0.1 * (1 - math.exp(-dt / tau)), abs=1e-6)
    # a restart (takeoff thrust set) during the tracking ends it: slow from the next value
    g = NxFilter(tau)
    g.update(-dt, 0.3, True)
    for ti in t:
        g.update(float(ti), 0.2, True)
    g.restart()
    g.update(t_end, 0.2, False)
    assert g.update(t_end + dt, 0.3, False) == pytest.approx(
        0.2 + 0.1 * (1 - math.exp(-dt / tau)), abs=1e-12
    )


def test_the_data_card_is_computed_for_the_mean_wind_without_gusts() -> None:
    """The crew's card is for the reported conditions: a gusty scenario's card is the calm
    one's (and so every trial of a gust campaign shares it)."""
    sc = load_scenario(ROOT / "scenarios" / "table1_105t_comfortable.toml")
    gusty = derive(sc, {"weather.gust_mps": 2.0, "weather.turbulence_seed": 5, "sim.seed": 9})
    calm, card = prepare_takeoff(sc).card, prepare_takeoff(gusty).card
    assert calm is not None and card == calm


def test_an_unset_optional_field_leaves_the_scenario_hash() -> None:
    """Stored campaigns are found by a hash of the scenario; fields left unset (None, as
    weather.gust_until_m) are not in it, so adding such a field keeps every hash. The value
    is this file's hash since the inertial unit's settings; a change here must be deliberate
    (README says when campaign ids changed)."""
    sc = load_scenario(ROOT / "scenarios" / "table1_105t_comfortable.toml")
    assert sc.weather.gust_until_m is None
    assert sc.content_hash() == "778a379b418764ef"
    assert derive(sc, {"weather.gust_until_m": 500.0}).content_hash() != sc.content_hash()
