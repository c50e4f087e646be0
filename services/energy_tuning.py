"""`python -m app transients` (the paper's Fig. 4) and `python -m app tune-energy`.

Cost of a set of gains on one takeoff (documented; smaller is better), each term normalised:
  (altitude overshoot / 10 % of the change)^2 + (speed overshoot / 2 m/s)^2
  + (settling time / 60 s)^2 + (throttle activity / 0.1 per s)^2 + (pitch activity / 2 deg/s)^2
  + 10 per altitude or speed overshoot beyond the first
  + 100 (speed deficit below V2 - 2 kt after 35 ft, per m/s)^2
  + 100 if the pitch command sat on its limit (pitch or angle of attack) for more than 2 s
  + 100 for a tail strike, + 1000 for an obstacle strike or any outcome but "cleared".
A set's cost is the mean over its takeoffs. The search (scipy.optimize.minimize, Nelder-Mead
on the logarithms of the gains, inside each gain's scenario bounds) runs over the tuning
scenarios; the result is then scored, beside the present defaults, on held-out scenarios.
"""

from __future__ import annotations

import math
from concurrent.futures import ProcessPoolExecutor
from typing import Any

import numpy as np
from scipy.optimize import Bounds, minimize

from dynamics.energy_control import EnergyGains, transient_metrics
from dynamics.scenario import Scenario
from dynamics.scenario_fields import bounds
from dynamics.scenario_input import derive
from dynamics.units import KT_MPS
from services.takeoff_run import effective_scenario, run_scenario

TUNED = ("kh", "kv", "k_tp", "k_ep_deg", "capture_lead_s")
"""The gains tune-energy searches (the others keep their values)."""
FLY_PAST_M = 8000.0
"""Transients are flown this far past the obstacle, to see them settle."""


def fly(sc: Scenario) -> dict[str, Any]:
    """One takeoff flown long enough for the transients; its summary, metrics and traces."""
    sc = derive(sc, {"sim.fly_past_obstacle_m": FLY_PAST_M, "sim.max_time_s": 400.0})
    r = run_scenario(sc)
    s, se = r.summary, r.series
    oei = any(e["name"] == "engine_failure" for e in s["events"])
    v_cmd = s["v2_mps"] + (0.0 if oei else sc.procedure.climb_speed_increment_kt * KT_MPS)
    h_final = sc.obstacle.height_m + sc.energy_control.altitude_margin_m
    air = se["phase"] == 3
    m = transient_metrics(
        se["t_s"], se["h_cg_m"], se["cas_mps"], se["lever"], se["theta_deg"], air, h_final, v_cmd
    )
    margin = (
        None
        if s["min_speed_after_35ft_mps"] is None
        else s["min_speed_after_35ft_mps"] - s["v2_mps"]
    )
    theta_lim = float(
        np.sum(air & (se["theta_deg"] > EnergyGains().pitch_max_deg - 0.2))
        * (se["t_s"][1] - se["t_s"][0])
    )
    step = max(1, len(se["t_s"]) // 600)
    return {
        "scenario": s["scenario"],
        "mass_t": round(s["mass_kg"] / 1000.0, 1),
        "style": sc.procedure.style,
        "outcome": s["outcome"],
        "obstacle_clearance_m": s["obstacle_clearance_m"],
        "min_speed_margin_over_v2_mps": None if margin is None else round(margin, 3),
        "tail_strike": s["tail_strike"],
        "pitch_limit_time_s": round(theta_lim, 2),
        "h_final_m": h_final,
        "v_cmd_mps": round(v_cmd, 3),
        **{k: (round(v, 3) if isinstance(v, float) else v) for k, v in m.items()},
        "trace": {
            "x_m": se["x_m"][::step].round(1).tolist(),
            "h_m": se["h_cg_m"][::step].round(2).tolist(),
            "cas_mps": se["cas_mps"][::step].round(2).tolist(),
            "x_obstacle_m": s["x_obstacle_m"],
            "obstacle_height_m": sc.obstacle.height_m,
        },
    }


def cost(f: dict[str, Any]) -> float:
    """The documented cost of one flown takeoff (module text)."""
    c = 0.0
    if f["outcome"] != "cleared":
        c += 1000.0
    c += (f.get("altitude_overshoot_pct") or 0.0) ** 2 / 100.0
    c += ((f.get("speed_overshoot_mps") or 0.0) / 2.0) ** 2
    st = f.get("settling_time_s")
    c += (st / 60.0) ** 2 if st is not None else 4.0
    c += ((f.get("throttle_activity_per_s") or 0.0) / 0.1) ** 2
    c += ((f.get("pitch_activity_dps") or 0.0) / 2.0) ** 2
    c += 10.0 * max(0, (f.get("altitude_overshoots") or 0) - 1) + 10.0 * max(
        0, (f.get("speed_overshoots") or 0) - 1
    )
    mg = f.get("min_speed_margin_over_v2_mps")
    if mg is not None and mg < -2.0 * KT_MPS:
        c += 100.0 * (-2.0 * KT_MPS - mg) ** 2
    if (f.get("pitch_limit_time_s") or 0.0) > 2.0:
        c += 100.0
    if f.get("tail_strike"):
        c += 100.0
    return c


def _with_gains(sc: Scenario, gains: dict[str, float]) -> Scenario:
    return derive(sc, {f"energy_control.{k}": v for k, v in gains.items()})


def _set_cost(scs: list[Scenario], gains: dict[str, float], ex: ProcessPoolExecutor) -> float:
    flown = list(ex.map(fly, [_with_gains(s, gains) for s in scs]))
    return float(np.mean([cost(f) for f in flown]))


def present_gains(sc: Scenario) -> dict[str, float]:
    """The gains a scenario flies with now (its own, else the defaults file, else built in)."""
    eff = effective_scenario(sc).energy_control
    base = EnergyGains()
    return {
        k: float(getattr(eff, k) if getattr(eff, k) is not None else getattr(base, k))
        for k in TUNED
    }


def tune(tune_scs: list[Scenario], hold_scs: list[Scenario], max_evals: int = 60) -> dict[str, Any]:
    """Search the gains over the tuning scenarios; score optimum and present defaults on both sets."""
    start = present_gains(tune_scs[0])
    names = list(TUNED)
    # the search stays inside each gain's scenario bounds (a gain beyond them is refused)
    box = [bounds(f"energy_control.{n}") for n in names]
    lb = [math.log(lo) if lo > 0.0 else -np.inf for lo, _ in box]
    ub = [math.log(hi) for _, hi in box]
    x0 = np.clip(np.log([start[n] for n in names]), lb, ub)
    with ProcessPoolExecutor() as ex:

        def f(xv: np.ndarray) -> float:
            g = {n: min(math.exp(v), hi) for n, v, (_, hi) in zip(names, xv, box, strict=True)}
            return _set_cost(tune_scs, g, ex)

        res = minimize(
            f,
            x0,
            method="Nelder-Mead",
            bounds=Bounds(lb, ub),
            options={"maxfev": max_evals, "xatol": 0.02, "fatol": 0.01, "initial_simplex": None},
        )
        best = {
            n: min(round(float(math.exp(v)), 5), hi)
            for n, v, (_, hi) in zip(names, res.x, box, strict=True)
        }
        out = {
            "optimum": best,
            "defaults": start,
            "cost_tuning_optimum": round(_set_cost(tune_scs, best, ex), 4),
            "cost_tuning_defaults": round(_set_cost(tune_scs, start, ex), 4),
            "evaluations": int(res.nfev),
        }
        if hold_scs:
            out["cost_held_out_optimum"] = round(_set_cost(hold_scs, best, ex), 4)
            out["cost_held_out_defaults"] = round(_set_cost(hold_scs, start, ex), 4)
    return out


def write_plot(flown: list[dict[str, Any]], path: str) -> None:
    """Altitude and speed against distance for each takeoff, as one self-contained HTML file."""
    import plotly.graph_objects as go
    from plotly.subplots import make_subplots

    fig = make_subplots(
        rows=2,
        cols=1,
        shared_xaxes=True,
        subplot_titles=("altitude, m", "calibrated airspeed, km/h"),
    )
    palette = ("#1f77b4", "#2ca02c", "#d62728", "#9467bd", "#ff7f0e", "#8c564b")
    for k, f in enumerate(flown):
        tr = f["trace"]
        label = f"{f['mass_t']:g} t {f['style']}"
        line = {"color": palette[k % len(palette)]}
        fig.add_trace(
            go.Scatter(
                x=tr["x_m"], y=tr["h_m"], name=label, mode="lines", line=line, legendgroup=label
            ),
            row=1,
            col=1,
        )
        fig.add_trace(
            go.Scatter(
                x=tr["x_m"],
                y=[v * 3.6 for v in tr["cas_mps"]],
                name=label,
                mode="lines",
                line=line,
                legendgroup=label,
                showlegend=False,
            ),
            row=2,
            col=1,
        )
    if flown:
        tr = flown[0]["trace"]
        fig.add_trace(
            go.Scatter(
                x=[tr["x_obstacle_m"], tr["x_obstacle_m"]],
                y=[0, tr["obstacle_height_m"]],
                name="obstacle",
                mode="lines",
                line={"width": 6, "color": "black"},
            ),
            row=1,
            col=1,
        )
        fig.add_hline(y=flown[0]["h_final_m"], line_dash="dot", row=1, col=1)
    fig.update_xaxes(title_text="distance from brake release, m", row=2, col=1)
    fig.update_layout(
        title="Airborne transients with the energy control system (the paper's Fig. 4)", height=800
    )
    fig.write_html(path, include_plotlyjs=True, full_html=True)
