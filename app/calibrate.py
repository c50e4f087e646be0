"""`python -m app calibrate` and `python -m app table1`."""

from __future__ import annotations

import math
from collections import defaultdict
from concurrent.futures import ProcessPoolExecutor
from dataclasses import dataclass
from typing import Any

from app.runner import RunResult, active_time_s, monitor_config, run_scenario
from dynamics.scenario import Scenario
from predictors.calibration import CalibrationRun, fit, tvv_error_m
from predictors.correction import CORRECTIONS, DEFAULT_COEFFICIENTS
from predictors.monitor import make_samples

PAPER_TABLE1 = [
    # mass t, style, X_V1, X_TVV, lead, error (paper's Table 1)
    (70, "comfortable", 1037.65, 752.36, 285.29, -0.81),
    (70, "energetic", 602.15, 154.05, 448.10, 2.87),
    (90, "comfortable", 1066.63, 909.27, 157.35, -0.78),
    (90, "energetic", 784.36, 133.18, 651.18, 0.37),
    (105, "comfortable", 1268.55, 1213.41, 55.14, -5.42),
    (105, "energetic", 1201.15, 957.15, 244.00, -0.23),
]


def to_calibration_run(r: RunResult) -> CalibrationRun:
    """The monitor's inputs of a finished run, for fitting."""
    s = r.summary
    t_ts = active_time_s(s)
    smp = make_samples(r.series, r.series["nx_measured"], r.config.filter_tau_s, t_ts)
    return CalibrationRun(
        name=s["scenario"],
        c=r.constants,
        smp=smp,
        t_thrust_set_s=t_ts,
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


def _rms(s: Score) -> float:
    return math.sqrt(sum(x * x for x in s.errors) / len(s.errors)) if s.errors else math.inf


def calibrate(
    fit_scenarios: list[Scenario],
    holdout_scenarios: list[Scenario],
    kinds: list[str],
    workers: int | None = None,
) -> list[dict[str, Any]]:
    """Fit each correction per (aircraft, procedure); score on the fitting and held-out runs.

    Without held-out scenarios, each run is scored by a fit on all the others (leave one out).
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
        rows = []
        for kind in kinds:
            coef = fit(kind, fr)
            before = score(
                before_cfg.correction,
                {**DEFAULT_COEFFICIENTS[before_cfg.correction], **before_cfg.coefficients},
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
            }
        )
    return out


def table1(scenarios: list[Scenario]) -> list[dict[str, Any]]:
    """Rerun the paper's Table 1 on our model, rows beside the paper's figures."""
    with ProcessPoolExecutor() as ex:
        results = list(ex.map(run_scenario, scenarios))
    rows = []
    for sc, r in zip(scenarios, results, strict=True):
        s = r.summary
        mass_t = round(sc.mass.gross_kg / 1000.0)
        paper = next(
            (p for p in PAPER_TABLE1 if p[0] == mass_t and p[1] == sc.procedure.style), None
        )
        rows.append(
            {
                "mass_t": mass_t,
                "style": sc.procedure.style,
                "x_v1_m": s["x_v1_m"],
                "x_tvv_m": s["x_tvv_m"],
                "x_dp_true_m": s["x_dp_true_m"],
                "lead_m": s["lead_m"],
                "lead_true_m": s["lead_true_m"],
                "error_m": s["tvv_error_m"],
                "possible_from_start": s["possible_from_start"],
                "truth_possible_from_start": s["truth_possible_from_start"],
                "correction": s["correction"],
                "outcome": s["outcome"],
                "paper": None
                if paper is None
                else {
                    "x_v1_m": paper[2],
                    "x_tvv_m": paper[3],
                    "lead_m": paper[4],
                    "error_m": paper[5],
                },
            }
        )
    return rows


KINDS_ALL = list(CORRECTIONS)
