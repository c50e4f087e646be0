"""`python -m app navigation-accuracy`: the takeoff-possible call with the monitor fed only
through what the aircraft measures (the inertial unit, air data, satellite fixes, the
estimator), held out.

The sensors and the estimator do not act on the flight, and `sim.seed` seeds only them, so a
case is flown once and judged again through each seed's sensors (`rejudge`; a test checks this
to the last digit against a run flown in measured mode). Turbulence changes the flight: there
each gust seed is its own flight, judged in ideal mode (its own summary) and in measured mode
with the same seed's sensors. Parts:

- `calm`: the held-out cases without gusts (Table 1, hot and high, winds), each judged through
  `seeds` sets of sensors: the call's error (mean, std, worst), the X error at the call, missed
  calls and false NO-GO; `rates` does the same with the estimator (and the recording) at other
  rates that divide the model's 120 Hz.
- `wind`: 10 m/s from every 45 degrees on the Table-1 cases, the mean wind estimated by V1
  against the true one.
- `light`: light turbulence, the call's std through the sensors against the ideal sensors' on
  the same flights.
- `dropout`: 5 s without satellite fixes placed about the call: how far X_TVV moves against the
  same seed's run without one, the largest step of the X error when fixes return, and whether
  the position said it was coasting.
"""

from __future__ import annotations

from collections.abc import Callable
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from dynamics.inertial import Measured, measure_series
from dynamics.navigation import Estimated, estimate_series
from dynamics.scenario import Scenario
from dynamics.scenario_input import derive, load_scenario
from predictors.monitor import Prediction
from services.accuracy import conditions
from services.sensor_accuracy import CALM_CONDITIONS, flown_scenario
from services.takeoff_run import (
    CLEARANCE_MARGIN_M,
    RunResult,
    advisory_summary,
    call_error_m,
    navigation_summary,
    rejudge,
)

MEASURED: dict[str, Any] = {
    "prediction.navigation.mode": "measured",
    "prediction.sensor": "ms9010",
    "prediction.navigation.air_data": "adc",
}
"""All sensors measured: the MS9010 unit, the calibrated air-data computer and the satellite
receiver at its defaults (2 m, 5 Hz, 0.2 s latency)."""
PARTS = ("calm", "wind", "light", "dropout", "rates")
"""The command's parts, in its order."""
WIND_MPS = 10.0
"""The wind of the `wind` part, m/s."""
WIND_DIRECTIONS_DEG = tuple(range(0, 360, 45))
"""Where it blows from, relative to the runway heading, deg."""
DROPOUT_S = 5.0
"""The dropout's length, s."""
DROPOUT_PLACES = {"ending_at_call": 5.0, "spanning_call": 2.5, "before_call": 10.0}
"""Each placement's start before the call, s."""
Arr = NDArray[np.float64]
MARKER_STEP_M = 20.0
"""A step of the X_TVV marker between samples beyond this without a dropout is the method's
own (a switch of its formulas), m."""
RATES_HZ = (10.0, 120.0)
"""The estimator's other rates (each divides the model's 120 Hz)."""


def rate_changes(rate_hz: float, model_hz: float = 120.0) -> dict[str, Any]:
    """The scenario changes that record (and run the estimator and the automation) at rate_hz;
    ValueError unless it divides the model's rate into 1 to 12 steps."""
    n = model_hz / rate_hz
    if abs(n - round(n)) > 1e-9 or not 1 <= round(n) <= 12:
        raise ValueError(f"rate {rate_hz} Hz: allowed a rate that divides {model_hz:g} Hz by 1-12")
    return {"sim.control_every": round(n), "sim.record_every": round(n)}


def sensors_of(sc: Scenario, seed: int, extra: dict[str, Any] | None = None) -> Scenario:
    """The flown scenario with all sensors measured, drawn from seed (and extra changes)."""
    return derive(sc, {**MEASURED, **(extra or {}), "sim.seed": seed})


def estimates(sc: Scenario, r: RunResult) -> tuple[Measured, Estimated]:
    """A flown run measured by a scenario's sensors and estimated by its estimator."""
    m = measure_series(sc, r.series)
    return m, estimate_series(sc, r.series, m)


def judged(r: RunResult, m: Measured, e: Estimated) -> dict[str, Any]:
    """A run judged through given sensors' estimates: the call's error (None: not scored), the
    X error at the call, the mean wind's error at V1, the NO-GO before V1 and a missed call."""
    pred = rejudge(r, r.config, m, e)
    s = r.summary
    scored = s["tvv_error_m"] is not None
    err = call_error_m(pred.x_tvv_m, r.truth, r.constants.runway_length_m) if scored else None
    nav = navigation_summary(e.columns(), r.series, pred, r.constants)
    clear = s["outcome"] == "cleared" and (s["obstacle_clearance_m"] or 0.0) >= CLEARANCE_MARGIN_M
    return {
        "error_m": err,
        "x_tvv_m": pred.x_tvv_m,
        "t_tvv_s": pred.t_tvv_s,
        "x_error_at_call_m": nav["x_error_at_tvv_m"],
        "wind_error_at_v1_mps": nav["mean_wind_error_at_v1_mps"],
        "coasting_s": nav["coasting_s"],
        "false_nogo": bool(
            clear and advisory_summary(pred, r.series)["first_nogo_x_m"] is not None
        ),
        "missed": bool(scored and err is None),
        "x_error_m": e.x_est_m - r.series["x_m"],
    }


def calm_trials(job: tuple[str, str, int, float | None]) -> dict[str, Any]:
    """One case without gusts (a worker's job), flown once (at a rate, None: the scenario's)
    and judged through seeds sets of sensors."""
    path, condition, seeds, rate = job
    sc = load_scenario(Path(path))
    if rate is not None:
        sc = derive(sc, rate_changes(rate))
    sc, r = flown_scenario(sc)
    trials = []
    for k in range(seeds):
        t = judged(r, *estimates(sensors_of(sc, k), r))
        t.pop("x_error_m")
        trials.append(t)
    return {
        "case": Path(path).stem,
        "condition": condition,
        "rate_hz": rate,
        "ideal_error_m": r.summary["tvv_error_m"],
        "trials": trials,
    }


def wind_trials(job: tuple[str, float, int]) -> dict[str, Any]:
    """One Table-1 case in WIND_MPS from rel_deg off the runway heading (a worker's job):
    the mean wind's error at V1 through seeds sets of sensors."""
    path, rel_deg, seeds = job
    sc = load_scenario(Path(path))
    hdg = sc.airfield.runway_heading_deg
    sc = derive(
        sc, {"weather.wind_speed_mps": WIND_MPS, "weather.wind_from_deg": (hdg + rel_deg) % 360}
    )
    sc, r = flown_scenario(sc)
    errs = [
        judged(r, *estimates(sensors_of(sc, k), r))["wind_error_at_v1_mps"] for k in range(seeds)
    ]
    return {"case": Path(path).stem, "from_deg": rel_deg, "wind_errors_mps": errs}


def light_trial(job: tuple[str, int]) -> dict[str, Any]:
    """One light-turbulence flight (a worker's job): its call's error with ideal sensors and
    through the gust seed's own sensors."""
    path, seed = job
    sc = derive(load_scenario(Path(path)), {"weather.turbulence_seed": seed})
    sc, r = flown_scenario(sc)
    t = judged(r, *estimates(sensors_of(sc, seed), r))
    return {
        "case": Path(path).stem,
        "seed": seed,
        "ideal_error_m": r.summary["tvv_error_m"],
        "measured_error_m": t["error_m"],
        "false_nogo_ideal": r.summary["false_nogo"],
        "false_nogo_measured": t["false_nogo"],
    }


def marker_jump_m(before: Prediction, after: Prediction, coasting: Arr) -> float | None:
    """How far the predicted decision point (the X_TVV marker) jumps when the fixes come back,
    beyond its own step there without the dropout, m (the largest over the three samples
    from the return; None when it is not defined then)."""
    back = np.flatnonzero((coasting[:-1] > 0.5) & (coasting[1:] < 0.5))
    if not len(back):
        return None
    i = int(back[0]) + 1
    sl = slice(i, min(i + 3, len(coasting)))
    d1 = np.diff(after.x_dp_corr_m)[sl.start - 1 : sl.stop - 1]
    d0 = np.diff(before.x_dp_corr_m)[sl.start - 1 : sl.stop - 1]
    # where the marker steps by itself (the method's switch at rotation, say) the two runs
    # may switch a sample apart: not a jump of the position
    shown = np.isfinite(d1) & np.isfinite(d0) & (np.abs(d0) < MARKER_STEP_M)
    if not shown.any():
        return None
    return float(np.max(np.abs(d1[shown] - d0[shown])))


def dropout_trials(job: tuple[str, int]) -> dict[str, Any]:
    """One Table-1 case (a worker's job), per seed: the call without a dropout and with one of
    DROPOUT_S at each placement about it."""
    path, seeds = job
    sc, r = flown_scenario(load_scenario(Path(path)))
    out = []
    for k in range(seeds):
        m0, e0 = estimates(sensors_of(sc, k), r)
        base = judged(r, m0, e0)
        if base["t_tvv_s"] is None:
            continue
        p0 = rejudge(r, r.config, m0, e0)
        row: dict[str, Any] = {"seed": k}
        for place, before_s in DROPOUT_PLACES.items():
            start = max(0.0, base["t_tvv_s"] - before_s)
            extra = {"prediction.navigation.dropout_start_s": start}
            extra["prediction.navigation.dropout_s"] = DROPOUT_S
            m1, e1 = estimates(sensors_of(sc, k, extra), r)
            t = judged(r, m1, e1)
            shift = None if t["x_tvv_m"] is None else t["x_tvv_m"] - base["x_tvv_m"]
            steps = np.abs(np.diff(t["x_error_m"]))
            row[place] = {
                "x_tvv_shift_m": shift,
                "marker_jump_m": marker_jump_m(p0, rejudge(r, r.config, m1, e1), e1.nav_coasting),
                "largest_x_error_step_m": float(steps.max()) if len(steps) else 0.0,
                "coasting_s": t["coasting_s"],
            }
        out.append(row)
    return {"case": Path(path).stem, "seeds": out}


def _moments(v: list[float]) -> dict[str, float | None]:
    a = np.asarray([x for x in v if x is not None], dtype=float)
    if not len(a):
        return {"n": 0, "mean": None, "std": None, "worst": None}
    return {
        "n": len(a),
        "mean": round(float(a.mean()), 2),
        "std": round(float(a.std(ddof=1)), 2) if len(a) > 1 else None,
        "worst": round(float(a[np.argmax(np.abs(a))]), 2),
    }


def calm_rows(cases: list[dict[str, Any]]) -> dict[str, Any]:
    """Per case the call's error and the X error at the call; the worst case's figures."""
    per_case = {}
    for c in cases:
        t = c["trials"]
        per_case[c["case"]] = {
            "condition": c["condition"],
            "ideal_error_m": c["ideal_error_m"],
            "error_m": _moments([x["error_m"] for x in t]),
            "x_error_at_call_m": _moments([x["x_error_at_call_m"] for x in t]),
            "missed": sum(x["missed"] for x in t),
            "false_nogo": sum(x["false_nogo"] for x in t),
        }
    scored = [v for v in per_case.values() if v["error_m"]["n"] > 1]
    xs = [v for v in per_case.values() if v["x_error_at_call_m"]["n"] > 1]
    return {
        "cases": len(per_case),
        "scored_cases": len(scored),
        "worst_case_abs_mean_m": max((abs(v["error_m"]["mean"]) for v in scored), default=None),
        "worst_case_std_m": max((v["error_m"]["std"] for v in scored), default=None),
        "worst_x_std_m": max((v["x_error_at_call_m"]["std"] for v in xs), default=None),
        "worst_x_abs_m": max((abs(v["x_error_at_call_m"]["worst"]) for v in xs), default=None),
        "missed": sum(v["missed"] for v in per_case.values()),
        "false_nogo": sum(v["false_nogo"] for v in per_case.values()),
        "per_case": per_case,
    }


def light_rows(trials: list[dict[str, Any]]) -> dict[str, Any]:
    """Per case and over all: the call's std with ideal sensors and through the sensors (the
    same flights, scored by both), and their ratio."""
    out: dict[str, Any] = {"per_case": {}}
    names = sorted({t["case"] for t in trials})
    both_all: list[tuple[float, float]] = []
    for name in names:
        both = [
            (t["ideal_error_m"], t["measured_error_m"])
            for t in trials
            if t["case"] == name
            and t["ideal_error_m"] is not None
            and t["measured_error_m"] is not None
        ]
        both_all += both
        out["per_case"][name] = _ratio(both)
    out["all"] = _ratio(both_all)
    out["false_nogo_ideal"] = sum(bool(t["false_nogo_ideal"]) for t in trials)
    out["false_nogo_measured"] = sum(bool(t["false_nogo_measured"]) for t in trials)
    out["flights"] = len(trials)
    return out


def _ratio(both: list[tuple[float, float]]) -> dict[str, Any]:
    if len(both) < 2:
        return {"n": len(both), "ideal_std_m": None, "measured_std_m": None, "ratio": None}
    a = np.asarray(both, dtype=float)
    si, sm = float(a[:, 0].std(ddof=1)), float(a[:, 1].std(ddof=1))
    return {
        "n": len(a),
        "ideal_mean_m": round(float(a[:, 0].mean()), 2),
        "measured_mean_m": round(float(a[:, 1].mean()), 2),
        "ideal_std_m": round(si, 2),
        "measured_std_m": round(sm, 2),
        "ratio": round(sm / si, 3) if si > 0 else None,
    }


def dropout_rows(cases: list[dict[str, Any]]) -> dict[str, Any]:
    """Per placement: the largest |X_TVV shift|, the largest step of the X error, the least
    coasting time said."""
    out = {}
    for place in DROPOUT_PLACES:
        rows = [s[place] for c in cases for s in c["seeds"]]
        shifts = [abs(r["x_tvv_shift_m"]) for r in rows if r["x_tvv_shift_m"] is not None]
        jumps = [r["marker_jump_m"] for r in rows if r["marker_jump_m"] is not None]
        out[place] = {
            "trials": len(rows),
            "no_call": sum(r["x_tvv_shift_m"] is None for r in rows),
            "largest_shift_m": round(max(shifts), 2) if shifts else None,
            "largest_marker_jump_m": round(max(jumps), 2) if jumps else None,
            "largest_x_error_step_m": round(max(r["largest_x_error_step_m"] for r in rows), 3)
            if rows
            else None,
            "least_coasting_s": min((r["coasting_s"] for r in rows), default=None),
        }
    return out


def navigation_jobs(
    part: str, seeds: int, light_seeds: int
) -> tuple[Callable[[Any], dict[str, Any]], list[Any]]:
    """A part's worker and its jobs."""
    conds = {c.key: c for c in conditions(1, 1)}
    t1 = [str(f) for f in conds["calm"].files]
    if part == "calm":
        jobs = [(str(f), k, seeds, None) for k in CALM_CONDITIONS for f in conds[k].files]
        return calm_trials, jobs
    if part == "rates":
        return calm_trials, [(p, "calm", seeds, r) for r in RATES_HZ for p in t1]
    if part == "wind":
        return wind_trials, [
            (p, float(d), max(2, seeds // 5)) for d in WIND_DIRECTIONS_DEG for p in t1
        ]
    if part == "light":
        return light_trial, [(str(f), k) for f in conds["light"].files for k in range(light_seeds)]
    if part == "dropout":
        return dropout_trials, [(p, max(2, seeds // 5)) for p in t1]
    raise ValueError(f"part {part!r}: allowed {', '.join(PARTS)}")


def navigation_accuracy(
    seeds: int = 100,
    light_seeds: int = 100,
    parts: tuple[str, ...] = PARTS,
    workers: int | None = None,
    progress: Callable[[int, int], None] | None = None,
) -> dict[str, Any]:
    """The measured-mode figures, part by part (PARTS), over the held-out cases."""
    plan = [(p, *navigation_jobs(p, seeds, light_seeds)) for p in parts]
    total = sum(len(j) for _, _, j in plan)
    done = 0
    results: dict[str, list[dict[str, Any]]] = {}
    with ProcessPoolExecutor(max_workers=workers) as ex:
        for part, fn, jobs in plan:
            results[part] = []
            for res in ex.map(fn, jobs):
                results[part].append(res)
                done += 1
                if progress is not None:
                    progress(done, total)
    out: dict[str, Any] = {"seeds": seeds, "light_seeds": light_seeds, "sensors": MEASURED}
    if "calm" in results:
        out["calm"] = calm_rows(results["calm"])
    if "rates" in results:
        out["rates"] = {
            f"{r:g}_hz": calm_rows([c for c in results["rates"] if c["rate_hz"] == r])
            for r in RATES_HZ
        }
    if "wind" in results:
        errs = [e for c in results["wind"] for e in c["wind_errors_mps"] if e is not None]
        out["wind"] = {
            "flights": len(results["wind"]),
            "trials": len(errs),
            "largest_error_mps": round(max(errs), 3) if errs else None,
            "mean_error_mps": round(float(np.mean(errs)), 3) if errs else None,
            "by_direction": {
                f"{d:g}": max(
                    (
                        round(e, 3)
                        for c in results["wind"]
                        if c["from_deg"] == d
                        for e in c["wind_errors_mps"]
                        if e is not None
                    ),
                    default=None,
                )
                for d in WIND_DIRECTIONS_DEG
            },
        }
    if "light" in results:
        out["light"] = light_rows(results["light"])
    if "dropout" in results:
        out["dropout"] = dropout_rows(results["dropout"])
    return out
