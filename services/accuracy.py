"""`python -m app accuracy`: the takeoff-possible call's accuracy by condition, held out.

Every case comes from runs no coefficient was fitted on: the paper's six Table-1 cases (calm,
sea level) and `scenarios/heldout/` (the same cases hot and high, in wind, in light and
moderate turbulence, with an engine failing early). Turbulence cases are flown once per
seed. Per condition: the X_TVV error (predicted minus true decision point; the truth is the
energy relative to the mean air mass) as mean, standard deviation and worst case; in
turbulence its floor; the count of false NO-GO advisories; with an engine failure, how soon
after it the monitor says NO-GO.

The floor: part of the error in gusts cannot be known when the call is made, because the
gusts still to come move the true point. Each turbulent trial is flown again with the same
gusts up to its true decision point and none after it; the floor is the standard deviation,
over the trials, of the difference of the two truths. Beside it, the spread of the same
trials judged by a monitor told the mean wind (the report, which in these scenarios is the
true mean wind) instead of estimating it from the air data flown so far: what the estimate's
sampling error of the gusts adds.

A false NO-GO is a NO-GO before V1 in a trial whose continued takeoff clears the obstacle by
at least 10.7 m (35 ft): the run summary's `false_nogo`.
"""

from __future__ import annotations

from collections.abc import Callable
from concurrent.futures import ProcessPoolExecutor
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any

import numpy as np
import plotly.graph_objects as go

from dynamics.scenario_input import derive, load_scenario
from predictors.advisory import NO_GO_DEFICIT
from services.library import SCENARIOS_DIR
from services.takeoff_run import rejudged_call_error_m, run_scenario

HELDOUT_DIR = SCENARIOS_DIR / "heldout"
"""The held-out cases beyond Table 1 (never fitted on)."""


@dataclass(frozen=True)
class Condition:
    """One row of the table: its cases (scenario files) and how often each is flown."""

    key: str
    label: str
    files: tuple[Path, ...]
    seeds: int = 1  # turbulence: one flight per seed
    floor: bool = False  # turbulence: the floor's re-flight too


def conditions(light_seeds: int, moderate_seeds: int) -> list[Condition]:
    """The held-out conditions, in the table's order."""
    t1 = tuple(sorted(SCENARIOS_DIR.glob("table1_*.toml")))

    def held(*prefixes: str) -> tuple[Path, ...]:
        return tuple(sorted(p for k in prefixes for p in HELDOUT_DIR.glob(f"{k}_*.toml")))

    return [
        Condition("calm", "Table 1, calm, sea level", t1),
        Condition(
            "hot_high", "hot and high (1500 m ISA+25, 2500 m ISA+15)", held("hot1500", "hot2500")
        ),
        Condition(
            "winds",
            "winds: 10 m/s head, 5 m/s tail, 15 m/s cross",
            held("head10", "tail5", "cross15"),
        ),
        Condition("light", "light turbulence, gust sigma 1 m/s", held("light"), light_seeds, True),
        Condition(
            "moderate",
            "moderate turbulence, gust sigma 2 m/s",
            held("moderate"),
            moderate_seeds,
            True,
        ),
        Condition("engine_failure", "engine failure at 150 km/h, before V1", held("engfail")),
    ]


def first_advisory_t_s(
    series: dict[str, np.ndarray], codes: tuple[int, ...], t_from: float
) -> float | None:
    """When the advisory first said one of these codes at or after t_from, s."""
    adv, t = series["advisory"], series["t_s"]
    idx = np.flatnonzero(np.isin(adv, codes) & (t >= t_from - 1e-9))
    return float(t[idx[0]]) if len(idx) else None


def fly(job: tuple[str, int | None, bool]) -> dict[str, Any]:
    """One held-out trial (a worker's job): its error, advisory figures and floor difference."""
    path, seed, floor = job
    sc = load_scenario(Path(path))
    if seed is not None:
        sc = derive(sc, {"weather.turbulence_seed": seed})
    try:
        r = run_scenario(sc)
    except Exception as exc:  # a trial that cannot run is counted, not fatal
        return {"case": Path(path).stem, "seed": seed, "error": f"{type(exc).__name__}: {exc}"}
    s = r.summary
    t_fail = next((e["t_s"] for e in s["events"] if e["name"] == "engine_failure"), None)
    out: dict[str, Any] = {
        "case": Path(path).stem,
        "seed": seed,
        "outcome": s["outcome"],
        "tvv_error_m": s["tvv_error_m"],
        "tvv_error_tas_m": s["tvv_error_tas_m"],
        "x_dp_true_m": s["x_dp_true_m"],
        "false_nogo": s["false_nogo"],
        "energy_call_after_failure_s": None,
        "deficit_call_after_failure_s": None,
        "floor_delta_m": None,
        "known_wind_error_m": None,
    }
    if t_fail is not None:
        ser = r.series
        late = np.flatnonzero((ser["t_s"] >= t_fail - 1e-9) & (ser["l_res_corr_m"] < 0.0))
        te = float(ser["t_s"][late[0]]) if len(late) else None  # the energy call: L_res < 0
        td = first_advisory_t_s(ser, (NO_GO_DEFICIT,), t_fail)
        out["energy_call_after_failure_s"] = None if te is None else te - t_fail
        out["deficit_call_after_failure_s"] = None if td is None else td - t_fail
    if floor and s["x_dp_true_m"] is not None and s["tvv_error_m"] is not None:
        cut = run_scenario(derive(sc, {"weather.gust_until_m": max(0.0, s["x_dp_true_m"])}))
        x_cut = cut.summary["x_dp_true_m"]
        out["floor_delta_m"] = None if x_cut is None else x_cut - s["x_dp_true_m"]
        out["known_wind_error_m"] = rejudged_call_error_m(
            r, replace(r.config, mean_wind="reported")
        )
    return out


def _moments(v: list[float]) -> dict[str, float | None]:
    a = np.asarray(v, dtype=float)
    if not len(a):
        return {"mean_m": None, "std_m": None, "worst_m": None}
    return {
        "mean_m": round(float(a.mean()), 2),
        "std_m": round(float(a.std(ddof=1)), 2) if len(a) > 1 else None,
        "worst_m": round(float(a[np.argmax(np.abs(a))]), 2),
    }


def _floor(trials: list[dict[str, Any]], std_m: float | None) -> dict[str, float | int | None]:
    """The floor of turbulent trials, the error's spread std_m over it, and the spread with the
    mean wind known with its count of scored trials (None without re-flights), m."""
    d = [t["floor_delta_m"] for t in trials if t.get("floor_delta_m") is not None]
    k = [t["known_wind_error_m"] for t in trials if t.get("known_wind_error_m") is not None]
    floor = _moments(d)["std_m"]
    return {
        "floor_std_m": floor,
        "std_over_floor": round(std_m / floor, 2) if std_m is not None and floor else None,
        "known_wind_std_m": _moments(k)["std_m"],
        "known_wind_scored": len(k),
    }


def summarise(cond: Condition, trials: list[dict[str, Any]]) -> dict[str, Any]:
    """A condition's row: the error's moments, the floor, false NO-GOs, failure call times."""
    ok = [t for t in trials if "error" not in t]
    errs = [t["tvv_error_m"] for t in ok if t["tvv_error_m"] is not None]
    mom = _moments(errs)
    row: dict[str, Any] = {
        "condition": cond.key,
        "label": cond.label,
        "cases": len(cond.files),
        "trials": len(trials),
        "failed_trials": len(trials) - len(ok),
        "scored": len(errs),
        **mom,
        # a NO-GO after an engine failure is the right call, not a false one
        "false_nogo": 0 if cond.key == "engine_failure" else sum(t["false_nogo"] for t in ok),
        **_floor(ok, mom["std_m"]),
        "per_case": {},
    }
    for case in sorted({t["case"] for t in trials}):
        mine = [t for t in ok if t["case"] == case]
        e = [t["tvv_error_m"] for t in mine if t["tvv_error_m"] is not None]
        row["per_case"][case] = {
            "scored": len(e),
            **_moments(e),
            **_floor(mine, _moments(e)["std_m"]),
            "false_nogo": sum(t["false_nogo"] for t in mine),
        }
    calls = [
        t
        for t in ok
        if t["energy_call_after_failure_s"] is not None
        or t["deficit_call_after_failure_s"] is not None
    ]
    if calls:
        e = [
            t["energy_call_after_failure_s"]
            for t in calls
            if t["energy_call_after_failure_s"] is not None
        ]
        f = [
            t["deficit_call_after_failure_s"]
            for t in calls
            if t["deficit_call_after_failure_s"] is not None
        ]
        row["energy_call_after_failure_s"] = (
            {"min": round(min(e), 2), "max": round(max(e), 2)} if e else None
        )
        row["deficit_call_after_failure_s"] = (
            {"min": round(min(f), 2), "max": round(max(f), 2)} if f else None
        )
        row["no_energy_call"] = len(calls) - len(e)
    return row


@dataclass
class Accuracy:
    """The table and its trials."""

    rows: list[dict[str, Any]]
    trials: dict[str, list[dict[str, Any]]] = field(default_factory=dict)


def accuracy(
    light_seeds: int = 400,
    moderate_seeds: int = 200,
    workers: int | None = None,
    progress: Callable[[int, int], None] | None = None,
) -> Accuracy:
    """Fly every held-out case (turbulence once per seed, with the floor's re-flight) and
    summarise each condition."""
    conds = conditions(light_seeds, moderate_seeds)
    jobs: list[tuple[str, tuple[str, int | None, bool]]] = []
    for c in conds:
        for f in c.files:
            for k in range(c.seeds):
                jobs.append((c.key, (str(f), k + 1 if c.seeds > 1 else None, c.floor)))
    results: dict[str, list[dict[str, Any]]] = {c.key: [] for c in conds}
    with ProcessPoolExecutor(max_workers=workers) as ex:
        for i, (job, res) in enumerate(
            zip(jobs, ex.map(fly, [j for _, j in jobs], chunksize=4), strict=True)
        ):
            results[job[0]].append(res)
            if progress is not None:
                progress(i + 1, len(jobs))
    return Accuracy([summarise(c, results[c.key]) for c in conds], results)


def accuracy_figure(acc: Accuracy) -> Any:
    """The X_TVV error's distribution per condition (one box each), m."""
    fig = go.Figure()
    for row in acc.rows:
        e = [
            t["tvv_error_m"]
            for t in acc.trials[row["condition"]]
            if t.get("tvv_error_m") is not None
        ]
        if e:
            fig.add_trace(go.Box(y=e, name=row["label"], boxpoints="outliers"))
    fig.update_layout(
        title="X_TVV error by condition, held out (predicted minus true decision point)",
        yaxis_title="error, m",
        height=600,
        showlegend=False,
    )
    return fig
