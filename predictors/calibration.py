"""Fitting a correction's coefficients on recorded runs (scipy.optimize.least_squares).

The objective is the prediction error up to the decision point: at every sample from
V >= 15 m/s to the true decision point, the predicted decision point minus the true one,
weighted towards the end (1 / (1 + distance to go / 300 m)), where the takeoff-possible
call is made; plus, with weight 0.5, the V1 distance error before V1 (the paper's Fig. 2).
The simulation of a run does not depend on the correction, so each run is simulated once
and the optimiser only re-evaluates the monitor.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray
from scipy.optimize import least_squares

from dynamics.prediction_settings import NEUTRAL_COEFFICIENTS, Coefficients
from dynamics.scenario_fields import bounds
from predictors.correction import Constants, Samples, corrected_distances
from predictors.monitor import MonitorConfig, judge_samples

Arr = NDArray[np.float64]

V_SCORE_MIN_MPS = 15.0
"""Errors are counted from this speed on (before it the spool-up dominates)."""

BOUNDS: dict[str, tuple[float, float]] = {
    name: bounds(f"prediction.coefficients.{name}") for name in Coefficients.model_fields
}
"""Search box of each coefficient: the range a scenario accepts (dynamics.scenario)."""

FIT_NAMES: dict[str, tuple[str, ...]] = {
    "raw": (),
    "printed": ("k0", "k1"),
    "fixed": ("k0", "k1"),
    "energy": ("l1", "l2", "beta", "delta", "delta_t", "delta0", "e_scale", "delta_gear", "e_gear"),
}
"""The coefficients each correction fits on calm runs (the energy correction's mu stays the
surface's)."""
GUST_NAMES = ("gust_loss",)
"""The energy correction's coefficients fitted on turbulent runs, the others held."""


@dataclass
class CalibrationRun:
    """One recorded run, reduced to what the monitor needs."""

    name: str
    c: Constants
    smp: Samples  # the monitor's inputs, n_x filtered
    active: Arr  # 1 where the monitor judges (takeoff thrust set, brakes released)
    x_dp_true_m: float | None
    x_v1_true_m: float | None
    possible_from_start: bool


def residuals(
    kind: str, coef: dict[str, float], run: CalibrationRun, climb_out: str = "fitted"
) -> Arr:
    """Weighted residuals of one run (m): decision point and V1 distance errors."""
    # the generic model is fitted (the card's climb-out needs no coefficient of its own, and
    # takeoffs without a card fly the fitted drop); the gust loss is fitted on the card's
    d = corrected_distances(kind, run.c, run.smp, coef, climb_out=climb_out)
    x = run.smp.x_m
    act = (run.active > 0.5) & (run.smp.v_tas_mps >= V_SCORE_MIN_MPS)
    out = []
    if run.x_dp_true_m is not None and not run.possible_from_start:
        m = act & (x <= run.x_dp_true_m)
        err = x[m] + d.s_m[m] - run.c.l_obs_m - run.x_dp_true_m
        togo = run.x_dp_true_m - x[m]
        wgt = 0.3 / (1.0 + togo / 300.0) + 1.0 / (1.0 + (togo / 100.0) ** 2)
        out.append(np.nan_to_num(err * wgt, nan=1e4, posinf=1e4, neginf=-1e4))
    if run.x_v1_true_m is not None:
        m = act & (x < run.x_v1_true_m)
        err = d.d_v1_m[m] - (run.x_v1_true_m - x[m])
        out.append(0.5 * np.nan_to_num(err, nan=1e4, posinf=1e4, neginf=-1e4))
    if not out:
        return np.zeros(0)
    r = np.concatenate(out)
    return r / math.sqrt(max(len(r), 1))  # each run counts the same whatever its length


def fit(
    kind: str,
    runs: list[CalibrationRun],
    start: dict[str, float] | None = None,
    multistart: bool = True,
) -> dict[str, float]:
    """Coefficients of a correction minimising the residuals over the runs."""
    names = FIT_NAMES[kind]
    base = {**NEUTRAL_COEFFICIENTS[kind], **(start or {})}
    if not names:
        return dict(base)
    x0 = np.array([base[n] for n in names])
    lo = np.array([BOUNDS[n][0] for n in names])
    hi = np.array([BOUNDS[n][1] for n in names])
    x0 = np.clip(x0, lo + 1e-9, hi - 1e-9)

    def fun(xv: Arr) -> Arr:
        coef = {**base, **dict(zip(names, xv, strict=True))}
        parts = [residuals(kind, coef, r) for r in runs]
        return np.concatenate(parts) if parts else np.zeros(1)

    # a few starts: the energy scales make the cost surface bumpy
    starts = [x0]
    extra = (("e_scale", (20.0, 120.0, 280.0)), ("e_gear", (20.0, 80.0))) if multistart else ()
    for key, vals in extra:
        if key in names:
            for v in vals:
                xs = x0.copy()
                xs[names.index(key)] = v
                starts.append(xs)
    best = None
    for xs in starts:
        sol = least_squares(
            fun, np.clip(xs, lo + 1e-9, hi - 1e-9), bounds=(lo, hi), x_scale="jac", max_nfev=300
        )
        if best is None or sol.cost < best.cost:
            best = sol
    assert best is not None
    return {**base, **{n: float(v) for n, v in zip(names, best.x, strict=True)}}


def tvv_error_m(
    kind: str, coef: dict[str, float], run: CalibrationRun, persistence_s: float
) -> float | None:
    """The scored error X_TVV - X_dp_true of one run under a correction (None if not scored)."""
    if (
        run.x_dp_true_m is None
        or run.possible_from_start
        or run.x_dp_true_m > run.c.runway_length_m
    ):
        return None
    cfg = MonitorConfig(kind, coef, run.smp.lag_s, persistence_s)
    pred = judge_samples(run.c, cfg, run.smp, run.active)
    return None if pred.x_tvv_m is None else pred.x_tvv_m - run.x_dp_true_m


def fit_gust_loss(runs: list[CalibrationRun], coef: dict[str, float]) -> dict[str, float]:
    """The energy correction's gust loss fitted on turbulent runs (the data card's climb-out),
    its other coefficients held at coef."""
    names = GUST_NAMES
    base = {**NEUTRAL_COEFFICIENTS["energy"], **coef}
    lo = np.array([BOUNDS[n][0] for n in names])
    hi = np.array([BOUNDS[n][1] for n in names])

    def fun(xv: Arr) -> Arr:
        co = {**base, **dict(zip(names, xv, strict=True))}
        parts = [residuals("energy", co, r, climb_out="card") for r in runs]
        return np.concatenate(parts) if parts else np.zeros(1)

    x0 = np.clip(np.array([base[n] for n in names]), lo + 1e-9, hi - 1e-9)
    sol = least_squares(fun, x0, bounds=(lo, hi), x_scale=np.full(len(names), 1e-3), max_nfev=100)
    return {**base, **{n: float(v) for n, v in zip(names, sol.x, strict=True)}}
