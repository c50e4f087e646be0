"""The paper's series of takeoffs: a grid of masses, obstacles and an early engine failure,
stored as a campaign; its table, the paper's claims checked on its points, and its plot."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import asdict, dataclass
from typing import Any, Literal

import numpy as np
import plotly.graph_objects as go
from plotly.subplots import make_subplots

from dynamics.catalog import aircraft_type
from dynamics.scenario import Scenario
from dynamics.scenario_fields import bounds
from services.campaign import Progress, campaign_id, check_dask, execute, resume_note
from services.provenance import code_version
from services.results import Campaign, ResultsDB, utc_now


@dataclass(frozen=True)
class SeriesOptions:
    """The paper's series of takeoffs: a grid of masses, obstacles and engine failure."""

    masses: int = 5
    heights_m: tuple[float, ...] = (50.0, 100.0, 150.0)
    distances_m: tuple[float, ...] = (500.0, 1000.0, 1500.0, 2000.0, 2500.0, 3000.0)
    failure: Literal["both", "none", "early"] = "both"
    failure_speed_kmh: float = 100.0

    def check(self) -> list[str]:
        """Messages for options out of range (field, value, allowed)."""
        out = []
        if not 1 <= self.masses <= 50:
            out.append(f"--masses: {self.masses} (allowed: 1 to 50)")
        for flag, values, key in (
            ("--heights", self.heights_m, "obstacle.height_m"),
            ("--distances", self.distances_m, "obstacle.distance_m"),
        ):
            lo, hi = bounds(key)  # the scenario's own bounds on an obstacle
            if not values or any(not lo <= v <= hi for v in values):
                out.append(f"{flag}: {list(values)} (allowed: {lo:g} to {hi:g} m each)")
        if not 30.0 <= self.failure_speed_kmh <= 300.0:
            out.append(f"--failure-speed-kmh: {self.failure_speed_kmh} (allowed: 30 to 300)")
        return out


def series_points(nominal: Scenario, opt: SeriesOptions) -> list[dict[str, Any]]:
    """The grid, in a fixed order: scenario changes of each point (masses lightest to maximum)."""
    at = aircraft_type(nominal.aircraft)
    lo, hi = at.min_takeoff_mass_kg, at.max_accepted_mass_kg
    masses = [lo] if opt.masses == 1 else list(np.linspace(lo, hi, opt.masses))
    fails = {"both": (False, True), "none": (False,), "early": (True,)}[opt.failure]
    pts = []
    for failed in fails:
        for m in masses:
            for h in opt.heights_m:
                for d in opt.distances_m:
                    ch: dict[str, Any] = {
                        "mass.gross_kg": round(float(m), 1),
                        "obstacle.height_m": float(h),
                        "obstacle.distance_m": float(d),
                        "sim.seed": 0,
                    }
                    if failed:
                        ch["failure.engine"] = 1
                        ch["failure.at_speed_kmh"] = opt.failure_speed_kmh
                    pts.append(ch)
    return pts


def run_series_campaign(
    nominal: Scenario,
    opt: SeriesOptions,
    db: ResultsDB,
    workers: int | None = None,
    progress: Progress | None = None,
    dask_address: str | None = None,
    keep_series: bool = False,
    on_note: Callable[[str], None] | None = None,
) -> Campaign:
    """Run (or resume) the series; each point with its own takeoff data (the crew's card);
    on_note is told when an earlier series of the same name and options no longer matches."""
    if dask_address is not None:
        check_dask(dask_address)
    options = asdict(opt)
    pts = series_points(nominal, opt)
    cid = campaign_id(nominal, options, 0, "series")
    camp = db.campaign(cid) or db.open_campaign(
        Campaign(
            cid,
            "series",
            utc_now(),
            nominal.name,
            nominal.content_hash(),
            nominal.model_dump_json(),
            options,
            0,
            len(pts),
            code_version(),
        )
    )
    if on_note is not None and (note := resume_note(db, camp)):
        on_note(note)
    return execute(camp, db, lambda i: pts[i], workers, progress, None, dask_address, keep_series)


CLAIM_START_M = 50.0
"""X_TVV within this of the brake release counts as "practically from the start", m."""


def series_table(db: ResultsDB, camp: Campaign) -> list[dict[str, Any]]:
    """One row per point: its inputs and X_TVV, X_V1, X_VR, lead, reserve, outcome."""
    out = []
    for r in db.trials(camp.id):
        o, i = r["outputs"], r["inputs"]
        out.append(
            {
                "idx": r["idx"],
                "mass_kg": i["mass.gross_kg"],
                "obstacle_height_m": i["obstacle.height_m"],
                "obstacle_distance_m": i["obstacle.distance_m"],
                "engine_failed": bool(i.get("failure.engine")),
                "status": r["status"],
                "reason": r["reason"],
                **{
                    k: o.get(k)
                    for k in (
                        "x_tvv_m",
                        "x_v1_m",
                        "x_vr_m",
                        "lead_m",
                        "runway_reserve_m",
                        "outcome",
                        "possible_from_start",
                    )
                },
            }
        )
    return out


def series_claims(rows: list[dict[str, Any]]) -> dict[str, Any]:
    """The paper's claims on the all-engine points: obstacle beyond 1500 m past the runway end,
    the energy is sufficient before VR (X_TVV <= X_VR); beyond 2000 m, practically from the
    start (possible from the start, or X_TVV within CLAIM_START_M)."""

    def check(min_d: float, ok: Callable[[dict[str, Any]], bool]) -> dict[str, Any]:
        pts = [
            r
            for r in rows
            if not r["engine_failed"] and r["status"] == "ok" and r["obstacle_distance_m"] > min_d
        ]
        held = [r for r in pts if ok(r)]
        return {
            "points": len(pts),
            "held": len(held),
            "holds": bool(pts) and len(held) == len(pts),
            "exceptions": [
                {
                    k: r[k]
                    for k in (
                        "mass_kg",
                        "obstacle_height_m",
                        "obstacle_distance_m",
                        "x_tvv_m",
                        "x_vr_m",
                    )
                }
                for r in pts
                if not ok(r)
            ][:20],
        }

    return {
        "beyond_1500_m_energy_before_vr": check(
            1500.0,
            lambda r: (
                r["x_tvv_m"] is not None and r["x_vr_m"] is not None and r["x_tvv_m"] <= r["x_vr_m"]
            ),
        ),
        "beyond_2000_m_from_the_start": check(
            2000.0,
            lambda r: (
                bool(r["possible_from_start"])
                or (r["x_tvv_m"] is not None and r["x_tvv_m"] <= CLAIM_START_M)
            ),
        ),
    }


def write_series_plot(rows: list[dict[str, Any]], path: str) -> None:
    """X_TVV against the obstacle distance, per mass and obstacle height (an HTML file)."""
    series_figure(rows).write_html(path, include_plotlyjs=True)


def series_figure(rows: list[dict[str, Any]]) -> Any:
    """X_TVV against the obstacle distance, per mass and obstacle height (a plotly figure)."""
    heights = sorted({r["obstacle_height_m"] for r in rows})
    fig = make_subplots(
        rows=1, cols=len(heights), subplot_titles=[f"obstacle {h:.0f} m" for h in heights]
    )
    for c, h in enumerate(heights, start=1):
        for failed in (False, True):
            for m in sorted({r["mass_kg"] for r in rows}):
                pts = sorted(
                    (
                        r
                        for r in rows
                        if r["obstacle_height_m"] == h
                        and r["mass_kg"] == m
                        and r["engine_failed"] == failed
                    ),
                    key=lambda r: r["obstacle_distance_m"],
                )
                if not pts:
                    continue
                fig.add_trace(
                    go.Scatter(
                        x=[r["obstacle_distance_m"] for r in pts],
                        y=[r["x_tvv_m"] for r in pts],
                        mode="lines+markers",
                        line={"dash": "dot" if failed else "solid"},
                        name=f"{m / 1000:.0f} t{' engine out' if failed else ''}",
                        legendgroup=f"{m}{failed}",
                        showlegend=c == 1,
                    ),
                    row=1,
                    col=c,
                )
        fig.update_xaxes(title_text="obstacle past the runway end, m", row=1, col=c)
    fig.update_yaxes(title_text="X_TVV, m from brake release", row=1, col=1)
    fig.update_layout(
        height=520, title_text="Series of takeoffs: where the takeoff becomes possible"
    )
    return fig


def claim_lines(claims: dict[str, Any]) -> list[str]:
    """The series' claims for people: held on how many points, and where not (m, t)."""
    out = []
    for k, v in claims.items():
        verdict = "holds" if v["holds"] else "does not hold everywhere"
        out.append(f"claim {k}: {verdict} (held on {v['held']} of {v['points']} points)")
        for e in v["exceptions"]:
            tvv = "-" if e["x_tvv_m"] is None else f"{e['x_tvv_m']:.0f} m"
            vr = "-" if e["x_vr_m"] is None else f"{e['x_vr_m']:.0f} m"
            out.append(
                f"  not at {e['mass_kg'] / 1000:.1f} t, obstacle {e['obstacle_height_m']:.0f} m "
                f"at {e['obstacle_distance_m']:.0f} m past the end: X_TVV {tvv}, X_VR {vr}"
            )
    return out
