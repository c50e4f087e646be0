"""`python -m app campaign stats | series | list | export` and `report`: the statistical test
and the paper's series, stored in the results database, and their reports."""

from __future__ import annotations

import argparse
import json
import math
import secrets
import sys
from pathlib import Path
from typing import Any

from app.inputs import EXIT_BAD_INPUT, EXIT_OK, bad_input, build_scenario, floats
from dynamics.scenario_input import ScenarioError
from services.campaign import checked_options, tqdm_progress
from services.limits import SEED_MAX
from services.output import jsonable
from services.report import write_report, write_series_report
from services.results import ResultsDB
from services.series_campaign import (
    SeriesOptions,
    claim_lines,
    run_series_campaign,
    series_claims,
    series_table,
    write_series_plot,
)
from services.stats_campaign import StatsOptions, run_stats_campaign, sensitivity, stats_summary
from services.takeoff_run import effective_scenario

FLAGS = {
    "trials": "--trials",
    "mass_3sigma_pct": "--mass-3sigma-pct",
    "cg_3sigma_pct": "--cg-3sigma-pct",
    "dist": "--dist",
    "takeoff_data": "--takeoff-data",
}
"""The command line's names of the statistical test's options."""


def cmd_campaign_stats(args: argparse.Namespace) -> int:
    """The statistical test: random mass and CG, N trials, stored and resumable."""
    opt, problems = checked_options(
        StatsOptions,
        {k: getattr(args, k) for k in StatsOptions.model_fields},
        FLAGS,
    )
    if args.workers is not None and args.workers < 1:
        problems.append(f"--workers: {args.workers} (allowed: 1 or more)")
    if args.seed is not None and not 0 <= args.seed <= SEED_MAX:
        problems.append(f"--seed: {args.seed} (allowed: 0 to {SEED_MAX})")
    zi, zo = args.zone_inner_sigma, args.zone_outer_sigma
    if not (0.0 < zi < zo) or not math.isfinite(zo):
        problems.append(
            f"--zone-inner-sigma {zi}, --zone-outer-sigma {zo}: "
            "(allowed: 0 < inner < outer, in standard deviations)"
        )
    if problems or opt is None:
        return bad_input(problems)
    try:
        sc = build_scenario(args.scenario, args.set or [])
        effective_scenario(sc)  # its coefficients against the defaults file's correction
    except ScenarioError as exc:
        return bad_input(exc.problems)
    db = ResultsDB(Path(args.db))
    seed = args.seed
    if seed is None:
        seed = secrets.randbelow(2**31 - 1)
        print(f"campaign seed {seed} (drawn; give --seed {seed} to resume)", file=sys.stderr)
    progress = None if args.no_progress else tqdm_progress(opt.trials)
    try:
        camp = run_stats_campaign(
            sc,
            opt,
            db,
            seed=seed,
            workers=args.workers,
            progress=progress,
            dask_address=args.dask,
            keep_series=args.keep_series,
            on_note=_note,
        )
    except (RuntimeError, OSError) as exc:
        print(f"error: {exc}", file=sys.stderr)
        return EXIT_BAD_INPUT
    out = stats_summary(db, camp, zones=(args.zone_inner_sigma, args.zone_outer_sigma))
    out["db"] = str(args.db)
    if not args.no_sensitivity:
        out["sensitivity"] = sensitivity(sc, opt)
    if args.json:
        print(json.dumps(jsonable(out), allow_nan=False))
    else:
        print(f"campaign {camp.id} ({camp.scenario_name}, seed {camp.seed}) in {args.db}")
        print(f"  trials stored {out['stored']}, scored {out['scored']}, failed {out['failed']}")
        print(f"  outcomes {out['outcomes']}")
        if out["false_nogo"] is not None:
            print(
                f"  false NO-GO (before V1, the takeoff then cleared by 35 ft): {out['false_nogo']}"
            )
        print("  X_TVV error (predicted minus true decision point), bootstrap 95 % intervals:")
        units = {"mean": " m", "std": " m", "skewness": "", "kurtosis": ""}
        names = {"kurtosis": "excess kurtosis"}
        for k in ("mean", "std", "skewness", "kurtosis"):
            v = out[k]
            print(
                f"    {names.get(k, k):15s} {v['value']:9.3f}{units[k]:2s} "
                f"(95 % CI {v['ci_low']:.3f} to {v['ci_high']:.3f})"
            )
        if out["scored"] < 4:
            print("    (fewer than 4 scored trials: the moments and intervals are not defined)")
        se = out["kurtosis_se_normal"]
        if se is not None and math.isfinite(se):
            differs = out["kurtosis_differs_from_normal"]
            print(
                f"  this campaign's excess kurtosis "
                f"{'differs from' if differs else 'is not distinguishable from'} a normal "
                f"distribution's 0 (its 95 % interval {'excludes' if differs else 'includes'} 0; "
                f"a normal sample's standard error {se:.3f} at {out['scored']} trials)"
            )
        z = out["zones"]
        if z:
            print(f"  zones (sigma {z['sigma_bounds']}): counts {z['counts']}")
        print(f"  paper: {out['paper']['note']}")
        labels = {
            "per_tonne": "per tonne of mass",
            "per_degc": "per degC",
            "per_kt_headwind": "per kt of headwind",
            "per_pct_thrust": "per 1 % thrust",
        }
        for k, v in out.get("sensitivity", {}).items():
            if isinstance(v, dict):
                print(
                    f"  sensitivity {labels.get(k, k):19s} X_TVV {_signed(v['x_tvv_m'])} m, "
                    f"its error {_signed(v['tvv_error_m'])} m"
                )
    return EXIT_OK


def _note(text: str) -> None:
    print(f"note: {text}", file=sys.stderr)


def _signed(v: float | None) -> str:
    return "-" if v is None else f"{v:+.1f}"


def cmd_campaign_series(args: argparse.Namespace) -> int:
    """The paper's series of takeoffs over masses, obstacles and an early engine failure."""
    try:
        opt = SeriesOptions(
            masses=args.masses,
            heights_m=floats(args.heights, "--heights"),
            distances_m=floats(args.distances, "--distances"),
            failure=args.failure,
            failure_speed_kmh=args.failure_speed_kmh,
        )
        sc = build_scenario(args.scenario, args.set or [])
        effective_scenario(sc)  # its coefficients against the defaults file's correction
    except ScenarioError as exc:
        return bad_input(exc.problems)
    problems = opt.check()
    if problems:
        return bad_input(problems)
    db = ResultsDB(Path(args.db))
    progress = None if args.no_progress else tqdm_progress(0)  # the total comes with the run
    try:
        camp = run_series_campaign(
            sc,
            opt,
            db,
            workers=args.workers,
            progress=progress,
            dask_address=args.dask,
            keep_series=args.keep_series,
            on_note=_note,
        )
    except (RuntimeError, OSError) as exc:
        print(f"error: {exc}", file=sys.stderr)
        return EXIT_BAD_INPUT
    rows = series_table(db, camp)
    claims = series_claims(rows)
    if args.plot:
        write_series_plot(rows, args.plot)
    if args.json:
        print(
            json.dumps({"campaign": camp.id, "db": str(args.db), "points": rows, "claims": claims})
        )
    else:
        print(f"series {camp.id} ({camp.scenario_name}) in {args.db}: {len(rows)} points")
        print(
            f"{'mass t':>7} {'h m':>5} {'dist m':>7} {'fail':>5} {'X_TVV m':>8} {'X_V1 m':>7} {'lead m':>7} {'reserve m':>9}  outcome"
        )
        f = lambda v: "-" if v is None else f"{v:.0f}"  # noqa: E731
        for r in rows:
            print(
                f"{r['mass_kg'] / 1000:7.1f} {r['obstacle_height_m']:5.0f} {r['obstacle_distance_m']:7.0f} "
                f"{'yes' if r['engine_failed'] else 'no':>5} {f(r['x_tvv_m']):>8} {f(r['x_v1_m']):>7} "
                f"{f(r['lead_m']):>7} {f(r['runway_reserve_m']):>9}  {r['outcome'] or r['status']}"
            )
        for line in claim_lines(claims):
            print(line)
    return EXIT_OK


def cmd_campaign_list(args: argparse.Namespace) -> int:
    """The campaigns stored in a results database."""

    if not Path(args.db).exists():  # a read-only command creates no database
        rows: list[dict[str, Any]] = []
    else:
        rows = ResultsDB(Path(args.db)).campaigns()
    if args.json:
        print(json.dumps(rows))
    elif not rows:
        print(f"no campaigns in {args.db}")
    else:
        for r in rows:
            print(
                f"{r['id']}  {r['kind']:6s} {r['created_utc']}  {r['scenario']:28s} "
                f"seed {r['seed']:<11d} {r['done']}/{r['trials']} stored, {r['ok']} ok"
            )
    return EXIT_OK


def cmd_campaign_export(args: argparse.Namespace) -> int:
    """Export a campaign's trials to CSV with its provenance."""

    db = ResultsDB(Path(args.db))
    camp = db.campaign(args.campaign)
    if camp is None:
        return bad_input([f"campaign {args.campaign!r}: not in {args.db} (see `campaign list`)"])
    try:
        n = db.export(camp.id, Path(args.out))
    except ValueError as exc:
        return bad_input([str(exc)])
    print(f"{n} trials of {camp.id} written to {args.out}")
    return EXIT_OK


def cmd_report(args: argparse.Namespace) -> int:
    """A campaign's report: one self-contained HTML file with its plots and tables."""

    out = Path(args.out)
    if out.suffix.lower() not in (".html", ".htm"):
        return bad_input([f"--out: {args.out!r} (allowed: a .html file)"])
    if not out.parent.exists():
        return bad_input([f"--out: folder {str(out.parent)!r} does not exist"])
    db = ResultsDB(Path(args.db))
    camp = db.campaign(args.campaign)
    if camp is None:
        return bad_input([f"campaign {args.campaign!r}: not in {args.db} (see `campaign list`)"])
    if camp.kind == "series":
        write_series_report(db, camp, out)
    else:
        write_report(db, camp, stats_summary(db, camp), out)
    print(f"report of {camp.id} ({camp.kind}) written to {out}")
    return EXIT_OK
