"""The takeoff monitor: analytic cases exact to rounding, degenerate cases, and its behaviour
on full JSBSim takeoffs (Table 1, far obstacle, engine failure, wrong takeoff data)."""

from __future__ import annotations

import functools
import math
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from dynamics.pilot import takeoff_roll_start_s
from dynamics.scenario import Scenario
from dynamics.scenario_input import derive, load_scenario
from dynamics.units import G0_MPS2
from predictors.advisory import GO_ENERGY_SHORT, NO_GO, NO_GO_DEFICIT, past_v1
from predictors.correction import Constants, Samples, corrected_distances
from predictors.energy import (
    air_path_to_energy_m,
    decision_point_m,
    distance_to_decision_point_m,
    ground_path_to_energy_m,
    kinematic_ground_distance_m,
    runway_reserve_m,
)
from predictors.monitor import AirMotion, Monitor, MonitorConfig, predict_series
from predictors.truth import energy_point_m
from services.defaults import load_defaults, write_energy_defaults
from services.table1 import table1
from services.takeoff_run import RunResult, event_times_s, run_scenario

ROOT = Path(__file__).resolve().parent.parent
C = Constants(
    v1_tas_mps=60.0,
    vr_tas_mps=65.0,
    v2_tas_mps=70.0,
    h_obs_m=100.0,
    l_obs_m=1000.0,
    runway_length_m=3000.0,
    sound_speed_mps=340.3,
)


def synthetic(n: float, w: float, dt: float = 0.1) -> dict[str, np.ndarray]:
    """Accelerate on the ground at constant n_x to V2, then climb at V2 with dE/ds = n_x.

    Constant headwind w: ground speed V - w. This is exactly the raw method's model.
    """
    t, x, h, v = [0.0], [0.0], [0.0], [0.5]
    while True:
        ti, xi, hi, vi = t[-1], x[-1], h[-1], v[-1]
        if vi < C.v2_tas_mps:
            vn = min(vi + G0_MPS2 * n * dt, C.v2_tas_mps)
            dt_i = (vn - vi) / (G0_MPS2 * n)
            # exact: dX = (V - w) dt with V linear in t
            xn = xi + (0.5 * (vi + vn) - w) * dt_i
            hn = hi
        else:
            vn = vi
            ds = vi * dt
            hn = hi + n * ds
            xn = xi + ds * (vi - w) / vi
            dt_i = dt
        t.append(ti + dt_i)
        x.append(xn)
        h.append(hn)
        v.append(vn)
        if hn > C.h_obs_m + 20.0:
            break
    ta, va = np.array(t), np.array(v)
    return {
        "t_s": ta,
        "x_m": np.array(x),
        "h_cg_m": np.array(h),
        "tas_mps": va,
        "gs_mps": va - w,
        "wow_main": (np.array(h) <= 0.0).astype(float),
        "gear_pos": np.ones_like(ta),
    }


# --- constant n_x: exact to rounding --------------------------------------------------------------
@pytest.mark.parametrize("w", [0.0, 10.0, -5.0])
@pytest.mark.parametrize("n", [0.12, 0.25])
def test_constant_nx_predictions_exact(n: float, w: float) -> None:
    """With constant n_x every raw prediction equals the truth, with or without wind."""
    ser = synthetic(n, w)
    e_req = C.h_obs_m + C.v2_tas_mps**2 / (2 * G0_MPS2)
    x_e = energy_point_m(ser["x_m"], ser["h_cg_m"], ser["tas_mps"], e_req)
    assert x_e is not None
    # the analytic energy point: kinematic ground distance to V2, then H (1 - w/V2) / n
    x_e_analytic = (0.5 * (C.v2_tas_mps**2 - 0.25) - w * (C.v2_tas_mps - 0.5)) / (
        G0_MPS2 * n
    ) + C.h_obs_m * (1 - w / C.v2_tas_mps) / n
    assert x_e == pytest.approx(x_e_analytic, abs=1e-6)
    s = ground_path_to_energy_m(
        ser["h_cg_m"], ser["tas_mps"], np.full_like(ser["x_m"], n), C.h_obs_m, C.v2_tas_mps, w
    )
    d = distance_to_decision_point_m(s, C.l_obs_m)
    x_dp = decision_point_m(ser["x_m"], d)
    before = ser["h_cg_m"] < C.h_obs_m
    assert np.max(np.abs(x_dp[before] - (x_e_analytic - C.l_obs_m))) < 1e-6
    l_res = runway_reserve_m(C.runway_length_m, ser["x_m"], d)
    assert np.max(np.abs(l_res[before] - (C.runway_length_m + C.l_obs_m - x_e_analytic))) < 1e-6
    # V1 and VR: kinematic distances to where the speed is reached
    for vt in (C.v1_tas_mps, C.vr_tas_mps):
        x_at = (0.5 * (vt**2 - 0.25) - w * (vt - 0.5)) / (G0_MPS2 * n)
        on = ser["tas_mps"] < vt
        dv = kinematic_ground_distance_m(vt, ser["tas_mps"][on], n, w)
        assert np.max(np.abs(ser["x_m"][on] + dv - x_at)) < 1e-6


def test_headwind_makes_air_path_longer_than_ground() -> None:
    """METHOD.md: a 10 m/s headwind makes the air path to VR some 25-35 % longer than the
    ground distance (from brake release the airspeed is already the wind's)."""
    n, w, vr = 0.2, 10.0, C.vr_tas_mps
    ground = kinematic_ground_distance_m(vr, w, n, w)
    air = (vr**2 - w**2) / (2 * G0_MPS2 * n)
    assert ground == pytest.approx(((vr**2 - w**2) / 2 - w * (vr - w)) / (G0_MPS2 * n), rel=1e-12)
    assert 1.2 < air / ground < 1.4


def test_monitor_raw_equals_the_formula_on_constant_nx() -> None:
    """The whole monitor (filter included) gives the exact decision point on constant n_x."""
    n, w = 0.2, 8.0
    ser = synthetic(n, w)
    pred = predict_series(
        C, ser, np.full_like(ser["x_m"], n), 0.0, MonitorConfig("raw", {}, 0.5, 0.5)
    )
    x_e = energy_point_m(
        ser["x_m"], ser["h_cg_m"], ser["tas_mps"], C.h_obs_m + C.v2_tas_mps**2 / (2 * G0_MPS2)
    )
    assert x_e is not None
    before = ser["h_cg_m"] < C.h_obs_m
    assert np.max(np.abs(pred.x_dp_raw_m[before] - (x_e - C.l_obs_m))) < 1e-6
    assert pred.x_tvv_m == pytest.approx(x_e - C.l_obs_m, abs=1e-6)


@pytest.mark.parametrize(("v_drop_mps", "seen"), [(50.0, True), (66.0, False)])
def test_a_fall_of_nx_on_the_wheels_is_a_lost_engine_below_vr_only(
    v_drop_mps: float, seen: bool
) -> None:
    """A 0.1 g fall of n_x on the wheels is a loss of thrust below VR (the filter then tracks
    the measured n_x); from VR on it is what the rotation's drag does, and the filter is
    left alone (an A320 whose takeoff becomes possible only in its rotation was called
    725 m late in the air when it was not)."""
    ser = synthetic(0.2, 0.0)
    nx = np.where(ser["tas_mps"] >= v_drop_mps, 0.1, 0.2)
    pred = predict_series(C, ser, nx, 0.0, MonitorConfig("raw", {}, 1.0, 0.5))
    lost = pred.samples.thrust_lost
    assert lost is not None
    assert bool(np.any(lost > 0.5)) is seen
    on_wheels_after = (ser["tas_mps"] >= v_drop_mps) & (ser["wow_main"] > 0.5)
    assert np.count_nonzero(on_wheels_after) >= 3  # the fall is on the wheels in both cases


# --- degenerate cases ----------------------------------------------------------------------------------
def test_no_energy_gain_is_unreachable() -> None:
    """n_x <= eps: S = +inf, L_res = -inf, distances to V1/VR infinite; never 'possible'."""
    for nx in (0.0, -0.1, 1e-4):
        s = air_path_to_energy_m(0.0, 30.0, nx, C.h_obs_m, C.v2_tas_mps)
        assert s == math.inf
        d = distance_to_decision_point_m(
            ground_path_to_energy_m(0.0, 30.0, nx, C.h_obs_m, C.v2_tas_mps, 0.0), C.l_obs_m
        )
        assert runway_reserve_m(C.runway_length_m, 500.0, d) == -math.inf
        assert kinematic_ground_distance_m(C.v1_tas_mps, 30.0, nx, 0.0) == math.inf
    # a decelerating roll (rejected takeoff) never triggers the takeoff-possible event
    t = np.arange(0.0, 20.0, 0.1)
    v = np.maximum(60.0 - 3.0 * t, 0.0)
    ser = {
        "t_s": t,
        "x_m": np.cumsum(v) * 0.1,
        "h_cg_m": np.zeros_like(t),
        "tas_mps": v,
        "gs_mps": v,
        "wow_main": np.ones_like(t),
        "gear_pos": np.ones_like(t),
    }
    for kind in ("raw", "energy"):
        pred = predict_series(C, ser, np.full_like(t, -0.3), 0.0, MonitorConfig(kind, {}, 0.5, 0.5))
        assert pred.x_tvv_m is None
        assert np.all(pred.l_res_corr_m < 0)


def test_possible_from_the_start_and_energy_never_reached() -> None:
    """D <= 0 at the first judged sample: possible from the start; no energy: no truth."""
    n = 0.3
    ser = synthetic(n, 0.0)
    far = Constants(**{**C.__dict__, "l_obs_m": 5000.0})
    pred = predict_series(
        far, ser, np.full_like(ser["x_m"], n), 0.0, MonitorConfig("raw", {}, 0.5, 0.5)
    )
    assert pred.possible_from_start
    assert pred.x_tvv_m == pytest.approx(float(ser["x_m"][0]))
    assert energy_point_m(ser["x_m"], ser["h_cg_m"], ser["tas_mps"], 1e6) is None


def test_energy_point_interpolates_linearly() -> None:
    """The truth crosses E_req between samples: linear interpolation, exact for linear E."""
    x = np.array([0.0, 10.0, 20.0, 30.0])
    h = np.array([0.0, 10.0, 20.0, 30.0])
    v = np.zeros(4)
    assert energy_point_m(x, h, v, 15.0) == pytest.approx(15.0)
    assert energy_point_m(x, h, v, 0.0) == pytest.approx(0.0)


def test_printed_correction_vanishes_at_rest_fixed_does_not() -> None:
    """As printed, k = k1 sqrt(k0 V/V2) is zero at V = 0; the fixed form is finite."""
    smp = Samples(
        np.array([0.0]),
        np.array([0.0]),
        np.array([0.0]),
        np.array([0.0]),
        np.array([0.0]),
        np.array([0.2]),
        np.array([1.0]),
        0.5,
    )
    printed = corrected_distances("printed", C, smp, {"k0": 1.0, "k1": 1.3})
    fixed = corrected_distances("fixed", C, smp, {"k0": 1.0, "k1": 1.3})
    raw = corrected_distances("raw", C, smp)
    assert printed.s_m[0] == 0.0
    assert fixed.s_m[0] == pytest.approx(1.3 * raw.s_m[0])


# --- full takeoffs -------------------------------------------------------------------------------------
@functools.cache
def _run(name: str, changes: tuple[tuple[str, Any], ...] = ()) -> RunResult:
    path = ROOT / "scenarios" / f"{name}.toml"
    sc = load_scenario(path) if path.exists() else Scenario()
    return run_scenario(derive(sc, dict(changes)))


def test_streaming_equals_batch() -> None:
    """The live predictor fed sample by sample gives the batch numbers (1e-9)."""
    r = _run("table1_090t_comfortable")
    ser = r.series
    t_act = takeoff_roll_start_s(event_times_s(r.summary["events"]))
    assert t_act is not None
    sp = Monitor(r.constants, r.config)
    out = []
    for i in range(len(ser["t_s"])):
        if ser["t_s"][i] >= t_act - 1e-9:
            sp.thrust_set(float(ser["t_s"][i]))
        out.append(
            sp.update(
                float(ser["t_s"][i]),
                float(ser["x_m"][i]),
                float(ser["h_cg_m"][i]),
                float(ser["tas_mps"][i]),
                float(ser["gs_mps"][i]),
                float(ser["nx_measured"][i]),
                bool(ser["wow_main"][i] > 0.5),
                bool(ser["gear_pos"][i] < 0.02),
                air=tuple(float(ser[k][i]) for k in AirMotion.COLUMNS),
            )
        )
    d = np.array([o["d_corr_m"] for o in out])
    fin = np.isfinite(d) & np.isfinite(ser["d_corr_m"])
    assert np.array_equal(np.isfinite(d), np.isfinite(ser["d_corr_m"]))
    assert np.max(np.abs(d[fin] - ser["d_corr_m"][fin])) < 1e-9
    adv = np.array([o["advisory"] for o in out])
    assert np.array_equal(adv, ser["advisory"])
    assert sp.events()["x_tvv_m"] == pytest.approx(r.summary["x_tvv_m"], abs=1e-3)


def test_table1_criteria() -> None:
    """Paper's Table 1 on our model: |error| <= 10 m in every scored row (coefficients fitted
    on scenarios/calibration, never on these runs), and the energetic lead above the
    comfortable one at each mass (against the true decision point, which a clipped
    possible-from-the-start X_TVV cannot show)."""
    refs = [f"table1_{m:03d}t_{s}" for m in (70, 90, 105) for s in ("comfortable", "energetic")]
    rows = table1([load_scenario(ROOT / "scenarios" / f"{r}.toml") for r in refs])
    scored = [r for r in rows if r["error_m"] is not None]
    assert len(scored) >= 4
    for r in scored:
        assert abs(r["error_m"]) <= 10.0, r
    by = {(r["mass_t"], r["style"]): r for r in rows}
    for m in (70, 90, 105):
        assert by[(m, "energetic")]["lead_true_m"] > by[(m, "comfortable")]["lead_true_m"]
        if not by[(m, "energetic")]["possible_from_start"]:
            assert by[(m, "energetic")]["lead_m"] > by[(m, "comfortable")]["lead_m"]


@pytest.mark.parametrize("name", ["table1_090t_comfortable", "table1_105t_energetic"])
def test_fig2_v1_distance_prediction(name: str) -> None:
    """Paper's Fig. 2 on held-out runs: the V1 distance within 30 m from thrust set (V >= 15
    m/s) to 300 m before X_V1, within 5 m over the last 300 m."""
    r = _run(name)
    ser, s = r.series, r.summary
    x, e = ser["x_m"], ser["err_d_v1_m"]
    act = (ser["monitor_active"] > 0.5) & (ser["tas_mps"] >= 15.0)
    early = act & (x < s["x_v1_m"] - 300.0)
    late = act & (x >= s["x_v1_m"] - 300.0) & (x < s["x_v1_m"])
    assert early.sum() > 10 and late.sum() > 10
    assert np.nanmax(np.abs(e[early])) <= 30.0
    assert np.nanmax(np.abs(e[late])) <= 5.0


@pytest.mark.parametrize("mass_kg", [62_000.0, 85_000.0, 103_000.0])
@pytest.mark.parametrize("height_m", [50.0, 150.0])
def test_far_obstacle_possible_from_the_start(mass_kg: float, height_m: float) -> None:
    """Obstacle 2100 m past the runway end, 50-150 m, ISA SL, all engines, full thrust:
    D <= 0 from the moment takeoff thrust is set, at every mass up to MTOW."""
    r = _run(
        "x",
        (
            ("mass.gross_kg", mass_kg),
            ("obstacle.height_m", height_m),
            ("obstacle.distance_m", 2100.0),
            ("procedure.style", "energetic"),
        ),
    )
    assert r.summary["possible_from_start"]
    assert r.summary["truth_possible_from_start"]


@pytest.mark.parametrize(("mass_kg", "t_fail_s"), [(105_000.0, 15.0), (103_000.0, 20.0)])
def test_engine_failure_detected_before_v1(mass_kg: float, t_fail_s: float) -> None:
    """An engine failed well before V1, takeoff continued, energy not there by the obstacle
    (truth: not possible): L_res goes negative before V1, within 1.5 s (0.93 / 1.20 s
    measured; 1.33 / 1.53 s while the tracking filter was the fast companion and the
    climb-out the fitted drop, 1.40 / 1.67 s before the tracking), and the advisory says
    NO-GO with a stop still possible."""
    r = _run(
        "x", (("mass.gross_kg", mass_kg), ("failure.engine", 1), ("failure.at_time_s", t_fail_s))
    )
    s, ser = r.summary, r.series
    assert not s["truth_possible"]
    ev = {e["name"]: e for e in s["events"]}
    t_f, t_v1 = ev["engine_failure"]["t_s"], ev["v1"]["t_s"]
    assert t_v1 - t_f >= 3.0
    neg = np.nonzero((ser["t_s"] >= t_f) & (ser["l_res_corr_m"] < 0))[0]
    assert len(neg)
    t_det = float(ser["t_s"][neg[0]])
    assert t_det < t_v1
    assert t_det - t_f <= 1.5
    assert s["advisory_at_v1"].startswith("NO-GO")
    assert s["stop_margin_at_v1_m"] > 0


def test_wrong_takeoff_data_turns_no_go() -> None:
    """V-speeds and card computed for 10 t less than flown: L_res follows the flown n_x and
    the advisory says NO-GO where the truth is 'not possible'; right data: no false alarm."""
    kw = (
        ("mass.gross_kg", 110_000.0),
        ("airfield.runway_length_m", 1700.0),
        ("obstacle.height_m", 150.0),
        ("obstacle.distance_m", 300.0),
        ("procedure.style", "energetic"),
    )
    wrong = _run("x", (*kw, ("procedure.speeds_for_mass_kg", 100_000.0)))
    assert not wrong.summary["truth_possible"]
    assert wrong.summary["advisory_at_v1"].startswith("NO-GO")
    right = _run("x", (("mass.gross_kg", 105_000.0), ("procedure.style", "energetic")))
    assert right.summary["advisory_at_v1"] == "GO"
    assert right.summary["first_nogo_x_m"] is None


def test_mems_unit_is_seeded() -> None:
    """A MEMS inertial unit: same seed, same error; another seed, another unit and error."""
    a = _run("table1_090t_comfortable", (("prediction.sensor", "ms9010"), ("sim.seed", 1)))
    b = _run(
        "table1_090t_comfortable",
        (("prediction.sensor", "ms9010"), ("sim.seed", 1), ("name", "again")),
    )
    c = _run("table1_090t_comfortable", (("prediction.sensor", "ms9010"), ("sim.seed", 2)))
    assert a.summary["tvv_error_m"] == b.summary["tvv_error_m"]
    assert a.summary["tvv_error_m"] != c.summary["tvv_error_m"]
    assert abs(a.summary["tvv_error_m"]) < 60.0


def test_run_json_carries_the_monitor(tmp_path: Path) -> None:
    """`python -m app run --json` gains the monitor's fields, and --out its time series."""
    import json
    import subprocess
    import sys

    out = tmp_path / "run.csv"
    p = subprocess.run(
        [sys.executable, "-m", "app", "run", "table1_090t_energetic", "--json", "--out", str(out)],
        cwd=ROOT,
        capture_output=True,
        text=True,
        check=True,
    )
    s = json.loads(p.stdout)
    for k in (
        "x_tvv_m",
        "possible_from_start",
        "x_dp_true_m",
        "tvv_error_m",
        "lead_m",
        "lead_true_m",
        "runway_reserve_m",
        "d_v1_error_at_tvv_m",
        "d_vr_error_at_tvv_m",
        "d_v1_error_rms_m",
        "d_vr_error_rms_m",
        "advisory_at_v1",
        "data_card",
        "correction",
    ):
        assert k in s, k
    assert s["lead_m"] == pytest.approx(s["x_v1_m"] - s["x_tvv_m"], abs=2e-3)
    header = next(ln for ln in out.read_text().splitlines() if not ln.startswith("#")).split(",")
    for col in (
        "d_raw_m",
        "d_corr_m",
        "l_res_corr_m",
        "xg_v1_m",
        "xg_vr_m",
        "advisory",
        "err_x_dp_m",
        "dist_to_go_m",
    ):
        assert col in header, col


def test_defaults_file_round_trip_and_scenario_override(tmp_path: Path) -> None:
    """Calibrated coefficients stored per aircraft and procedure read back; a scenario's own
    values override them (one source of truth)."""
    from services.defaults import prediction_defaults, write_prediction_defaults
    from services.takeoff_run import monitor_config

    f = tmp_path / "defaults.toml"
    f.write_text('[prediction.default]\ncorrection = "energy"\n\n[other]\nkeep = 1.0\n')
    write_prediction_defaults("tu204", "energetic", "fixed", {"k0": 2.5, "k1": 0.7}, "test", f)
    d = prediction_defaults("tu204", "energetic", f)
    assert d["correction"] == "fixed" and d["coefficients"] == {"k0": 2.5, "k1": 0.7}
    assert prediction_defaults("tu204", "comfortable", f)["correction"] == "energy"
    assert "[other]" in f.read_text()
    sc = derive(Scenario(), {"prediction.correction": "raw"})
    assert monitor_config(sc).correction == "raw"
    sc2 = derive(Scenario(), {"prediction.coefficients": {"delta": 0.01}})
    assert monitor_config(sc2).coefficients["delta"] == 0.01


def _write_tables(args: tuple[str, int]) -> None:
    path, k = args
    for i in range(15):
        write_energy_defaults(f"type{k}", f"style{i}", {"kh": 0.1 + i}, "test", Path(path))


def test_two_writers_of_the_defaults_file_lose_nothing(tmp_path: Path) -> None:
    """A calibrate and a tune-energy writing the defaults file at once: every table either
    wrote is in it afterwards (each read-change-rewrite holds the folder's lock)."""
    f = tmp_path / "defaults.toml"
    f.write_text("[other]\nkeep = 1.0\n")
    with ProcessPoolExecutor(4) as ex:
        list(ex.map(_write_tables, [(str(f), k) for k in range(4)]))
    energy = load_defaults(f)["energy"]
    assert {(t, s) for t in energy for s in energy[t]} == {
        (f"type{k}", f"style{i}") for k in range(4) for i in range(15)
    }
    assert load_defaults(f)["other"] == {"keep": 1.0}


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


def test_past_v1_the_decision_stays_made_whatever_a_gust_does_to_the_airspeed() -> None:
    """The airspeed reaches V1 (60 m/s here) and a gust takes it back to 58 m/s: the crew is
    committed from the first sample at V1 on, fed in one slice or sample by sample; in a
    roll short of energy the advisory is then 'GO, energy short', never NO-GO again."""
    v = np.array([50.0, 55.0, 59.9, 60.0, 61.0, 58.0, 59.0, 62.0])
    assert past_v1(v, 60.0).tolist() == [False, False, False, True, True, True, True, True]
    assert past_v1(v[:2], 60.0, already=True).all()
    n = len(v)
    t = np.arange(n) * 0.5

    def feed(one_by_one: bool) -> np.ndarray:
        m = Monitor(C, MonitorConfig("raw", {}, 0.0, 0.5))
        m.thrust_set(0.0)
        args = (t, 30.0 * t, np.zeros(n), v, v, np.full(n, 0.0005), np.ones(n), np.zeros(n))
        if not one_by_one:
            return m.update_many(*args)["advisory"]
        return np.array(
            [m.update_many(*(a[i : i + 1] for a in args))["advisory"][0] for i in range(n)]
        )

    for one_by_one in (False, True):
        adv = feed(one_by_one)  # n_x below eps: L_res = -inf throughout
        assert adv.tolist() == [NO_GO] * 3 + [GO_ENERGY_SHORT] * 5


def test_past_v1_is_read_on_the_indicator_not_the_mean_air_speed() -> None:
    """In gusts the monitor reckons GO / NO-GO with the speed in the mean air, but the crew
    passes V1 on the indicator: a gust that shows 61 m/s for one sample (V1 60 m/s) while the
    mean-air speed stays near 55 commits the advisory from that sample on."""
    n = 8
    t = np.arange(n) * 0.5
    vg = np.full(n, 55.0)
    tas = vg.copy()
    tas[4] = 61.0  # a headwind gust of 6 m/s on one sample
    wind_along = vg - tas  # the air-data wind: ground velocity minus air velocity
    m = Monitor(C, MonitorConfig("raw", {}, 0.0, 0.5, "mean_air"))
    m.thrust_set(0.0)
    out = m.update_many(
        t,
        vg * t,
        np.zeros(n),
        tas,
        vg,
        np.full(n, 0.0005),
        np.ones(n),
        np.zeros(n),
        air=AirMotion(np.zeros(n), np.zeros(n), wind_along, np.zeros(n)),
    )
    assert np.all(m.samples is not None and m.samples.v_tas_mps < 60.0)  # mean-air: below V1
    assert out["advisory"].tolist() == [NO_GO] * 4 + [GO_ENERGY_SHORT] * 4


def test_no_nogo_after_the_airspeed_has_reached_v1_in_moderate_gusts() -> None:
    """Moderate gusts, 105 t comfortable, seed 120: the airspeed reaches V1, a gust puts it
    back below, and the advisory series shows no NO-GO from the first crossing on (it showed
    'acceleration below the card' 200 m past V1 before the latch)."""
    path = ROOT / "scenarios" / "heldout" / "moderate_105t_comfortable.toml"
    r = run_scenario(derive(load_scenario(path), {"weather.turbulence_seed": 120}))
    ser = r.series
    i_v1 = int(np.flatnonzero(ser["tas_mps"] >= r.constants.v1_tas_mps)[0])
    assert np.any(ser["tas_mps"][i_v1:] < r.constants.v1_tas_mps)  # the gust did dip below
    after = ser["advisory"][i_v1:]
    assert not np.any(np.isin(after, (NO_GO, NO_GO_DEFICIT)))
    assert r.summary["outcome"] == "cleared" and not r.summary["false_nogo"]
