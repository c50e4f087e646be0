"""Statistical campaigns (the paper's Monte Carlo test of the prediction), stored and resumable.

A campaign is a scenario, its options and a seed. Trial i draws its random inputs from its
own generator, seeded by (seed, i): the draws do not depend on which worker runs it, in
what order, or whether the campaign was interrupted. The results go to the results
database one row per trial; the same campaign started again runs only the missing trials.

Takeoff data: by default the crew's V-speeds are those of the nominal loading (the data card
of the nominal scenario, computed once); the random mass and CG are what the aircraft really
weighs, unknown to the crew. `takeoff_data = "actual"` gives each trial its own card
(about 0.4 s more per trial).
"""

from __future__ import annotations

import hashlib
import json
import math
import os
import secrets
import sys
import time
from collections.abc import Callable
from concurrent.futures import FIRST_COMPLETED, Future, ProcessPoolExecutor, wait
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any, Literal

import numpy as np

from app.output import parquet_bytes, write_file_atomic
from app.provenance import code_version
from app.results import Campaign, ResultsDB, utc_now
from dynamics.scenario import Scenario, derive, scenario_from_dict

OUTPUT_KEYS = (
    "outcome",
    "outcome_reason",
    "x_tvv_m",
    "x_dp_true_m",
    "tvv_error_m",
    "tvv_scored",
    "possible_from_start",
    "x_v1_m",
    "x_vr_m",
    "lead_m",
    "runway_reserve_m",
    "obstacle_clearance_m",
    "d_v1_error_at_tvv_m",
    "d_vr_error_at_tvv_m",
    "d_v1_error_rms_m",
    "d_vr_error_rms_m",
    "cg_mac",
)
"""The summary figures stored per trial."""
FAILED_OUTCOMES = ("diverged",)


@dataclass(frozen=True)
class StatsOptions:
    """The statistical test's options (the paper's by default)."""

    trials: int = 1000
    mass_3sigma_pct: float = 5.0
    cg_3sigma_pct: float = 10.0
    dist: Literal["normal", "uniform"] = "normal"
    takeoff_data: Literal["nominal", "actual"] = "nominal"

    def check(self) -> list[str]:
        """Messages for options out of range (field, value, allowed)."""
        out = []
        if not 1 <= self.trials <= 1_000_000:
            out.append(f"--trials: {self.trials} (allowed: 1 to 1000000)")
        for name, v, hi in (
            ("--mass-3sigma-pct", self.mass_3sigma_pct, 30.0),
            ("--cg-3sigma-pct", self.cg_3sigma_pct, 60.0),
        ):
            if not (0.0 <= v <= hi) or math.isnan(v):
                out.append(f"{name}: {v} (allowed: 0 to {hi})")
        return out


def campaign_id(sc: Scenario, options: dict[str, Any], seed: int, kind: str) -> str:
    """The key of a campaign: its kind, scenario, options and seed."""
    blob = json.dumps(
        {"kind": kind, "scenario": sc.content_hash(), "options": options, "seed": seed},
        sort_keys=True,
    )
    return hashlib.sha256(blob.encode()).hexdigest()[:16]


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
            out["weather.oat_c"] = round(min(55.0, max(-60.0, w.oat_c + d)), 4)
        else:
            out["weather.isa_dev_c"] = round(min(40.0, max(-60.0, w.isa_dev_c + d)), 4)
    if r.wind_mps is not None:
        d = _draw(rng, r.wind_mps.sigma, r.wind_mps.kind)
        out["weather.wind_speed_mps"] = round(min(30.0, max(0.0, w.wind_speed_mps + d)), 4)
    if r.wind_direction_deg is not None:
        d = _draw(rng, r.wind_direction_deg.sigma, r.wind_direction_deg.kind)
        out["weather.wind_from_deg"] = round((w.wind_from_deg + d) % 360.0, 4)
    if r.friction_pct is not None:
        d = _draw(rng, r.friction_pct.sigma, r.friction_pct.kind)
        out["airfield.friction_factor"] = round(
            min(2.0, max(0.3, a.friction_factor * (1.0 + d / 100.0))), 6
        )
    # the sensor draws its bias per run and its noise per sample from the trial's seed
    sensor_kinds = set()
    if r.nx_bias_mg is not None:
        out["prediction.sensor_bias_mg"] = r.nx_bias_mg.sigma
        sensor_kinds.add(r.nx_bias_mg.kind)
    if r.nx_noise_mg is not None:
        out["prediction.sensor_noise_mg"] = r.nx_noise_mg.sigma
        sensor_kinds.add(r.nx_noise_mg.kind)
    if sensor_kinds:  # one distribution for the sensor (the table refuses two different kinds)
        out["prediction.sensor_dist"] = sensor_kinds.pop()
    # drawn after the factors above, so adding them leaves earlier campaigns' draws unchanged
    if r.thrust_pct is not None:
        d = _draw(rng, r.thrust_pct.sigma, r.thrust_pct.kind)
        out["engines.thrust_factor"] = round(
            min(1.15, max(0.8, nominal.engines.thrust_factor * (1.0 + d / 100.0))), 6
        )
    if r.gust_mps is not None:  # the level is the gust's sigma; each trial its own history
        out["weather.gust_mps"] = r.gust_mps.sigma
        out["weather.gust_dist"] = r.gust_mps.kind
        out["weather.turbulence_seed"] = int(rng.integers(0, 2**31 - 1))
    return out


def run_trial(
    scenario_json: str, changes: dict[str, Any], keep_series: bool = False
) -> dict[str, Any]:
    """One trial in a worker: its status, reason and the stored figures (never raises);
    with keep_series also its time series as Parquet bytes (written by the one DB writer)."""
    from app.runner import run_scenario

    t0 = time.perf_counter()
    try:
        sc = derive(scenario_from_dict(json.loads(scenario_json)), changes)
        res = run_scenario(sc)
        s = res.summary
        status = "diverged" if s["outcome"] in FAILED_OUTCOMES else "ok"
        out = {
            "status": status,
            "reason": s["outcome_reason"] if status != "ok" else "",
            "outputs": {k: s.get(k) for k in OUTPUT_KEYS},
            "wall_s": time.perf_counter() - t0,
        }
        if keep_series:
            out["series_parquet"] = parquet_bytes(res.series, {"scenario_hash": sc.content_hash()})
        return out
    except Exception as exc:  # recorded with its reason; the campaign goes on
        return {
            "status": "error",
            "reason": f"{type(exc).__name__}: {exc}",
            "outputs": {},
            "wall_s": time.perf_counter() - t0,
        }


def series_dir(db_path: Path, campaign_id: str) -> Path:
    """Where a campaign's per-trial time series are kept: beside the database file."""
    return db_path.parent / f"{db_path.stem}.series" / campaign_id


def series_file(db_path: Path, campaign_id: str, idx: int) -> Path:
    """The Parquet file of trial idx's time series."""
    return series_dir(db_path, campaign_id) / f"{idx:06d}.parquet"


def read_trial_series(db_path: Path, campaign_id: str, idx: int) -> dict[str, np.ndarray] | None:
    """Trial idx's stored time series (SI columns), or None when it was not kept."""
    import pyarrow.parquet as pq

    path = series_file(db_path, campaign_id, idx)
    if not path.exists():
        return None
    t = pq.read_table(path)
    return {name: t.column(name).to_numpy() for name in t.column_names}


def trial_scenario(nominal: Scenario, opt: StatsOptions) -> Scenario:
    """The scenario every trial derives from: the nominal, with the crew's takeoff data fixed."""
    if opt.takeoff_data == "actual":
        return nominal
    from app.runner import effective_scenario
    from dynamics.takeoff import TakeoffSim

    sim = TakeoffSim(effective_scenario(nominal))  # the nominal card, once
    sp = sim.speeds
    return derive(
        nominal,
        {
            "procedure.v1_kmh": round(sp.v1_mps * 3.6, 6),
            "procedure.vr_kmh": round(sp.vr_mps * 3.6, 6),
            "procedure.v2_kmh": round(sp.v2_mps * 3.6, 6),
        },
    )


Progress = Callable[[int, int], None]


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
) -> Campaign:
    """Run (or resume) a statistical campaign to its last trial; returns its header.

    stop_after: record at most that many new trials, then return (tests of resumption);
    keep_series: keep each trial's time series as Parquet beside the database.
    """
    seed = secrets.randbelow(2**31 - 1) if seed is None else seed
    if dask_address is not None:
        check_dask(dask_address)  # an unreachable cluster leaves no empty campaign behind
    options = asdict(opt)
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


def execute(
    camp: Campaign,
    db: ResultsDB,
    draw: Callable[[int], dict[str, Any]],
    workers: int | None = None,
    progress: Progress | None = None,
    stop_after: int | None = None,
    dask_address: str | None = None,
    keep_series: bool = False,
) -> Campaign:
    """Run a stored campaign's missing trials (local processes, or a Dask cluster) and record
    each as it comes back; draw(i) gives trial i's scenario changes (with its sim.seed).
    With keep_series each trial's time series is written beside the database before its row
    (a trial killed between the two is run again and its file replaced)."""
    have = db.done_indices(camp.id)
    todo = [i for i in range(camp.trials) if i not in have]
    done = camp.trials - len(todo)
    if stop_after is not None:
        todo = todo[:stop_after]
    if progress:
        progress(done, camp.trials)
    if not todo:
        return camp
    n_workers = max(1, workers or os.cpu_count() or 1)
    draws = {i: draw(i) for i in todo}

    def store(i: int, res: dict[str, Any]) -> None:
        nonlocal done
        blob = res.pop("series_parquet", None)
        if blob is not None:
            path = series_file(db.path, camp.id, i)
            path.parent.mkdir(parents=True, exist_ok=True)
            write_file_atomic(path, blob)
            res["outputs"]["series_file"] = str(path.relative_to(db.path.parent))
        row = {"seed": draws[i].get("sim.seed", 0), "inputs": draws[i], **res}
        if db.record(camp, i, row):
            done += 1
        if progress:
            progress(done, camp.trials)

    if dask_address is not None:
        _run_on_dask(dask_address, camp.scenario_json, todo, draws, store, keep_series)
        return camp
    if n_workers == 1:
        for i in todo:
            store(i, run_trial(camp.scenario_json, draws[i], keep_series))
        return camp
    with ProcessPoolExecutor(max_workers=n_workers) as ex:
        pending: dict[Future[dict[str, Any]], int] = {}
        it = iter(todo)
        for i in it:  # keep every worker busy with a small queue, no more
            pending[ex.submit(run_trial, camp.scenario_json, draws[i], keep_series)] = i
            if len(pending) >= 2 * n_workers:
                break
        while pending:
            finished, _ = wait(pending, return_when=FIRST_COMPLETED)
            for fut in finished:
                i = pending.pop(fut)
                store(i, fut.result())
                nxt = next(it, None)
                if nxt is not None:
                    pending[ex.submit(run_trial, camp.scenario_json, draws[nxt], keep_series)] = nxt
    return camp


def check_dask(address: str, timeout_s: float = 30.0) -> None:
    """Raise RuntimeError naming the address when no Dask scheduler answers there."""
    try:
        from distributed import Client
    except ImportError as exc:  # pragma: no cover - the message is the point
        raise RuntimeError(
            "--dask needs dask.distributed: pip install 'dask[distributed]'"
        ) from exc
    try:
        with Client(address, timeout=timeout_s):
            pass
    except (OSError, TimeoutError) as exc:
        raise RuntimeError(f"--dask {address}: no scheduler answers ({exc})") from None


def _run_on_dask(
    address: str,
    scenario_json: str,
    todo: list[int],
    draws: dict[int, dict[str, Any]],
    store: Callable[[int, dict[str, Any]], None],
    keep_series: bool = False,
) -> None:
    """Send the trials to a Dask cluster (dask.distributed), a bounded window at a time; the
    results come back to this process, the one writer of the database."""
    try:
        from distributed import Client, as_completed
    except ImportError as exc:  # pragma: no cover - the message is the point
        raise RuntimeError(
            "--dask needs dask.distributed: pip install 'dask[distributed]'"
        ) from exc
    with Client(address) as client:
        window = max(2, 2 * sum(client.nthreads().values()))
        it = iter(todo)
        first = [next(it) for _ in range(min(window, len(todo)))]
        futs = {
            client.submit(run_trial, scenario_json, draws[i], keep_series, pure=False): i
            for i in first
        }
        ac = as_completed(list(futs))
        for fut in ac:
            i = futs.pop(fut)
            store(i, fut.result())
            nxt = next(it, None)
            if nxt is not None:
                f2 = client.submit(run_trial, scenario_json, draws[nxt], keep_series, pure=False)
                futs[f2] = nxt
                ac.add(f2)


def stats_summary(
    db: ResultsDB, camp: Campaign, zones: tuple[float, float] = (1.0, 2.0), boot: int = 2000
) -> dict[str, Any]:
    """The statistical module's summary of a campaign's stored trials."""
    from predictors.statistics import describe, kurtosis_standard_error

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
    k = d["kurtosis"]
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
        "kurtosis_differs_from_normal": bool(
            math.isfinite(k["value"]) and math.isfinite(se) and abs(k["value"]) > 1.96 * se
        ),
        "histogram": d["histogram"],
        "kde": d["kde"],
        "cdf": d["cdf"],
        "zones": d["zones"],
        "d_v1_error_at_tvv_m": d["d_v1_error_at_tvv_m"],
        "d_vr_error_at_tvv_m": d["d_vr_error_at_tvv_m"],
    }


def tqdm_progress(total_hint: int) -> Progress:
    """A terminal progress bar (trials per second, time left) on stderr."""
    from tqdm import tqdm

    bar = tqdm(total=total_hint, unit="trial", file=sys.stderr, dynamic_ncols=True)

    def update(done: int, total: int) -> None:
        bar.total = total
        bar.n = done
        bar.refresh()
        if done >= total:
            bar.close()

    return update


def sensitivity(nominal: Scenario, opt: StatsOptions | None = None) -> dict[str, Any]:
    """Change of X_TVV and of its error (m) per tonne, per degC, per kt of headwind and per 1 %
    thrust (central differences around the nominal, the crew's takeoff data held as in the
    campaign)."""
    from app.runner import run_scenario
    from dynamics.units import KT_MPS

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
    k_lo, k_hi = max(0.8, round(k0 - 0.02, 6)), min(1.15, round(k0 + 0.02, 6))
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
        if not self.heights_m or any(not 0.0 <= h <= 300.0 for h in self.heights_m):
            out.append(f"--heights: {list(self.heights_m)} (allowed: 0 to 300 m each)")
        if not self.distances_m or any(not 0.0 <= d <= 10_000.0 for d in self.distances_m):
            out.append(f"--distances: {list(self.distances_m)} (allowed: 0 to 10000 m each)")
        if not 30.0 <= self.failure_speed_kmh <= 300.0:
            out.append(f"--failure-speed-kmh: {self.failure_speed_kmh} (allowed: 30 to 300)")
        return out


def series_points(nominal: Scenario, opt: SeriesOptions) -> list[dict[str, Any]]:
    """The grid, in a fixed order: scenario changes of each point (masses lightest to maximum)."""
    from dynamics.catalog import aircraft_type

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
) -> Campaign:
    """Run (or resume) the series; each point with its own takeoff data (the crew's card)."""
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
    import plotly.graph_objects as go
    from plotly.subplots import make_subplots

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
