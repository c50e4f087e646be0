"""The paper's statistical test (Monte Carlo) of the prediction: random mass and CG, and the
scenario's [random] table, N trials; its summary and the sensitivity of the prediction.

Takeoff data: by default the crew's V-speeds are those of the nominal loading (the data card
of the nominal scenario, computed once); the random mass and CG are what the aircraft really
weighs, unknown to the crew. `takeoff_data = "actual"` gives each trial its own card
(about 0.7 s more per trial: the card flies 8 runs, two of them to the energy over the obstacle).
"""

from __future__ import annotations

import math
import secrets
from collections.abc import Callable
from typing import Any, Literal

import numpy as np
from pydantic import BaseModel, ConfigDict, Field

from dynamics.preflight import prepare_takeoff
from dynamics.scenario import Distribution, Scenario
from dynamics.scenario_fields import clamp
from dynamics.scenario_input import derive
from dynamics.units import KT_MPS
from predictors.statistics import describe, kurtosis_standard_error
from services.campaign import Progress, campaign_id, check_dask, execute, resume_note
from services.limits import CLI_CAMPAIGN
from services.provenance import code_version
from services.results import Campaign, ResultsDB, utc_now
from services.takeoff_run import effective_scenario, run_scenario


class StatsOptions(BaseModel):
    """The statistical test's options (the paper's by default); each within its range."""

    model_config = ConfigDict(extra="forbid", frozen=True)

    trials: int = Field(
        default=CLI_CAMPAIGN.default_trials,
        ge=1,
        le=CLI_CAMPAIGN.max_trials,
        description="trials of the campaign",
    )
    mass_3sigma_pct: float = Field(
        default=5.0,
        ge=0.0,
        le=30.0,
        allow_inf_nan=False,
        description="3 sigma of the mass, % of nominal",
    )
    cg_3sigma_pct: float = Field(
        default=10.0,
        ge=0.0,
        le=60.0,
        allow_inf_nan=False,
        description="3 sigma of the CG, % of nominal",
    )
    dist: Distribution = Field(default="normal", description="distribution of mass and CG")
    takeoff_data: Literal["nominal", "actual"] = Field(
        default="nominal",
        description="V-speeds of the nominal loading, or each trial's own data card",
    )


def draw_trial(nominal: Scenario, opt: StatsOptions, seed: int, idx: int) -> dict[str, Any]:
    """Trial idx's random inputs (dotted scenario keys), from its own seeded generator."""
    rng = np.random.default_rng([seed, idx])

    m0, cg0 = nominal.mass.gross_kg, nominal.mass.cg_mac
    out: dict[str, Any] = {
        "mass.gross_kg": round(
            m0 * (1.0 + _draw(rng, opt.mass_3sigma_pct / 100.0 / 3.0, opt.dist)), 3
        ),
        "mass.cg_mac": round(
            cg0 * (1.0 + _draw(rng, opt.cg_3sigma_pct / 100.0 / 3.0, opt.dist)), 6
        ),
        "sim.seed": int(rng.integers(0, 2**31 - 1)),
    }
    out.update(draw_factors(nominal, rng))
    return out


def _draw(rng: np.random.Generator, sigma: float, kind: str) -> float:
    """One deviation of standard deviation sigma (uniform: the same sigma)."""
    if kind == "uniform":
        return float(rng.uniform(-math.sqrt(3.0) * sigma, math.sqrt(3.0) * sigma))
    return float(rng.normal(0.0, sigma))


def draw_factors(nominal: Scenario, rng: np.random.Generator) -> dict[str, Any]:
    """The scenario's [random] table drawn for one trial, after mass and CG (fixed order)."""
    r = nominal.random
    w, a = nominal.weather, nominal.airfield
    out: dict[str, Any] = {}
    if r.temperature_c is not None:
        d = _draw(rng, r.temperature_c.sigma, r.temperature_c.kind)
        if w.oat_c is not None:
            out["weather.oat_c"] = round(clamp("weather.oat_c", w.oat_c + d), 4)
        else:
            out["weather.isa_dev_c"] = round(clamp("weather.isa_dev_c", w.isa_dev_c + d), 4)
    if r.wind_mps is not None:
        d = _draw(rng, r.wind_mps.sigma, r.wind_mps.kind)
        out["weather.wind_speed_mps"] = round(
            clamp("weather.wind_speed_mps", w.wind_speed_mps + d), 4
        )
    if r.wind_direction_deg is not None:
        d = _draw(rng, r.wind_direction_deg.sigma, r.wind_direction_deg.kind)
        out["weather.wind_from_deg"] = round((w.wind_from_deg + d) % 360.0, 4)
    if r.friction_pct is not None:
        d = _draw(rng, r.friction_pct.sigma, r.friction_pct.kind)
        out["airfield.friction_factor"] = round(
            clamp("airfield.friction_factor", a.friction_factor * (1.0 + d / 100.0)), 6
        )
    # the inertial unit (prediction.sensor) draws its errors from the trial's own seed
    # drawn after the factors above, so adding them leaves earlier campaigns' draws unchanged
    if r.thrust_pct is not None:
        d = _draw(rng, r.thrust_pct.sigma, r.thrust_pct.kind)
        out["engines.thrust_factor"] = round(
            clamp("engines.thrust_factor", nominal.engines.thrust_factor * (1.0 + d / 100.0)), 6
        )
    if r.gust_mps is not None:  # the level is the gust's sigma; each trial its own history
        out["weather.gust_mps"] = r.gust_mps.sigma
        out["weather.gust_dist"] = r.gust_mps.kind
        out["weather.turbulence_seed"] = int(rng.integers(0, 2**31 - 1))
    return out


def trial_scenario(nominal: Scenario, opt: StatsOptions) -> Scenario:
    """The scenario every trial derives from: the nominal, with the crew's takeoff data fixed."""
    if opt.takeoff_data == "actual":
        return nominal
    sp = prepare_takeoff(effective_scenario(nominal)).speeds  # the nominal card, once
    return derive(
        nominal,
        {
            "procedure.v1_kmh": round(sp.v1_mps * 3.6, 6),
            "procedure.vr_kmh": round(sp.vr_mps * 3.6, 6),
            "procedure.v2_kmh": round(sp.v2_mps * 3.6, 6),
        },
    )


def run_stats_campaign(
    nominal: Scenario,
    opt: StatsOptions,
    db: ResultsDB,
    seed: int | None = None,
    workers: int | None = None,
    progress: Progress | None = None,
    stop_after: int | None = None,
    dask_address: str | None = None,
    keep_series: bool = False,
    on_note: Callable[[str], None] | None = None,
) -> Campaign:
    """Run (or resume) a statistical campaign to its last trial; returns its header.

    stop_after: record at most that many new trials, then return (tests of resumption);
    keep_series: keep each trial's time series as Parquet beside the database;
    on_note: told when an earlier campaign of the same name, options and seed no longer matches.
    """
    seed = secrets.randbelow(2**31 - 1) if seed is None else seed
    if dask_address is not None:
        check_dask(dask_address)  # an unreachable cluster leaves no empty campaign behind
    options = opt.model_dump()
    cid = campaign_id(nominal, options, seed, "stats")
    camp = db.campaign(cid)
    if camp is None:
        base = trial_scenario(nominal, opt)
        camp = db.open_campaign(
            Campaign(
                cid,
                "stats",
                utc_now(),
                nominal.name,
                nominal.content_hash(),
                base.model_dump_json(),
                options,
                seed,
                opt.trials,
                code_version(),
            )
        )
    if on_note is not None and (note := resume_note(db, camp)):
        on_note(note)
    return execute(
        camp,
        db,
        lambda i: draw_trial(nominal, opt, seed, i),
        workers,
        progress,
        stop_after,
        dask_address,
        keep_series,
    )


def stats_summary(
    db: ResultsDB, camp: Campaign, zones: tuple[float, float] = (1.0, 2.0), boot: int = 2000
) -> dict[str, Any]:
    """The statistical module's summary of a campaign's stored trials."""
    rows = db.trials(camp.id)
    ok = [r for r in rows if r["status"] == "ok"]
    err = np.array(
        [r["outputs"]["tvv_error_m"] for r in ok if r["outputs"].get("tvv_error_m") is not None],
        dtype=float,
    )
    d = describe(err, boot=boot, seed=camp.seed, zones=zones)
    for key in ("d_v1_error_at_tvv_m", "d_vr_error_at_tvv_m"):
        v = np.array(
            [r["outputs"][key] for r in ok if r["outputs"].get(key) is not None], dtype=float
        )
        d[key] = {
            "mean": float(np.mean(v)) if len(v) else None,
            "std": float(np.std(v, ddof=1)) if len(v) > 1 else None,
        }
    outcomes: dict[str, int] = {}
    for r in rows:
        k = r["outputs"].get("outcome") or r["status"]
        outcomes[k] = outcomes.get(k, 0) + 1
    se = d["kurtosis_se_normal"]
    paper_k, se_1000 = 0.241, kurtosis_standard_error(1000)
    paper_differs = abs(paper_k) > 1.96 * se_1000
    return {
        "campaign": camp.id,
        "scenario": camp.scenario_name,
        "seed": camp.seed,
        "options": camp.options,
        "code_version": camp.code_version,
        "stored": len(rows),
        "failed": len(rows) - len(ok),
        "scored": len(err),
        "outcomes": outcomes,
        # NO-GO before V1 in a takeoff that then cleared the obstacle by 35 ft (None: trials
        # stored before the figure was)
        "false_nogo": sum(bool(r["outputs"].get("false_nogo")) for r in ok)
        if all("false_nogo" in r["outputs"] for r in ok)
        else None,
        "wall_s_per_trial": float(np.mean([r["wall_s"] for r in rows])) if rows else None,
        **{key: d[key] for key in ("mean", "std", "skewness", "kurtosis")},
        "trials": d["trials"],
        "skewness_se_normal": d["skewness_se_normal"],
        "kurtosis_se_normal": se,
        "paper": {
            "skewness": -0.698,
            "kurtosis": paper_k,
            "kurtosis_se_normal_1000": se_1000,
            "kurtosis_differs_from_normal": bool(paper_differs),
            "note": f"the paper's excess kurtosis {paper_k} against 1.96 x {se_1000:.3f} "
            f"(a normal sample of 1000): {'differs from' if paper_differs else 'not distinguishable from'} normal",
        },
        # verdicts against 0 from the bootstrap 95 % intervals shown beside them (never a test
        # that could disagree with those intervals)
        "verdicts": d["verdicts"],
        "kurtosis_differs_from_normal": d["verdicts"]["kurtosis"] in ("above", "below"),
        "histogram": d["histogram"],
        "kde": d["kde"],
        "cdf": d["cdf"],
        "zones": d["zones"],
        "d_v1_error_at_tvv_m": d["d_v1_error_at_tvv_m"],
        "d_vr_error_at_tvv_m": d["d_vr_error_at_tvv_m"],
    }


def sensitivity(nominal: Scenario, opt: StatsOptions | None = None) -> dict[str, Any]:
    """Change of X_TVV and of its error (m) per tonne, per degC, per kt of headwind and per 1 %
    thrust (central differences around the nominal, the crew's takeoff data held as in the
    campaign)."""
    base = trial_scenario(nominal, opt or StatsOptions())
    hdg = base.airfield.runway_heading_deg

    def fig(changes: dict[str, Any]) -> tuple[float | None, float | None]:
        s = run_scenario(derive(base, changes)).summary
        return s["x_tvv_m"], s["tvv_error_m"]

    def central(lo: dict[str, Any], hi: dict[str, Any], span: float) -> dict[str, float | None]:
        (x0, e0), (x1, e1) = fig(lo), fig(hi)
        return {
            "x_tvv_m": None if x0 is None or x1 is None else round((x1 - x0) / span, 4),
            "tvv_error_m": None if e0 is None or e1 is None else round((e1 - e0) / span, 4),
        }

    m, dev = base.mass.gross_kg, base.weather.isa_dev_c
    k0 = base.engines.thrust_factor
    k_lo = clamp("engines.thrust_factor", round(k0 - 0.02, 6))
    k_hi = clamp("engines.thrust_factor", round(k0 + 0.02, 6))
    wind = 2.0 * KT_MPS
    return {
        "per_tonne": central({"mass.gross_kg": m - 1000.0}, {"mass.gross_kg": m + 1000.0}, 2.0),
        "per_degc": central({"weather.isa_dev_c": dev - 2.0}, {"weather.isa_dev_c": dev + 2.0}, 4.0)
        if base.weather.oat_c is None
        else central(
            {"weather.oat_c": base.weather.oat_c - 2.0},
            {"weather.oat_c": base.weather.oat_c + 2.0},
            4.0,
        ),
        "per_kt_headwind": central(
            {"weather.wind_speed_mps": wind, "weather.wind_from_deg": (hdg + 180.0) % 360.0},
            {"weather.wind_speed_mps": wind, "weather.wind_from_deg": hdg % 360.0},
            4.0,
        ),
        "per_pct_thrust": central(
            {"engines.thrust_factor": k_lo}, {"engines.thrust_factor": k_hi}, (k_hi - k_lo) * 100
        ),
        "note": "central differences around the nominal; all hold the crew's V-speeds of the "
        "nominal loading (the thrust scatter is not known to the crew)",
    }
