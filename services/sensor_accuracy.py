"""`python -m app sensor-accuracy`: the takeoff-possible call through the inertial unit, held out.

Each held-out case without gusts (Table 1, hot and high, winds; `services.accuracy`) is flown
once. The unit does not act on the flight, and `sim.seed` seeds nothing but the unit, so the
recording measured by the unit drawn from seed k and judged again is the run flown with
`sim.seed = k` (a test checks this to the last digit). Per unit set-up and case, the call's
error over the seeds: mean, standard deviation, worst. With an engine failing before V1, how
soon after it the advisory says NO-GO, per seed.

Beside the units, the sensitivity: a constant 1 mg on the measured n_x (ideal otherwise),
the shift of X_TVV it makes, and the shift the method's own prediction gives for it (the
change of D at the crossing over D's slope along the runway there), with the paper's rough
L_obs / n_x beside them.
"""

from __future__ import annotations

from collections.abc import Callable
from concurrent.futures import ProcessPoolExecutor
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from dynamics.inertial import Measured, measure_series
from dynamics.scenario import Scenario
from dynamics.scenario_input import ScenarioError, derive, load_scenario
from predictors.advisory import NO_GO, NO_GO_DEFICIT
from services.accuracy import conditions, first_advisory_t_s
from services.takeoff_run import (
    CLEARANCE_MARGIN_M,
    RunResult,
    advisory_summary,
    assess,
    call_error_m,
    prepare,
    rejudge,
)

BIAS_G = 1.0e-3
"""The constant bias of the sensitivity figure: 1 mg on n_x, g."""
CALM_CONDITIONS = ("calm", "hot_high", "winds")
"""The held-out conditions without gusts the units are scored on."""


@dataclass(frozen=True)
class UnitSetup:
    """One row of the table: a unit's grade and settings (scenario changes)."""

    key: str
    label: str
    changes: tuple[tuple[str, Any], ...]


SETUPS: tuple[UnitSetup, ...] = (
    UnitSetup("hg9900", "navigation grade (HG9900)", (("prediction.sensor", "hg9900"),)),
    UnitSetup(
        "ms9010", "MS9010 + STIM-210, calibrated, compensated", (("prediction.sensor", "ms9010"),)
    ),
    UnitSetup(
        "ms9010_no_power_up",
        "MS9010 + STIM-210, no power-up compensation",
        (("prediction.sensor", "ms9010"), ("prediction.power_up_compensation", False)),
    ),
    UnitSetup(
        "ms9010_warming",
        "MS9010 + STIM-210, 10 degC/min (hot: cooling)",
        (("prediction.sensor", "ms9010"), ("prediction.sensor_temperature_rate_c_per_min", 10.0)),
    ),
    UnitSetup("adxl326", "ADXL326 + ADXRS646, calibrated", (("prediction.sensor", "adxl326"),)),
)
"""The unit set-ups, in the table's order."""


def flown_scenario(sc: Scenario) -> tuple[Scenario, RunResult]:
    """A scenario flown once: its scenario as flown (the defaults file's values in it) and its
    result."""
    sim = prepare(sc)
    sim.run()
    return sim.sc, assess(sim)


def flown(path: Path) -> tuple[Scenario, RunResult]:
    """A case flown once with the ideal unit: its scenario as flown and its result."""
    return flown_scenario(load_scenario(path))


RATE_KEY = "prediction.sensor_temperature_rate_c_per_min"


def unit_scenario(sc: Scenario, setup: UnitSetup, seed: int) -> Scenario:
    """The flown scenario with a set-up's unit drawn from seed. A set-up whose unit warms is
    flown cooling at the same rate where warming would take it out of its calibrated range
    (a hot airfield's outside air is the unit's start)."""
    changes = {**dict(setup.changes), "sim.seed": seed}
    try:
        return derive(sc, changes)
    except ScenarioError:
        if changes.get(RATE_KEY, 0.0) <= 0.0:
            raise
        return derive(sc, {**changes, RATE_KEY: -changes[RATE_KEY]})


def bias_sensitivity(r: RunResult) -> dict[str, float | None]:
    """The X_TVV shift of a constant BIAS_G on the measured n_x (m per mg), and the method's own
    first-order prediction of it and the paper's L_obs / n_x, m per mg; None without a call."""
    ser = r.series
    base = Measured(ser["nx_measured"], ser["f_along_g"], ser["f_across_g"], ser["f_up_g"])
    shifted = Measured(base.nx + BIAS_G, base.f_along_g, base.f_across_g, base.f_up_g)
    p0, p1 = rejudge(r, r.config, base), rejudge(r, r.config, shifted)
    none: dict[str, float | None] = {
        "shift_m_per_mg": None,
        "predicted_m_per_mg": None,
        "l_obs_over_nx_m_per_mg": None,
    }
    if p0.x_tvv_m is None or p1.x_tvv_m is None or p0.possible_from_start:
        return none
    d0, d1, x = p0.columns()["d_corr_m"], p1.columns()["d_corr_m"], ser["x_m"]
    crossed = np.flatnonzero(np.isfinite(d0) & (d0 <= 0.0) & (p0.active > 0.5))
    if not len(crossed) or crossed[0] < 4:
        return none
    k = int(crossed[0])
    sl = slice(k - 4, k + 5)
    if not np.all(np.isfinite(d0[sl])):  # D not yet defined around the crossing
        return none
    slope = float(np.polyfit(x[sl], d0[sl], 1)[0])  # dD/dX along the run, about -1
    mg = BIAS_G * 1e3
    nxf = float(ser["nx_filtered"][k])
    return {
        "shift_m_per_mg": (p1.x_tvv_m - p0.x_tvv_m) / mg,
        "predicted_m_per_mg": -(float(d1[k]) - float(d0[k])) / slope / mg,
        "l_obs_over_nx_m_per_mg": -r.constants.l_obs_m * BIAS_G / nxf / mg,
    }


def case_trials(job: tuple[str, str, int, tuple[str, ...]]) -> dict[str, Any]:
    """One case (a worker's job): flown once, judged through the named set-ups' units for each
    seed."""
    path, condition, seeds, keys = job
    sc, r = flown(Path(path))
    s = r.summary
    t_fail = next((e["t_s"] for e in s["events"] if e["name"] == "engine_failure"), None)
    out: dict[str, Any] = {
        "case": Path(path).stem,
        "condition": condition,
        "ideal_error_m": s["tvv_error_m"],
        "bias": bias_sensitivity(r) if t_fail is None else None,
        "units": {},
    }
    clear = s["outcome"] == "cleared" and (s["obstacle_clearance_m"] or 0.0) >= CLEARANCE_MARGIN_M
    for setup in (u for u in SETUPS if u.key in keys):
        errs: list[float | None] = []
        nogo: list[float | None] = []
        false_nogo = missed = 0
        for k in range(seeds):
            m = measure_series(unit_scenario(sc, setup, k), r.series)
            pred = rejudge(r, r.config, m)
            if t_fail is None:
                said = advisory_summary(pred, r.series)["first_nogo_x_m"] is not None
                false_nogo += int(clear and said)  # a NO-GO before V1 in a takeoff that cleared
                scored = s["tvv_error_m"] is not None
                err = (
                    call_error_m(pred.x_tvv_m, r.truth, r.constants.runway_length_m)
                    if scored
                    else None
                )
                errs.append(err)
                missed += int(scored and err is None)  # the ideal unit's call, not this one's
            else:
                ser = {"t_s": r.series["t_s"], "advisory": pred.advisory}
                t_nogo = first_advisory_t_s(ser, (NO_GO, NO_GO_DEFICIT), t_fail)
                nogo.append(None if t_nogo is None else t_nogo - t_fail)
        out["units"][setup.key] = {
            "errors_m": errs,
            "nogo_after_failure_s": nogo,
            "false_nogo": false_nogo,
            "missed_calls": missed,
        }
    return out


def _moments(v: list[float]) -> dict[str, float | None]:
    a = np.asarray(v, dtype=float)
    if not len(a):
        return {"mean_m": None, "std_m": None, "worst_m": None, "rms_m": None}
    return {
        "mean_m": round(float(a.mean()), 2),
        "std_m": round(float(a.std(ddof=1)), 2) if len(a) > 1 else None,
        "worst_m": round(float(a[np.argmax(np.abs(a))]), 2),
        "rms_m": round(float(np.sqrt(np.mean(a * a))), 2),
    }


def summarise(cases: list[dict[str, Any]], keys: tuple[str, ...]) -> list[dict[str, Any]]:
    """One row per set-up: over the calm cases the error's moments, per case and the worst
    case's |mean| and std; over the engine failures the NO-GO times and the misses."""
    rows = []
    for setup in (u for u in SETUPS if u.key in keys):
        calm = [c for c in cases if c["condition"] in CALM_CONDITIONS]
        per_case = {}
        for c in calm:
            e = [v for v in c["units"][setup.key]["errors_m"] if v is not None]
            if e:
                per_case[c["case"]] = {"scored": len(e), **_moments(e)}
        every = [v for c in calm for v in c["units"][setup.key]["errors_m"] if v is not None]
        fails = [v for c in cases for v in c["units"][setup.key]["nogo_after_failure_s"]]
        said = [v for v in fails if v is not None]
        means = [abs(v["mean_m"]) for v in per_case.values() if v["mean_m"] is not None]
        stds = [v["std_m"] for v in per_case.values() if v["std_m"] is not None]
        rows.append(
            {
                "setup": setup.key,
                "label": setup.label,
                "scored": len(every),
                **_moments(every),
                "worst_case_abs_mean_m": max(means) if means else None,
                "worst_case_std_m": max(stds) if stds else None,
                "false_nogo": sum(c["units"][setup.key]["false_nogo"] for c in calm),
                # scored with the ideal unit, no call (or a call from the start) through this one
                "missed_calls": sum(c["units"][setup.key]["missed_calls"] for c in calm),
                "failure_trials": len(fails),
                "nogo_after_failure_s": {"min": round(min(said), 2), "max": round(max(said), 2)}
                if said
                else None,
                "no_nogo_after_failure": len(fails) - len(said),
                "per_case": per_case,
            }
        )
    return rows


def sensitivity_rows(cases: list[dict[str, Any]]) -> list[dict[str, Any]]:
    """The 1-mg sensitivity per case that makes a call, m per mg."""
    return [
        {"case": c["case"], **{k: None if v is None else round(v, 3) for k, v in c["bias"].items()}}
        for c in cases
        if c["bias"] is not None and c["bias"]["shift_m_per_mg"] is not None
    ]


def sensor_jobs(
    seeds: int, only: tuple[str, ...] | None = None, setups: tuple[str, ...] | None = None
) -> list[tuple[str, str, int, tuple[str, ...]]]:
    """The cases to fly: the calm held-out conditions and the engine failures (or only the named
    conditions), each with its seed count and the set-ups to judge it through (None: all)."""
    keys = (*CALM_CONDITIONS, "engine_failure") if only is None else only
    units = tuple(u.key for u in SETUPS) if setups is None else setups
    return [
        (str(f), c.key, seeds, units) for c in conditions(1, 1) if c.key in keys for f in c.files
    ]


def sensor_accuracy(
    seeds: int = 100,
    only: tuple[str, ...] | None = None,
    setups: tuple[str, ...] | None = None,
    workers: int | None = None,
    progress: Callable[[int, int], None] | None = None,
) -> dict[str, Any]:
    """The table over the held-out cases (or only the named conditions), through the named unit
    set-ups (None: all): rows per set-up, the 1-mg sensitivity, the cases."""
    jobs = sensor_jobs(seeds, only, setups)
    cases = []
    with ProcessPoolExecutor(max_workers=workers) as ex:
        for i, res in enumerate(ex.map(case_trials, jobs)):
            cases.append(res)
            if progress is not None:
                progress(i + 1, len(jobs))
    return {
        "seeds": seeds,
        "rows": summarise(cases, jobs[0][3] if jobs else ()),
        "sensitivity": sensitivity_rows(cases),
        "cases": cases,
    }
