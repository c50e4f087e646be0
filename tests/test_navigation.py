"""The monitor through what the aircraft measures (dynamics/navigation.py and the sensors it
fuses): the air data's formulas and errors, the filter channel and the wind fit on cases whose
answer is known in closed form, ideal mode bit for bit as before, measured mode the same in
any slicing, live and batch."""

from __future__ import annotations

import itertools
import math
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from dynamics.atmosphere import A0_MPS, GAMMA_AIR, P0_PA, R_AIR_JKGK, T0_K
from dynamics.inertial import InertialUnit, measure_series
from dynamics.navigation import ESTIMATED_COLUMNS, Estimated, Navigation, estimate_series
from dynamics.scenario_input import ScenarioError, derive, load_scenario
from sensors import pitot_static as ps
from sensors.air_wind import AirWind
from sensors.kalman_channel import POSITION, VELOCITY, Channel, Epoch
from sensors.pitot_static import ADC, PitotStatic
from services.session import LiveRun
from services.takeoff_run import assess, prepare, rejudge, run_scenario

ROOT = Path(__file__).resolve().parents[1]
T1 = ROOT / "scenarios" / "table1_090t_comfortable.toml"
MEASURED = {"prediction.navigation.mode": "measured", "prediction.sensor": "ms9010"}

# --- the air data ---------------------------------------------------------------------------


def test_the_air_data_s_gas_constants_are_the_atmosphere_s() -> None:
    """The sensors' layer keeps its own copy of the gas constants: the same numbers."""
    assert (ps.R_AIR_JKGK, ps.GAMMA_AIR, ps.P0_PA) == (R_AIR_JKGK, GAMMA_AIR, P0_PA)
    assert math.isclose(ps.A0_MPS, A0_MPS, rel_tol=1e-12)


def test_pitot_formulas_invert_and_cas_is_tas_at_sea_level() -> None:
    """Impact pressure from TAS and back is the identity; at the ISA's sea level CAS is TAS;
    at low Mach the impact pressure tends to the dynamic pressure 0.5 rho V^2."""
    v = np.array([1.0, 20.0, 60.0, 90.0])
    p, t = 84_000.0, 300.0
    qc = ps.impact_pressure_pa(v, p, t)
    assert np.allclose(ps.tas_from_impact_mps(qc, p, t), v, rtol=0, atol=1e-9)
    sl = ps.impact_pressure_pa(v, P0_PA, T0_K)
    assert np.allclose(ps.cas_from_impact_mps(sl), v, rtol=0, atol=1e-9)
    rho = p / (R_AIR_JKGK * t)
    assert qc[0] == pytest.approx(0.5 * rho * 1.0, rel=1e-4)


def test_constant_pressure_and_temperature_errors_scale_the_airspeed_exactly() -> None:
    """The article's constant relative errors, no noise, offset or lag: the measured TAS is the
    TAS of the erroneous pressures and temperature, in closed form."""
    g = ps.AirDataFigures("t", "test", 0.04, 0.02, 0.01, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0)
    unit = PitotStatic(g, 3, 1 / 15)
    e = unit.errors
    v = np.linspace(20.0, 80.0, 50)
    p, t = 95_000.0, 290.0
    out = unit.measure(v, np.zeros(50), np.zeros(50), np.full(50, p), np.full(50, t))
    qc = ps.impact_pressure_pa(v, p, t) * (1 + e.dq_rel)
    want = ps.tas_from_impact_mps(qc, p * (1 + e.dp_rel), t * (1 + e.dt_rel))
    assert np.allclose(out.tas_mps, want, rtol=0, atol=1e-12)
    # at low Mach the scale is sqrt((1 + dq)(1 + dT)/(1 + dp)) to about M^2
    k = math.sqrt((1 + e.dq_rel) * (1 + e.dt_rel) / (1 + e.dp_rel))
    assert out.tas_mps[0] / v[0] == pytest.approx(k, rel=2e-4)


def test_the_pitot_lag_is_first_order() -> None:
    """A step of airspeed through the unit's lag reads 1 - exp(-1) of the step's impact
    pressure one lag time later (sampled at 1/120 s)."""
    g = ps.AirDataFigures("t", "test", 0, 0, 0, 0, 0, 0.2, 0.0, 0, 0)
    dt = 1 / 120
    unit = PitotStatic(g, 0, dt)
    n = 241
    v = np.where(np.arange(n) > 0, 50.0, 0.0)
    p, t = np.full(n, P0_PA), np.full(n, T0_K)
    out = unit.measure(v, np.zeros(n), np.zeros(n), p, t)
    qc_step = ps.impact_pressure_pa(np.array([50.0]), P0_PA, T0_K)[0]
    read = ps.impact_pressure_pa(out.tas_mps[24:25], P0_PA, T0_K)[0]  # 0.2 s after the step
    assert read / qc_step == pytest.approx(1 - math.exp(-1), abs=0.01)


def test_the_same_unit_in_any_slicing() -> None:
    """Noise, lag and errors of a unit give the same outputs slice by slice as at once."""
    v = np.linspace(0.0, 80.0, 300)
    z = np.zeros(300)
    p, t = np.full(300, 101_000.0), np.full(300, 288.0)
    whole = PitotStatic(ADC, 5, 1 / 15).measure(v, z, z, p, t)
    unit = PitotStatic(ADC, 5, 1 / 15)
    parts = [
        unit.measure(v[a:b], z[a:b], z[a:b], p[a:b], t[a:b])
        for a, b in ((0, 7), (7, 150), (150, 300))
    ]
    assert np.allclose(
        np.concatenate([x.tas_mps for x in parts]), whole.tas_mps, rtol=0, atol=1e-12
    )


# --- the wind fit ---------------------------------------------------------------------------


def _roll(n: int = 600, dt: float = 1 / 15) -> tuple[np.ndarray, float]:
    """A takeoff roll's ground speed: 0 to about 70 m/s at 1.8 m/s^2."""
    return np.minimum(1.8 * dt * np.arange(n), 70.0), dt


def test_a_constant_wind_and_scale_error_are_identified() -> None:
    """Air data a* = k (v_g - w) exactly, k = 1.004 and a 7 m/s headwind: the fit finds both
    (no a-priori wind). Its prior on k is 1 within 0.15 %, and the transducer zero's shape
    (1 / V) shares part of k's: 97 % of the 0.4 % scale error is identified, the wind to
    0.02 m/s."""
    g, dt = _roll()
    w_along, w_across, k = -7.0, 3.0, 1.004
    a = k * (g - w_along)
    ac = k * (0.0 - w_across) * np.ones_like(g)
    fit = AirWind(dt, 0.0, 0.0015, 1.0)
    out = fit.update(g, np.zeros_like(g), a, ac, np.hypot(a, ac))
    assert out.scale[-1] == pytest.approx(k, abs=1.5e-4)
    assert out.mean_along_mps[-1] == pytest.approx(w_along, abs=0.02)
    assert out.mean_across_mps[-1] == pytest.approx(w_across, abs=0.02)
    pinned = AirWind(dt, 0.0, 1.0, 1e-3).update(g, np.zeros_like(g), a, ac, np.hypot(a, ac))
    assert pinned.scale[-1] == pytest.approx(k, abs=1e-6)  # no prior on k, no zero: exact
    assert np.isnan(out.mean_along_mps[0])  # no wind before the air data are valid


def test_a_constant_airspeed_bias_reads_as_wind() -> None:
    """A constant bias c on the measured airspeed (no scale error) is, to the fit, a wind of -c
    (what the air data alone cannot tell apart): the wind less c, the scale 1."""
    g, dt = _roll()
    c = 0.8
    a = g + 5.0 + c  # a 5 m/s headwind (w = -5) and the bias
    fit = AirWind(dt, 0.0, 0.0015, 1e-3)
    out = fit.update(g, np.zeros_like(g), a, np.zeros_like(g), a)
    assert out.scale[-1] == pytest.approx(1.0, abs=1e-5)
    assert out.mean_along_mps[-1] == pytest.approx(-5.0 - c, abs=2e-3)


def test_the_wind_fit_in_any_slicing() -> None:
    """The running sums give the same estimate slice by slice as at once."""
    g, dt = _roll(400)
    rng = np.random.default_rng(1)
    a = 1.002 * (g + 4.0) + 0.05 * rng.standard_normal(len(g))
    zeros = np.zeros_like(g)
    whole = AirWind(dt, 0.1, 0.003, 2.0).update(g, zeros, a, zeros, a)
    fit = AirWind(dt, 0.1, 0.003, 2.0)
    cuts = (0, 3, 200, 201, 400)
    parts = [
        fit.update(g[x:y], zeros[x:y], a[x:y], zeros[x:y], a[x:y])
        for x, y in itertools.pairwise(cuts)
    ]
    got = np.concatenate([p.mean_along_mps for p in parts])
    ok = np.isfinite(whole.mean_along_mps)
    assert np.allclose(got[ok], whole.mean_along_mps[ok], rtol=0, atol=1e-9)


# --- the filter channel ---------------------------------------------------------------------


def _fixes(t: np.ndarray, x: np.ndarray, v: np.ndarray, every: int, delay: int) -> list[Epoch]:
    return [
        Epoch(i, i + delay, ((POSITION, (float(x[i]),), 1e-4), (VELOCITY, (float(v[i]),), 1e-6)))
        for i in range(0, len(t), every)
    ]


def test_constant_acceleration_is_followed_exactly_with_delayed_fixes() -> None:
    """Exact accelerometer and exact fixes delivered 0.2 s late: the position and velocity are
    the closed form x0 + a t^2 / 2, a t, to rounding (the delayed fixes change nothing)."""
    dt, a0, x0 = 1 / 15, 1.7, 12.0
    t = dt * np.arange(400)
    x, v = x0 + 0.5 * a0 * t * t, a0 * t
    ch = Channel(((x0, 0.0, 0.0),), (1e-4, 1e-4, 1e-6), 1e-3, 1e-8)
    pos, vel, bias, _ = ch.run(t, np.full(len(t), a0), _fixes(t, x, v, 3, 3))
    assert np.max(np.abs(pos[:, 0] - x)) < 1e-9
    assert np.max(np.abs(vel[:, 0] - v)) < 1e-9
    assert np.max(np.abs(bias)) < 1e-9


def test_an_accelerometer_bias_is_estimated_and_a_dropout_coasts_on_it() -> None:
    """A constant accelerometer bias b with exact fixes: the filter's bias converges to b. The
    fixes then stop for 5 s while the bias steps by d: the position coasts on the
    accelerometer, off by the closed form d (t - t_step)^2 / 2; the fixes' return pulls it
    back."""
    dt, a0, b, d = 1 / 15, 1.5, 0.02, 0.04
    t = dt * np.arange(900)
    x, v = 0.5 * a0 * t * t, a0 * t
    gap = (t >= 40.0) & (t < 45.0)
    fixes = [f for f in _fixes(t, x, v, 3, 3) if not gap[f.valid_index]]
    ch = Channel(((0.0, 0.0, 0.0),), (1e-4, 1e-4, 1e-4), 1e-6, 1e-10)
    measured = a0 + b + np.where(t >= 40.0 - 1e-9, d, 0.0)
    pos2, _, bias2, _ = ch.run(t, measured, fixes)
    pos, bias = pos2[:, 0], bias2[:, 0]
    before = int(np.flatnonzero(t < 40.0)[-1])
    assert bias[before] == pytest.approx(b, abs=1e-4)
    j = int(np.flatnonzero(t < 45.0)[-1])  # the gap's last sample: 5 s of coasting
    want = 0.5 * d * (t[j] - 40.0) ** 2
    assert pos[j] - x[j] == pytest.approx(want, abs=0.02)
    assert abs(pos[-1] - x[-1]) < 0.05


def test_the_channel_in_any_slicing() -> None:
    """Slices of any length give the same estimates as the whole run at once."""
    dt = 1 / 15
    t = dt * np.arange(300)
    rng = np.random.default_rng(2)
    acc = 1.0 + 0.1 * rng.standard_normal(300)
    x = np.cumsum(np.cumsum(acc) * dt) * dt
    fixes = _fixes(t, x + rng.standard_normal(300), np.cumsum(acc) * dt, 3, 3)
    whole = Channel(((0.0, 0.0, 0.0),), (1.0, 0.01, 1e-4), 1e-3, 1e-8).run(t, acc, fixes)[0]
    ch = Channel(((0.0, 0.0, 0.0),), (1.0, 0.01, 1e-4), 1e-3, 1e-8)
    out = []
    for a, b in ((0, 1), (1, 50), (50, 52), (52, 300)):
        ep = [f for f in fixes if a <= f.valid_index < b]
        out.append(ch.run(t[a:b], acc[a:b], ep)[0])
    assert np.allclose(np.concatenate(out), whole, rtol=0, atol=1e-9)


# --- on a run -------------------------------------------------------------------------------

GOLDEN: list[tuple[str, dict[str, Any], dict[str, Any]]] = [
    # ideal mode as it was before the estimator existed (the summary of the commit before it)
    (
        "table1_090t_comfortable.toml",
        {},
        {
            "x_tvv_m": 635.151,
            "tvv_error_m": -0.166,
            "runway_reserve_m": 2364.835,
            "d_v1_error_rms_m": 0.571,
            "x_dp_error_rms_m": 0.518,
            "first_nogo_x_m": None,
        },
    ),
    (
        "heldout/light_090t_comfortable.toml",
        {"weather.turbulence_seed": 3},
        {
            "x_tvv_m": 632.403,
            "tvv_error_m": -15.792,
            "runway_reserve_m": 2367.598,
            "d_v1_error_rms_m": 40.488,
            "x_dp_error_rms_m": 31.645,
            "first_nogo_x_m": None,
        },
    ),
    (
        "heldout/engfail_105t_comfortable.toml",
        {},
        {
            "x_tvv_m": None,
            "d_v1_error_rms_m": 385.349,
            "first_nogo_x_m": 435.341,
            "advisory_at_v1": "NO-GO (acceleration below the card)",
        },
    ),
    (
        "heldout/cross15_090t_energetic.toml",
        {"prediction.sensor": "ms9010", "sim.seed": 7},
        {
            "x_tvv_m": 114.841,
            "tvv_error_m": 0.666,
            "runway_reserve_m": 2885.197,
            "d_v1_error_rms_m": 11.116,
            "x_dp_error_rms_m": 12.887,
        },
    ),
]


@pytest.mark.parametrize(("name", "changes", "want"), GOLDEN)
def test_ideal_mode_is_as_before_bit_for_bit(
    name: str, changes: dict[str, Any], want: dict[str, Any]
) -> None:
    """Ideal mode (the default) gives the summary the stand gave before the estimator, to the
    millimetre it is rounded to, and carries no estimate; the navigation's other settings do
    not matter in ideal mode."""
    sc = derive(load_scenario(ROOT / "scenarios" / name), changes)
    r = run_scenario(sc)
    for k, v in want.items():
        assert r.summary[k] == v, k
    assert not set(ESTIMATED_COLUMNS) & set(r.series)
    other = derive(
        sc,
        {
            "prediction.navigation.air_data": "article",
            "prediction.navigation.satellite_noise_m": 9.0,
        },
    )
    assert run_scenario(other).summary["x_tvv_m"] == r.summary["x_tvv_m"]


@pytest.fixture(scope="module")
def measured_run() -> tuple:
    sim = prepare(derive(load_scenario(T1), MEASURED))
    sim.run()
    return sim.sc, assess(sim)


def test_a_measured_run_is_the_flight_judged_through_its_sensors(measured_run: tuple) -> None:
    """The sensors do not act on the flight: a run flown in measured mode is the ideal run
    judged again through the same seed's unit and estimator, to the last digit."""
    sc, r = measured_run
    ideal = run_scenario(load_scenario(T1))
    assert np.array_equal(ideal.series["x_m"], r.series["x_m"])
    m = measure_series(sc, ideal.series)
    e = estimate_series(sc, ideal.series, m)
    pred = rejudge(ideal, r.config, m, e)
    assert pred.x_tvv_m == pytest.approx(r.prediction.x_tvv_m, abs=0, rel=0)
    for k in ESTIMATED_COLUMNS:
        assert np.array_equal(r.series[k], e.columns()[k], equal_nan=True), k


def test_measured_mode_reads_the_estimates_not_the_truth(measured_run: tuple) -> None:
    """The monitor's position is the estimate (close to the truth, not equal to it), and the
    estimates are sane: X within 3 m, ground speed within 0.3 m/s on the roll, the mean wind
    (calm) within 0.5 m/s once valid."""
    _, r = measured_run
    s = r.series
    x_mon = r.prediction.samples.x_m
    assert np.array_equal(x_mon, s["x_est_m"])
    assert not np.array_equal(x_mon, s["x_m"])
    roll = (s["wow_main"] > 0.5) & (s["t_s"] > 1.0)
    assert np.max(np.abs(s["x_est_m"] - s["x_m"])) < 3.0
    assert np.max(np.abs(s["gs_est_mps"] - s["gs_mps"])[roll]) < 0.3
    w = np.hypot(s["mean_wind_along_est_mps"], s["mean_wind_across_est_mps"])
    assert np.nanmax(w[s["tas_mps"] > 20.0]) < 0.5
    assert r.summary["x_error_at_tvv_m"] is not None and abs(r.summary["x_error_at_tvv_m"]) < 1.0


def test_the_estimator_in_any_slicing(measured_run: tuple) -> None:
    """Slices of any length give the estimates of the whole recording at once, to rounding."""
    sc, r = measured_run
    ser = r.series
    m = measure_series(sc, ser)
    whole = estimate_series(sc, ser, m)
    nav = Navigation(sc)
    unit = InertialUnit(sc)
    cuts = [0, 1, 2, 60, 61, 500, len(ser["t_s"])]
    parts = []
    for a, b in itertools.pairwise(cuts):
        cols = {k: np.asarray(v)[a:b] for k, v in ser.items() if np.ndim(v) == 1}
        parts.append(nav.estimate(cols, unit.measure(cols)))
    got = Estimated.concat(parts).columns()
    for k, v in whole.columns().items():
        assert np.allclose(got[k], v, rtol=0, atol=1e-7, equal_nan=True), k


def test_the_live_session_streams_what_the_batch_estimates() -> None:
    """The live run in measured mode feeds the estimator slice by slice; its official summary
    is the batch run's."""
    sc = derive(load_scenario(T1), MEASURED)
    live = LiveRun(sc)
    while live.advance(15):
        pass
    assert live.result is not None
    batch = run_scenario(sc)
    for k in ("x_tvv_m", "tvv_error_m", "x_error_at_tvv_m", "mean_wind_error_at_v1_mps"):
        assert live.result.summary[k] == pytest.approx(batch.summary[k], abs=1e-3), k
    assert not any(f.coasting for f in live.frames)


def test_a_dropout_is_said_while_the_position_coasts() -> None:
    """Five seconds without fixes during the roll: the frames say the position coasts for about
    that long (from 1.5 fix periods after the last fix), and not outside it."""
    sc = derive(
        load_scenario(T1),
        {
            **MEASURED,
            "prediction.navigation.dropout_start_s": 12.0,
            "prediction.navigation.dropout_s": 5.0,
        },
    )
    live = LiveRun(sc)
    while live.advance(15):
        pass
    said = [f.t_s for f in live.frames if f.coasting]
    assert said and 12.0 < min(said) < 13.0 and 17.0 < max(said) < 17.6
    assert live.result is not None and 4.3 < live.result.summary["coasting_s"] < 5.0


@pytest.mark.parametrize(
    ("changes", "field"),
    [
        ({"prediction.navigation.mode": "estimated"}, "prediction.navigation.mode"),
        (
            {"prediction.navigation.satellite_rate_hz": 50},
            "prediction.navigation.satellite_rate_hz",
        ),
        ({"prediction.navigation.dropout_s": 5.0}, "dropout_s"),
        ({"prediction.navigation.air_data": "pitot"}, "prediction.navigation.air_data"),
    ],
)
def test_bad_navigation_settings_are_refused_by_field(changes: dict[str, Any], field: str) -> None:
    """A bad navigation value names its field and what is allowed."""
    with pytest.raises(ScenarioError) as err:
        derive(load_scenario(T1), changes)
    assert field in str(err.value)


def test_two_axes_sharing_a_covariance_are_two_channels() -> None:
    """Along and across share the fixes' variances and epochs: one channel of two axes gives
    each axis's estimate of a channel of its own, to rounding."""
    dt = 1 / 15
    t = dt * np.arange(200)
    rng = np.random.default_rng(3)
    acc = rng.standard_normal((200, 2)) * 0.2 + np.array([1.2, 0.0])
    z = rng.standard_normal((200, 2))
    fixes = [
        Epoch(i, i + 3, ((POSITION, tuple(z[i]), 4.0), (VELOCITY, tuple(0.1 * z[i]), 0.01)))
        for i in range(0, 200, 3)
    ]
    both = Channel(((0.0, 0.0, 0.0), (5.0, 0.0, 0.0)), (1.0, 0.01, 1e-4), 1e-3, 1e-8)
    pos2 = both.run(t, acc, fixes)[0]
    for axis, x0 in ((0, 0.0), (1, 5.0)):
        one = Channel(((x0, 0.0, 0.0),), (1.0, 0.01, 1e-4), 1e-3, 1e-8)
        solo = [
            Epoch(
                f.valid_index,
                f.arrival_index,
                tuple((r, (v[axis],), q) for r, v, q in f.measurements),
            )
            for f in fixes
        ]
        pos1 = one.run(t, acc[:, axis], solo)[0][:, 0]
        assert np.allclose(pos2[:, axis], pos1, rtol=0, atol=1e-9)
