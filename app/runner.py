"""One takeoff with its monitor: the simulation, the prediction and the truth, composed.

Used by the command line, the Table-1 and calibration commands, campaigns and the tests:
the physics (dynamics/) and the method (predictors/) meet only here.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from app.defaults import prediction_defaults
from dynamics.atmosphere import GAMMA_AIR, R_AIR_JKGK, tas_from_cas_mps
from dynamics.scenario import Scenario
from dynamics.takeoff import TakeoffSim
from predictors.correction import Constants
from predictors.monitor import MonitorConfig, Prediction, predict_series
from predictors.truth import Truth, rms, truth_from_run

MEMS_BIAS_MG = 1.0
"""A good MEMS accelerometer after calibration: bias sigma, mg (drawn once per run)."""
MEMS_NOISE_MG = 2.0
"""Per-sample noise at 15 Hz including runway vibration, mg."""


@dataclass
class RunResult:
    """A finished takeoff with its monitor."""

    summary: dict[str, Any]
    series: dict[str, np.ndarray]
    prediction: Prediction
    truth: Truth
    constants: Constants
    config: MonitorConfig


def monitor_config(sc: Scenario) -> MonitorConfig:
    """The monitor settings of a scenario: its own values over the defaults file."""
    d = prediction_defaults(sc.aircraft, sc.procedure.style)
    p = sc.prediction
    correction = p.correction or d.get("correction", "energy")
    coef = dict(d.get("coefficients", {})) if correction == d.get("correction") else {}
    coef.update(p.coefficients)
    return MonitorConfig(correction, coef, p.filter_tau_s, p.persistence_s)


def monitor_constants(sim: TakeoffSim) -> Constants:
    """What the monitor knows before the roll: the card's speeds as TAS, the geometry."""
    e = sim.env
    tas = lambda v: tas_from_cas_mps(v, e.p_pa, e.t_k)  # noqa: E731
    return Constants(
        v1_tas_mps=tas(sim.speeds.v1_mps),
        vr_tas_mps=tas(sim.speeds.vr_mps),
        v2_tas_mps=tas(sim.speeds.v2_mps),
        h_obs_m=sim.h_obs_m,
        l_obs_m=sim.sc.obstacle.distance_m,
        runway_length_m=sim.x_end_m,
        sound_speed_mps=math.sqrt(GAMMA_AIR * R_AIR_JKGK * e.t_k),
        asda_end_m=sim.x_asda_m,
        braking_decel_mps2=(
            sim.card.braking_decel_mps2
            if sim.card is not None and sim.card.braking_decel_mps2
            else 0.8 * e.braking_mu * 9.80665
        ),
        nx_expected=sim.card.nx_profile if sim.card is not None else (),
    )


class Accelerometer:
    """The measured n_x sample by sample: ideal, or MEMS bias + white noise (seeded).

    measured_nx draws the same numbers in the same order over a whole run at once.
    """

    def __init__(self, sc: Scenario) -> None:
        p = sc.prediction
        self.active = not (
            p.sensor == "ideal" and p.sensor_bias_mg is None and p.sensor_noise_mg is None
        )
        bias_mg = (
            p.sensor_bias_mg
            if p.sensor_bias_mg is not None
            else (MEMS_BIAS_MG if p.sensor == "mems" else 0.0)
        )
        self.noise_g = (
            p.sensor_noise_mg
            if p.sensor_noise_mg is not None
            else (MEMS_NOISE_MG if p.sensor == "mems" else 0.0)
        ) * 1e-3
        self.rng = np.random.default_rng([sc.sim.seed, 0xACCE1])
        self.uniform = p.sensor_dist == "uniform"
        self.bias_g = float(self.draws(1, bias_mg * 1e-3)[0]) if self.active else 0.0

    def draws(self, n: int, sigma: float) -> np.ndarray:
        """n zero-mean draws of standard deviation sigma, normal or uniform as the sensor says."""
        if self.uniform:
            half = math.sqrt(3.0) * sigma
            return self.rng.uniform(-half, half, size=n)
        return self.rng.normal(0.0, sigma, size=n)

    def measure(self, nx_true: float) -> float:
        """One measured sample of n_x from the true one, g."""
        if not self.active:
            return nx_true
        if self.uniform:  # scalar draws: the same numbers as draws(n), without an array
            half = math.sqrt(3.0) * self.noise_g
            return nx_true + self.bias_g + float(self.rng.uniform(-half, half))
        return nx_true + self.bias_g + float(self.rng.normal(0.0, self.noise_g))


def measured_nx(sc: Scenario, nx_true: np.ndarray) -> np.ndarray:
    """The accelerometer's n_x over a whole run: ideal, or a MEMS unit with a per-run bias and
    white noise (seeded), the same draws as Accelerometer.measure sample by sample."""
    acc = Accelerometer(sc)
    if not acc.active:
        return nx_true
    return nx_true + acc.bias_g + acc.draws(len(nx_true), acc.noise_g)


BRAKE_RELEASE_SETTLE_S = 0.3
"""After a brake release at takeoff thrust the wheels take a moment to roll free, s."""


def active_time_s(summary: dict[str, Any]) -> float:
    """When the monitor starts judging: takeoff thrust set with the brakes released, s.

    For a rolling start that is the thrust-set moment; for a standing start (brakes held at
    takeoff thrust) it is the brake release plus BRAKE_RELEASE_SETTLE_S.
    """
    ev = {e["name"]: e["t_s"] for e in summary["events"]}
    if "thrust_set" not in ev:
        return math.inf
    t_ts, t_br = ev["thrust_set"], ev.get("brake_release", 0.0)
    return t_ts if t_ts > t_br else t_br + BRAKE_RELEASE_SETTLE_S


def _r(v: float | None, n: int = 3) -> float | None:
    return None if v is None or not math.isfinite(v) else round(float(v), n) + 0.0


def assess(sim: TakeoffSim) -> RunResult:
    """Run the monitor over a finished simulation and score it against the truth."""
    sc = sim.sc
    res = sim.result()
    s = res.summary
    ser = res.series
    c = monitor_constants(sim)
    cfg = monitor_config(sc)
    t_act = active_time_s(s)
    nx_meas = measured_nx(sc, ser["nx"])
    pred = predict_series(c, ser, nx_meas, t_act, cfg)
    i_act = int(np.searchsorted(ser["t_s"], t_act - 1e-9))
    x_act = float(ser["x_m"][min(i_act, len(ser["x_m"]) - 1)]) if math.isfinite(t_act) else 0.0
    truth = truth_from_run(s, c.l_obs_m, x_act, c.runway_length_m)
    x = ser["x_m"]
    act = pred.active > 0.5
    # V1 / VR distance errors: predicted minus the actual remaining ground distance
    err_v1 = np.where(
        act & (x < (truth.x_v1_m or -np.inf)),
        pred.corr.d_v1_m - ((truth.x_v1_m or 0.0) - x),
        np.nan,
    )
    err_vr = np.where(
        act & (x < (truth.x_vr_m or -np.inf)),
        pred.corr.d_vr_m - ((truth.x_vr_m or 0.0) - x),
        np.nan,
    )
    err_dp = np.where(
        act,
        pred.x_dp_corr_m - (truth.x_dp_true_m if truth.x_dp_true_m is not None else np.nan),
        np.nan,
    )
    i = pred.i_tvv
    truth_possible = truth.x_dp_true_m is not None and truth.x_dp_true_m <= c.runway_length_m
    t_fail = next((e["t_s"] for e in s["events"] if e["name"] == "engine_failure"), None)
    failed_after_call = t_fail is not None and pred.t_tvv_s is not None and t_fail > pred.t_tvv_s
    scored = (
        truth_possible
        and not truth.possible_from_start
        and pred.x_tvv_m is not None
        and not failed_after_call
    )
    tvv_err = pred.x_tvv_m - truth.x_dp_true_m if scored else None  # type: ignore[operator]
    x_v1 = s.get("x_v1_m")
    s.update(
        {
            "correction": cfg.correction,
            "x_tvv_m": _r(pred.x_tvv_m),
            "possible_from_start": pred.possible_from_start,
            "x_dp_true_m": _r(truth.x_dp_true_m),
            "truth_possible_from_start": truth.possible_from_start,
            "truth_possible": truth_possible,
            "tvv_error_m": _r(tvv_err),
            "tvv_scored": scored,
            "truth_note": (
                "an engine failed after the takeoff-possible call: the truth changed, not scored"
                if failed_after_call
                else truth.reason
            ),
            "lead_m": _r(x_v1 - pred.x_tvv_m)
            if x_v1 is not None and pred.x_tvv_m is not None
            else None,
            "lead_true_m": _r(x_v1 - truth.x_dp_true_m)
            if x_v1 is not None and truth.x_dp_true_m is not None
            else None,
            "runway_reserve_m": _r(float(pred.l_res_corr_m[i])) if i is not None else None,
            "d_v1_error_at_tvv_m": _r(float(err_v1[i])) if i is not None else None,
            "d_vr_error_at_tvv_m": _r(float(err_vr[i])) if i is not None else None,
            "d_v1_error_rms_m": _r(rms(err_v1)),
            "d_vr_error_rms_m": _r(rms(err_vr)),
            "x_dp_error_rms_m": _r(rms(err_dp[act & (x <= (truth.x_dp_true_m or np.inf))])),
            **_advisory_summary(pred, ser, c),
        }
    )
    cols = dict(ser)
    cols.update(pred.columns())
    cols["nx_measured"] = nx_meas
    cols["err_x_dp_m"] = err_dp
    cols["err_d_v1_m"] = err_v1
    cols["err_d_vr_m"] = err_vr
    cols["dist_to_go_m"] = (truth.x_dp_true_m if truth.x_dp_true_m is not None else np.nan) - x
    return RunResult(s, cols, pred, truth, c, cfg)


def _advisory_summary(pred: Prediction, ser: dict[str, np.ndarray], c: Constants) -> dict[str, Any]:
    """The advisory at V1 (the decision), and where it first said NO-GO before V1."""
    from predictors.advisory import ADVISORY_TEXT, NO_GO, NO_GO_DEFICIT

    adv = pred.advisory
    before = (pred.active > 0.5) & (ser["tas_mps"] < c.v1_tas_mps)
    idx = np.nonzero(before)[0]
    reached_v1 = bool(np.any((pred.active > 0.5) & (ser["tas_mps"] >= c.v1_tas_mps)))
    at_v1 = int(adv[idx[-1]]) if len(idx) and reached_v1 else None
    nogo = np.nonzero(before & ((adv == NO_GO) | (adv == NO_GO_DEFICIT)))[0]
    return {
        "advisory_at_v1": ADVISORY_TEXT[at_v1] if at_v1 is not None else None,
        "first_nogo_x_m": _r(float(ser["x_m"][nogo[0]])) if len(nogo) else None,
        "first_nogo_t_s": _r(float(ser["t_s"][nogo[0]])) if len(nogo) else None,
        "stop_margin_at_v1_m": _r(float(pred.stop_margin_m[idx[-1]]))
        if at_v1 is not None
        else None,
    }


def effective_scenario(sc: Scenario) -> Scenario:
    """The scenario with the defaults file's energy gains where the scenario sets none."""
    from app.defaults import energy_defaults
    from dynamics.scenario import derive
    from dynamics.takeoff import ENERGY_GAIN_NAMES

    d = energy_defaults(sc.aircraft, sc.procedure.style)
    fill = {
        f"energy_control.{k}": v
        for k, v in d.items()
        if k in ENERGY_GAIN_NAMES and getattr(sc.energy_control, k) is None
    }
    return derive(sc, fill) if fill else sc


def run_scenario(sc: Scenario) -> RunResult:
    """Simulate a scenario headless (defaults file applied) and assess its monitor."""
    sim = TakeoffSim(effective_scenario(sc))
    sim.run()
    return assess(sim)
