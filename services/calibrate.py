"""`python -m app calibrate`: fit the corrections on runs, score them on fitting and held-out runs."""

from __future__ import annotations

import math
from collections import defaultdict
from concurrent.futures import ProcessPoolExecutor
from dataclasses import dataclass
from typing import Any

import numpy as np

from dynamics.prediction_settings import CORRECTIONS, NEUTRAL_COEFFICIENTS
from dynamics.scenario import Scenario
from dynamics.scenario_input import derive
from predictors.calibration import GUST_NAMES, CalibrationRun, fit, fit_gust_loss, tvv_error_m
from predictors.statistics import moments
from services.takeoff_run import RunResult, monitor_config, run_scenario


def to_calibration_run(r: RunResult) -> CalibrationRun:
    """The monitor's inputs of a finished run, for fitting."""
    return CalibrationRun(
        name=r.summary["scenario"],
        c=r.constants,
        smp=r.prediction.samples,
        active=r.prediction.active,
        x_dp_true_m=r.truth.x_dp_true_m,
        x_v1_true_m=r.truth.x_v1_m,
        possible_from_start=r.truth.possible_from_start,
    )


def _simulate(sc: Scenario) -> CalibrationRun:
    return to_calibration_run(run_scenario(sc))


def simulate_all(scenarios: list[Scenario], workers: int | None = None) -> list[CalibrationRun]:
    """Simulate scenarios (in parallel processes) and reduce them to calibration runs."""
    if len(scenarios) <= 1 or workers == 1:
        return [_simulate(s) for s in scenarios]
    with ProcessPoolExecutor(max_workers=workers) as ex:
        return list(ex.map(_simulate, scenarios))


@dataclass
class Score:
    """Scored takeoff-possible errors over a set of runs, m."""

    errors: list[float]
    unscored: int

    def as_dict(self) -> dict[str, Any]:
        """JSON form."""
        e = self.errors
        return {
            "scored": len(e),
            "unscored": self.unscored,
            "rms_m": round(math.sqrt(sum(x * x for x in e) / len(e)), 3) if e else None,
            "max_abs_m": round(max(abs(x) for x in e), 3) if e else None,
            "errors_m": [round(x, 3) for x in e],
        }


def score(
    kind: str, coef: dict[str, float], runs: list[CalibrationRun], persistence_s: float
) -> Score:
    """Errors X_TVV - X_dp_true of the scored runs."""
    errs, uns = [], 0
    for r in runs:
        e = tvv_error_m(kind, coef, r, persistence_s)
        if e is None:
            uns += 1
        else:
            errs.append(e)
    return Score(errs, uns)


def _median_abs(s: Score) -> float:
    return float(np.median(np.abs(s.errors))) if s.errors else math.inf


def _rms(s: Score) -> float:
    return math.sqrt(sum(x * x for x in s.errors) / len(s.errors)) if s.errors else math.inf


GUST_LEVELS_MPS = (1.0, 2.0)
"""The gust levels the fitting scenarios are flown in to fit the gust loss: light and
moderate turbulence (sigma, m/s)."""
GUST_SEED_BASE = 1_000_000
"""Turbulence seeds of the gust fit start here: never a held-out trial's seed (those count
from 1)."""


def turbulent_copies(scenarios: list[Scenario], seeds: int) -> list[Scenario]:
    """The calm scenarios flown in light and moderate gusts, `seeds` turbulence seeds each
    (each level its own seeds: the gust process is linear in its sigma, so one seed at two
    levels would be one gust history twice)."""
    return [
        derive(
            sc,
            {
                "weather.gust_mps": level,
                "weather.turbulence_seed": GUST_SEED_BASE + j * seeds + k,
            },
        )
        for sc in scenarios
        if sc.weather.gust_mps == 0.0
        for j, level in enumerate(GUST_LEVELS_MPS)
        for k in range(seeds)
    ]


def _errors_by_level(
    coef: dict[str, float], runs: list[CalibrationRun], levels: list[float], pers: float
) -> dict[str, dict[str, float | int | None]]:
    """The call's error by gust level: scored trials, mean and standard deviation (n-1), m."""
    errs = [tvv_error_m("energy", coef, r, pers) for r in runs]
    out: dict[str, dict[str, float | int | None]] = {}
    for lev in sorted(set(levels)):
        e = [x for x, lv in zip(errs, levels, strict=True) if lv == lev and x is not None]
        m = moments(np.asarray(e, dtype=float))
        out[f"{lev:g}"] = {
            "scored": len(e),
            "mean_m": round(m["mean"], 2) if e else None,
            "std_m": round(m["std"], 2) if len(e) > 1 else None,
        }
    return out


def fit_gusts(
    scenarios: list[Scenario], coef: dict[str, float], seeds: int, workers: int | None
) -> dict[str, Any]:
    """The gust loss of one (aircraft, procedure) fitted on its scenarios flown in gusts, the
    other energy coefficients held: the coefficients and the errors by gust level before and
    after.

    The fit minimises the prediction's residuals along the roll, not the call's error; a gust
    loss that makes the call's RMS or median absolute error on these same turbulent fitting
    runs worse is not kept (the neutral one is, and `kept` says so): a B747 fit gave a
    negative loss that moved the mean call error at 1 m/s from -6.6 m to -55.6 m, and an
    A320 one, driven by two fitting runs 750 m off, bettered the RMS while it moved the
    middle of the errors by 60 m.
    """
    scs = turbulent_copies(scenarios, seeds)
    runs = simulate_all(scs, workers)
    levels = [sc.weather.gust_mps for sc in scs]
    pers = monitor_config(scenarios[0]).persistence_s
    base = {**coef, **{n: NEUTRAL_COEFFICIENTS["energy"][n] for n in GUST_NAMES}}
    fitted = fit_gust_loss(runs, base)
    before, after = score("energy", base, runs, pers), score("energy", fitted, runs, pers)
    kept = _rms(after) < _rms(before) and _median_abs(after) < _median_abs(before)
    chosen = fitted if kept else base
    return {
        "runs": len(runs),
        "coefficients": {n: round(chosen[n], 6) for n in GUST_NAMES},
        "fitted": {n: round(fitted[n], 6) for n in GUST_NAMES},
        "kept": kept,
        "before_by_gust_mps": _errors_by_level(base, runs, levels, pers),
        "fitted_by_gust_mps": _errors_by_level(fitted, runs, levels, pers),
        "after_by_gust_mps": _errors_by_level(chosen, runs, levels, pers),
        "_coef": chosen,
    }


def calibrate(
    fit_scenarios: list[Scenario],
    holdout_scenarios: list[Scenario],
    kinds: list[str],
    workers: int | None = None,
    gust_seeds: int = 0,
) -> list[dict[str, Any]]:
    """Fit each correction per (aircraft, procedure); score on the fitting and held-out runs.

    Without held-out scenarios, each run is scored by a fit on all the others (leave one out).
    With gust_seeds, the energy correction's gust loss is then fitted on the fitting
    scenarios flown in light and moderate gusts (`fit_gusts`), its other coefficients held.
    """
    fit_groups = {(s.aircraft, s.procedure.style) for s in fit_scenarios}
    stray = [s.name for s in holdout_scenarios if (s.aircraft, s.procedure.style) not in fit_groups]
    if stray:
        raise ValueError(
            f"--holdout: {', '.join(stray)} match no fitting (aircraft, procedure) group; "
            f"allowed groups: {', '.join(f'{a}/{st}' for a, st in sorted(fit_groups))}"
        )
    for grp in fit_groups:
        n = sum((s.aircraft, s.procedure.style) == grp for s in fit_scenarios)
        has_hold = any((s.aircraft, s.procedure.style) == grp for s in holdout_scenarios)
        if n < 2 and not has_hold:
            raise ValueError(
                f"{grp[0]}/{grp[1]}: leave-one-out needs at least 2 fitting runs; give --holdout"
            )
    all_sc = fit_scenarios + holdout_scenarios
    runs = simulate_all(all_sc, workers)
    fit_runs, hold_runs = runs[: len(fit_scenarios)], runs[len(fit_scenarios) :]
    groups: dict[tuple[str, str], list[int]] = defaultdict(list)
    for i, sc in enumerate(fit_scenarios):
        groups[(sc.aircraft, sc.procedure.style)].append(i)
    out = []
    for (aircraft, style), idx in groups.items():
        fr = [fit_runs[i] for i in idx]
        hr = [
            r
            for r, sc in zip(hold_runs, holdout_scenarios, strict=True)
            if (sc.aircraft, sc.procedure.style) == (aircraft, style)
        ]
        pers = monitor_config(fit_scenarios[idx[0]]).persistence_s
        before_cfg = monitor_config(fit_scenarios[idx[0]])
        rows: list[dict[str, Any]] = []
        for kind in kinds:
            coef = fit(kind, fr)
            before = score(
                before_cfg.correction,
                {**NEUTRAL_COEFFICIENTS[before_cfg.correction], **before_cfg.coefficients},
                fr,
                pers,
            )
            on_fit = score(kind, coef, fr, pers)
            if hr:
                held = score(kind, coef, hr, pers)
                held_kind = "held-out scenarios"
            else:
                errs, uns = [], 0
                for j in range(len(fr)):
                    others = fr[:j] + fr[j + 1 :]
                    cj = fit(kind, others, coef, multistart=False)
                    sj = score(kind, cj, [fr[j]], pers)
                    errs += sj.errors
                    uns += sj.unscored
                held = Score(errs, uns)
                held_kind = "leave-one-out"
            rows.append(
                {
                    "correction": kind,
                    "coefficients": {k: round(v, 6) for k, v in coef.items()},
                    "before_defaults": before.as_dict(),
                    "fit": on_fit.as_dict(),
                    "held_out": held.as_dict(),
                    "held_out_kind": held_kind,
                    "_held_rms": _rms(held),
                    "_coef": coef,
                }
            )
        gusts = None
        energy_row = next((r for r in rows if r["correction"] == "energy"), None)
        if gust_seeds > 0 and energy_row is not None:
            gusts = fit_gusts(
                [fit_scenarios[i] for i in idx], energy_row["_coef"], gust_seeds, workers
            )
            energy_row["_coef"] = gusts.pop("_coef")
            energy_row["coefficients"] = {k: round(v, 6) for k, v in energy_row["_coef"].items()}
        best = min(rows, key=lambda r: (r["_held_rms"], r["correction"] != "energy"))
        out.append(
            {
                "aircraft": aircraft,
                "style": style,
                "runs": [r.name for r in fr],
                "held_out_runs": [r.name for r in hr],
                "corrections": [
                    {k: v for k, v in r.items() if not k.startswith("_")} for r in rows
                ],
                "best": best["correction"],
                "best_coefficients": best["_coef"],
                "gust_loss": gusts,
            }
        )
    return out


KINDS_ALL = list(CORRECTIONS)
