"""The command line: run, schema, list, bench."""

from __future__ import annotations

import argparse
import json
import math
import sys
import traceback
from pathlib import Path
from typing import Any

from dynamics.scenario import (
    Scenario,
    ScenarioError,
    apply_overrides,
    load_scenario_dict,
    scenario_from_dict,
)

ROOT = Path(__file__).resolve().parent.parent
SCENARIOS_DIR = ROOT / "scenarios"

EXIT_OK, EXIT_INTERNAL, EXIT_BAD_INPUT = 0, 1, 2


def resolve_scenario_path(ref: str) -> Path:
    """A scenario reference: a file path, or a name in scenarios/ (with or without .toml)."""
    p = Path(ref)
    if p.exists():
        return p
    for cand in (SCENARIOS_DIR / ref, SCENARIOS_DIR / f"{ref}.toml"):
        if cand.resolve().is_relative_to(SCENARIOS_DIR.resolve()) and cand.is_file():
            return cand
    if "/" not in ref and "\\" not in ref and ".." not in ref:
        for cand in sorted(SCENARIOS_DIR.glob(f"*/{ref.removesuffix('.toml')}.toml")):
            return cand
    raise ScenarioError(
        [f"scenario {ref!r}: no such file, and no scenario of that name in {SCENARIOS_DIR}"]
    )


def build_scenario(ref: str | None, overrides: list[str]) -> Scenario:
    """The scenario to run: a file (or the embedded defaults) with --set overrides applied."""
    data: dict[str, Any] = {}
    if ref is not None:
        path = resolve_scenario_path(ref)
        data = load_scenario_dict(path)
    return scenario_from_dict(apply_overrides(data, overrides))


def _bad_input(problems: list[str]) -> int:
    for p in problems:
        print(f"error: {p}", file=sys.stderr)
    return EXIT_BAD_INPUT


def cmd_run(args: argparse.Namespace) -> int:
    """Run one takeoff headless and print its summary."""
    from app.output import OutputError, check_out_path, write_series
    from app.provenance import code_version
    from app.runner import assess, effective_scenario, monitor_config
    from dynamics.takeoff import TakeoffSim

    try:
        sc = effective_scenario(build_scenario(args.scenario, args.set or []))
        if args.out:
            check_out_path(Path(args.out))
        from predictors.correction import full_coefficients

        cfg = monitor_config(sc)
        full_coefficients(cfg.correction, cfg.coefficients)
        sim = TakeoffSim(sc)
    except ScenarioError as exc:
        return _bad_input(exc.problems)
    except OutputError as exc:
        return _bad_input([str(exc)])
    except ValueError as exc:  # e.g. a CG the loading cannot reach
        return _bad_input([str(exc)])
    sim.run()
    res = assess(sim)
    summary = res.summary
    summary["code_version"] = code_version()
    summary["seed"] = sc.sim.seed
    if args.out:
        prov = {
            "code_version": code_version(),
            "scenario": sc.name,
            "scenario_hash": sc.content_hash(),
            "seed": sc.sim.seed,
            "units": "SI; column suffixes give units (_m, _mps, _deg, _n, _s); nx in g",
            "phase_codes": "0 hold, 1 roll, 2 rotate, 3 airborne, 4 reject, 5 stopped",
            "advisory_codes": "0 not judging, 1 GO, 2 NO-GO, 3 GO past V1, 4 GO past V1 energy short, 5 NO-GO acceleration below the card",
        }
        write_series(Path(args.out), res.series, prov)
    if args.json:
        print(json.dumps(summary))
    else:
        print(format_summary(summary))
    return EXIT_OK


def format_summary(s: dict[str, Any]) -> str:
    """A human summary: knots and feet beside SI, as a pilot reads them."""
    kt = 1.0 / 0.514444

    def sp(k: str) -> str:
        v = s.get(k)
        return "-" if v is None else f"{v:.1f} m/s = {v * kt:.0f} kt = {v * 3.6:.0f} km/h"

    def d(k: str) -> str:
        v = s.get(k)
        return "-" if v is None else f"{v:.0f} m"

    lines = [
        f"scenario {s['scenario']} ({s['aircraft']}, {s['mass_kg'] / 1000:.1f} t, CG {s['cg_mac']:.3f} MAC"
        + (", OVER MTOW" if s["over_mtow"] else "")
        + f", flaps {s['flaps_deg']:g}, thrust {100 * s['thrust_fraction']:.0f} %)",
        f"outcome: {s['outcome']}  ({s['outcome_reason']})",
        *(
            f"engine failure at {e['x_m']:.0f} m from brake release, CAS {e['cas_mps']:.1f} m/s "
            f"= {e['cas_mps'] * kt:.0f} kt, t {e['t_s']:.1f} s"
            for e in s.get("events") or []
            if e.get("name") == "engine_failure"
        ),
        f"V1 {sp('v1_mps')}   VR {sp('vr_mps')}   V2 {sp('v2_mps')}  (CAS)",
        f"X_V1 {d('x_v1_m')}  X_VR {d('x_vr_m')}  lift-off {d('x_liftoff_m')} at {sp('v_liftoff_mps')}",
        f"35 ft at {d('x_35ft_m')}  obstacle at {d('x_obstacle_m')} from brake release, clearance {d('obstacle_clearance_m')}"
        + (" (below its top)" if (s.get("obstacle_clearance_m") or 0.0) < 0 else ""),
        f"energy point (truth) {d('x_energy_m')}  min speed after 35 ft {sp('min_speed_after_35ft_mps')}",
        f"monitor ({s.get('correction')}): X_TVV {d('x_tvv_m')}"
        + (" (possible from the start)" if s.get("possible_from_start") else "")
        + f"  true decision point {d('x_dp_true_m')}  error {d('tvv_error_m')}"
        + f"  lead {d('lead_m')} (true {d('lead_true_m')})  reserve at X_TVV {d('runway_reserve_m')}",
        f"advisory at V1: {s.get('advisory_at_v1') or '-'}  stop margin at V1 {d('stop_margin_at_v1_m')}"
        + (
            f"  first NO-GO at {d('first_nogo_x_m')}" if s.get("first_nogo_x_m") is not None else ""
        ),
        f"sim {s['sim_time_s']:.1f} s in {s['wall_time_s']:.2f} s wall, {s['steps']} steps",
    ]
    return "\n".join(lines)


def cmd_schema(args: argparse.Namespace) -> int:
    """Print the scenario JSON Schema."""
    print(json.dumps(Scenario.model_json_schema(), indent=2))
    return EXIT_OK


def cmd_check(args: argparse.Namespace) -> int:
    """Run every scenario under the paths and hold it to its [expect] table; 1 if any fails."""
    import os
    import time

    from app.check import CheckUsageError, discover, run_checks, write_junit

    jobs = args.jobs if args.jobs is not None else (os.cpu_count() or 1)
    if jobs < 1:
        return _bad_input([f"--jobs: {jobs} (allowed: 1 or more)"])
    here = Path.cwd()
    default = SCENARIOS_DIR.relative_to(here) if SCENARIOS_DIR.is_relative_to(here) else None

    def as_path(ref: str) -> Path:  # a path, or a scenario's name as `run` takes it
        if Path(ref).exists():
            return Path(ref)
        try:
            return resolve_scenario_path(ref)
        except ScenarioError:
            return Path(ref)  # discover() reports it missing

    paths = [as_path(p) for p in args.paths] if args.paths else [default or SCENARIOS_DIR]
    try:  # the operator's git-ignored folder is checked only when named
        files = discover(paths, skip_dirs=[USER_SCENARIOS_DIR])
    except CheckUsageError as exc:
        return _bad_input([str(exc)])
    if args.junit and Path(args.junit).is_dir():
        return _bad_input([f"--junit: {args.junit!r} is a folder (allowed: a file name)"])
    if args.junit:  # found out before the runs, not after them
        parent = Path(args.junit).parent
        try:
            parent.mkdir(parents=True, exist_ok=True)  # CI's artifacts folder, made on demand
        except OSError as exc:
            return _bad_input([f"--junit: cannot make its folder {str(parent)!r} ({exc.strerror})"])
        if not os.access(parent, os.W_OK):
            return _bad_input([f"--junit: folder {str(parent)!r} is not writable"])
    t0 = time.perf_counter()
    results = run_checks(files, jobs, report=lambda r: print(r.line(), flush=True))
    total_s = time.perf_counter() - t0
    n, n_fail = len(results), sum(not r.passed for r in results)
    procs = min(jobs, n)
    print(
        f"{n} scenario{'s' * (n != 1)}: {n - n_fail} passed, {n_fail} failed "
        f"({total_s:.1f} s, {procs} process{'es' * (procs != 1)})"
    )
    if args.junit:
        write_junit(results, Path(args.junit), total_s)
    return EXIT_INTERNAL if n_fail else EXIT_OK


def cmd_list(args: argparse.Namespace) -> int:
    """List the aircraft types and the shipped scenarios."""
    from dynamics.catalog import aircraft_type, known_aircraft

    print("aircraft:")
    for n in known_aircraft():
        at = aircraft_type(n)
        print(
            f"  {n:10s} {at.title} (MTOW {at.mtow_kg / 1000:.1f} t, takeoff flaps {at.takeoff_flaps_deg:g})"
        )
    print("scenarios:")
    for p in sorted(SCENARIOS_DIR.glob("*.toml")):
        print(f"  {p.stem}")
    for sub in sorted(q for q in SCENARIOS_DIR.iterdir() if q.is_dir()):
        names = sorted(p.stem for p in sub.glob("*.toml"))
        if names:
            print(f"  {sub.name}/: {', '.join(names)}")
    return EXIT_OK


def cmd_bench(args: argparse.Namespace) -> int:
    """Benchmark the stand against a bare JSBSim loop, and the browser's cost to the session."""
    from app.bench import browser_figures, run_bench

    try:
        sc = build_scenario(args.scenario, args.set or [])
    except ScenarioError as exc:
        return _bad_input(exc.problems)
    if args.browser_seconds <= 0:
        return _bad_input([f"--browser-seconds: {args.browser_seconds} (allowed: above 0)"])
    out = run_bench(sc, repeats=args.repeats)
    if args.campaign_trials:
        from app.bench import campaign_bench

        out.update(campaign_bench(sc, trials_per_core=args.campaign_trials))
    out.update(
        browser_figures(
            sc, out["realtime_factor"], skip=args.no_browser, seconds=args.browser_seconds
        )
    )
    if args.json:
        print(json.dumps(out))
    else:
        for k, v in out.items():
            print(f"{k:32s} {v}")
    return EXIT_OK


def _scenarios(refs: list[str], overrides: list[str]) -> list[Scenario]:
    out = []
    for ref in refs:
        p = Path(ref)
        files = sorted(p.glob("*.toml")) if p.is_dir() else [resolve_scenario_path(ref)]
        for f in files:
            data = load_scenario_dict(f)
            out.append(scenario_from_dict(apply_overrides(data, overrides)))
    return out


def _fit_and_holdout(args: argparse.Namespace) -> tuple[list[Scenario], list[Scenario]]:
    """The scenarios to fit (tune) on and the held-out ones, --set applied to both."""
    return _scenarios(args.scenarios, args.set or []), _scenarios(
        args.holdout or [], args.set or []
    )


def cmd_calibrate(args: argparse.Namespace) -> int:
    """Fit the corrections on runs, report fit and held-out errors, optionally store them."""
    from app.calibrate import KINDS_ALL, calibrate
    from app.defaults import write_prediction_defaults

    try:
        fit_sc, hold_sc = _fit_and_holdout(args)
    except ScenarioError as exc:
        return _bad_input(exc.problems)
    kinds = KINDS_ALL if args.correction == "all" else [args.correction]
    try:
        groups = calibrate(fit_sc, hold_sc, kinds, workers=args.workers)
    except ValueError as exc:
        return _bad_input([str(exc)])
    if args.write:
        for g in groups:
            best = next(c for c in g["corrections"] if c["correction"] == g["best"])
            note = (
                f"fitted on {len(g['runs'])} runs; held-out ({best['held_out_kind']}) "
                f"rms {best['held_out']['rms_m']} m, max {best['held_out']['max_abs_m']} m"
            )
            write_prediction_defaults(
                g["aircraft"], g["style"], g["best"], g["best_coefficients"], note
            )
    if args.json:
        print(
            json.dumps([{k: v for k, v in g.items() if k != "best_coefficients"} for g in groups])
        )
        return EXIT_OK
    for g in groups:
        print(
            f"{g['aircraft']} / {g['style']}: {len(g['runs'])} fitting runs, held out: {g['held_out_runs'] or 'leave-one-out'}"
        )
        print(
            f"  {'correction':10s} {'defaults rms':>12s} {'fit rms':>9s} {'fit max':>9s} {'held rms':>9s} {'held max':>9s}  coefficients"
        )
        for c in g["corrections"]:
            f, h, b = c["fit"], c["held_out"], c["before_defaults"]
            print(
                f"  {c['correction']:10s} {b['rms_m']!s:>12s} {f['rms_m']!s:>9s} {f['max_abs_m']!s:>9s} "
                f"{h['rms_m']!s:>9s} {h['max_abs_m']!s:>9s}  {c['coefficients']}"
            )
        print(
            f"  best on held-out runs: {g['best']}"
            + ("  (written to the defaults file)" if args.write else "")
        )
    return EXIT_OK


def cmd_table1(args: argparse.Namespace) -> int:
    """Rerun the paper's Table 1 on our model."""
    from app.calibrate import table1

    refs = [f"table1_{m:03d}t_{s}" for m in (70, 90, 105) for s in ("comfortable", "energetic")]
    try:
        scs = _scenarios(refs, args.set or [])
    except ScenarioError as exc:
        return _bad_input(exc.problems)
    rows = table1(scs)
    if args.json:
        print(json.dumps(rows))
        return EXIT_OK
    f = lambda v: "-" if v is None else f"{v:8.1f}"  # noqa: E731
    print(
        "Paper's Table 1 on our model (obstacle 100 m at 1000 m past the end of an assumed 3000 m runway)"
    )
    print(
        f"{'mass':>5s} {'style':12s} {'X_V1':>8s} {'X_TVV':>8s} {'X_dp true':>9s} {'lead':>8s} {'lead true':>9s} {'error':>8s} |"
        f" {'paper X_V1':>10s} {'X_TVV':>8s} {'lead':>8s} {'error':>7s}"
    )
    for r in rows:
        p = r["paper"] or {}
        note = " (possible from the start: not scored)" if r["truth_possible_from_start"] else ""
        print(
            f"{r['mass_t']:5d} {r['style']:12s} {f(r['x_v1_m'])} {f(r['x_tvv_m'])} {f(r['x_dp_true_m']):>9s} "
            f"{f(r['lead_m'])} {f(r['lead_true_m']):>9s} {f(r['error_m'])} | {f(p.get('x_v1_m')):>10s} "
            f"{f(p.get('x_tvv_m'))} {f(p.get('lead_m'))} {f(p.get('error_m')):>7s}{note}"
        )
    return EXIT_OK


def cmd_transients(args: argparse.Namespace) -> int:
    """The paper's Fig. 4: airborne transients at 70, 90 and 105 t, with figures of merit."""
    from concurrent.futures import ProcessPoolExecutor

    from app.energy import fly, write_plot

    refs = [f"table1_{m:03d}t_{args.style}" for m in (70, 90, 105)]
    try:
        scs = _scenarios(refs, args.set or [])
    except ScenarioError as exc:
        return _bad_input(exc.problems)
    if args.plot:
        pp = Path(args.plot)
        if pp.suffix.lower() not in (".html", ".htm") or not pp.parent.exists() or pp.is_dir():
            return _bad_input([f"--plot {pp}: give an .html file in an existing folder"])
    with ProcessPoolExecutor() as ex:
        flown = list(ex.map(fly, scs))
    if args.plot:
        write_plot(flown, args.plot)
    if args.json:
        print(json.dumps([{k: v for k, v in f.items() if k != "trace"} for f in flown]))
        return EXIT_OK
    cols = [
        ("mass_t", "mass t"),
        ("obstacle_clearance_m", "clear m"),
        ("min_speed_margin_over_v2_mps", "V-V2 min"),
        ("altitude_overshoot_pct", "h over %"),
        ("altitude_overshoots", "h overs"),
        ("speed_overshoot_mps", "V over"),
        ("speed_overshoots", "V overs"),
        ("settling_time_s", "settle s"),
        ("throttle_activity_per_s", "thr act"),
        ("pitch_activity_dps", "pitch act"),
    ]
    print(f"Airborne transients, {args.style}, obstacle 100 m at 1000 m past the runway end")
    print(" ".join(f"{h:>9s}" for _, h in cols))
    for f in flown:
        print(
            " ".join(
                f"{'-' if f.get(k) is None else f'{f[k]:.2f}' if isinstance(f[k], float) else str(f[k]):>9s}"
                for k, _ in cols
            )
        )
    if args.plot:
        print(f"plot: {args.plot}")
    return EXIT_OK


def cmd_tune_energy(args: argparse.Namespace) -> int:
    """Search the optimal Kh, Kv and the other gains of the energy control law."""
    from app.defaults import write_energy_defaults
    from app.energy import tune

    try:
        tune_sc, hold_sc = _fit_and_holdout(args)
    except ScenarioError as exc:
        return _bad_input(exc.problems)
    groups = {(s.aircraft, s.procedure.style) for s in tune_sc}
    results = []
    for aircraft, style in sorted(groups):
        ts = [s for s in tune_sc if (s.aircraft, s.procedure.style) == (aircraft, style)]
        hs = [s for s in hold_sc if (s.aircraft, s.procedure.style) == (aircraft, style)]
        r = tune(ts, hs, max_evals=args.max_evals)
        r.update(
            {"aircraft": aircraft, "style": style, "tuning_runs": len(ts), "held_out_runs": len(hs)}
        )
        better = r.get("cost_held_out_optimum", r["cost_tuning_optimum"]) < r.get(
            "cost_held_out_defaults", r["cost_tuning_defaults"]
        )
        r["written"] = bool(args.write and better)
        if r["written"]:
            note = f"tuned on {len(ts)} runs; cost held out {r.get('cost_held_out_optimum')} (defaults {r.get('cost_held_out_defaults')})"
            write_energy_defaults(aircraft, style, r["optimum"], note)
        results.append(r)
    if args.json:
        print(json.dumps(results))
        return EXIT_OK
    for r in results:
        print(
            f"{r['aircraft']} / {r['style']}: {r['tuning_runs']} tuning runs, {r['held_out_runs']} held out, {r['evaluations']} evaluations"
        )
        print(f"  optimum  {r['optimum']}")
        print(f"  defaults {r['defaults']}")
        print(
            f"  cost on tuning runs: optimum {r['cost_tuning_optimum']}, defaults {r['cost_tuning_defaults']}"
        )
        if "cost_held_out_optimum" in r:
            print(
                f"  cost on held-out runs: optimum {r['cost_held_out_optimum']}, defaults {r['cost_held_out_defaults']}"
            )
        print(
            "  written to the defaults file"
            if r["written"]
            else "  not written" + (" (not better held out)" if args.write else "")
        )
    return EXIT_OK


DEFAULT_DB = ROOT / "results" / "stand.sqlite"
"""The results database unless --db names another (not tracked by git)."""


def cmd_campaign_stats(args: argparse.Namespace) -> int:
    """The statistical test: random mass and CG, N trials, stored and resumable."""
    from app.campaign import StatsOptions, run_stats_campaign, stats_summary, tqdm_progress
    from app.results import ResultsDB

    opt = StatsOptions(
        trials=args.trials,
        mass_3sigma_pct=args.mass_3sigma_pct,
        cg_3sigma_pct=args.cg_3sigma_pct,
        dist=args.dist,
        takeoff_data=args.takeoff_data,
    )
    problems = opt.check()
    if args.workers is not None and args.workers < 1:
        problems.append(f"--workers: {args.workers} (allowed: 1 or more)")
    if args.seed is not None and not 0 <= args.seed < 2**31 - 1:
        problems.append(f"--seed: {args.seed} (allowed: 0 to {2**31 - 2})")
    zi, zo = args.zone_inner_sigma, args.zone_outer_sigma
    if not (0.0 < zi < zo) or not math.isfinite(zo):
        problems.append(
            f"--zone-inner-sigma {zi}, --zone-outer-sigma {zo}: "
            "(allowed: 0 < inner < outer, in standard deviations)"
        )
    if problems:
        return _bad_input(problems)
    try:
        sc = build_scenario(args.scenario, args.set or [])
    except ScenarioError as exc:
        return _bad_input(exc.problems)
    db = ResultsDB(Path(args.db))
    seed = args.seed
    if seed is None:
        import secrets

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
        )
    except (RuntimeError, OSError) as exc:
        print(f"error: {exc}", file=sys.stderr)
        return EXIT_BAD_INPUT
    out = stats_summary(db, camp, zones=(args.zone_inner_sigma, args.zone_outer_sigma))
    out["db"] = str(args.db)
    if not args.no_sensitivity:
        from app.campaign import sensitivity

        out["sensitivity"] = sensitivity(sc, opt)
    if args.json:
        print(json.dumps(json_safe(out), allow_nan=False))
    else:
        print(f"campaign {camp.id} ({camp.scenario_name}, seed {camp.seed}) in {args.db}")
        print(f"  trials stored {out['stored']}, scored {out['scored']}, failed {out['failed']}")
        print(f"  outcomes {out['outcomes']}")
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
            differs = "differs" if out["kurtosis_differs_from_normal"] else "does not differ"
            print(
                f"  this campaign's excess kurtosis {differs} from a normal sample's "
                f"(its standard error {se:.3f} at {out['scored']} trials)"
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


def _signed(v: float | None) -> str:
    return "-" if v is None else f"{v:+.1f}"


def json_safe(v: Any) -> Any:
    """The value with every NaN or infinity replaced by None, so that it is strict JSON."""
    if isinstance(v, float):
        return v if math.isfinite(v) else None
    if isinstance(v, dict):
        return {k: json_safe(x) for k, x in v.items()}
    if isinstance(v, list | tuple):
        return [json_safe(x) for x in v]
    return v


def _floats(text: str, name: str) -> tuple[float, ...]:
    try:
        return tuple(float(x) for x in text.split(",") if x.strip())
    except ValueError:
        raise ScenarioError(
            [f"{name}: {text!r} is not a comma-separated list of numbers"]
        ) from None


def cmd_campaign_series(args: argparse.Namespace) -> int:
    """The paper's series of takeoffs over masses, obstacles and an early engine failure."""
    from app.campaign import (
        SeriesOptions,
        claim_lines,
        run_series_campaign,
        series_claims,
        series_table,
        tqdm_progress,
        write_series_plot,
    )
    from app.results import ResultsDB

    try:
        opt = SeriesOptions(
            masses=args.masses,
            heights_m=_floats(args.heights, "--heights"),
            distances_m=_floats(args.distances, "--distances"),
            failure=args.failure,
            failure_speed_kmh=args.failure_speed_kmh,
        )
        sc = build_scenario(args.scenario, args.set or [])
    except ScenarioError as exc:
        return _bad_input(exc.problems)
    problems = opt.check()
    if problems:
        return _bad_input(problems)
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
    from app.results import ResultsDB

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
    from app.results import ResultsDB

    db = ResultsDB(Path(args.db))
    camp = db.campaign(args.campaign)
    if camp is None:
        return _bad_input([f"campaign {args.campaign!r}: not in {args.db} (see `campaign list`)"])
    try:
        n = db.export(camp.id, Path(args.out))
    except ValueError as exc:
        return _bad_input([str(exc)])
    print(f"{n} trials of {camp.id} written to {args.out}")
    return EXIT_OK


def cmd_report(args: argparse.Namespace) -> int:
    """A campaign's report: one self-contained HTML file with its plots and tables."""
    from app.campaign import stats_summary
    from app.report import write_report
    from app.results import ResultsDB

    out = Path(args.out)
    if out.suffix.lower() not in (".html", ".htm"):
        return _bad_input([f"--out: {args.out!r} (allowed: a .html file)"])
    if not out.parent.exists():
        return _bad_input([f"--out: folder {str(out.parent)!r} does not exist"])
    db = ResultsDB(Path(args.db))
    camp = db.campaign(args.campaign)
    if camp is None:
        return _bad_input([f"campaign {args.campaign!r}: not in {args.db} (see `campaign list`)"])
    if camp.kind == "series":
        from app.report import write_series_report

        write_series_report(db, camp, out)
    else:
        write_report(db, camp, stats_summary(db, camp), out)
    print(f"report of {camp.id} ({camp.kind}) written to {out}")
    return EXIT_OK


USER_SCENARIOS_DIR = SCENARIOS_DIR / "user"
"""Where the browser saves the operator's scenarios by default (not tracked by git)."""


def cmd_serve(args: argparse.Namespace) -> int:
    """Start the browser stand and the HTTP API beside it (or the API alone); runs until Ctrl-C."""
    import signal
    import sqlite3
    import time

    from app.auth import AccessPolicy, TokenError, load_operator_token
    from app.library import ScenarioLibrary

    for flag, port in (("--port", args.port), ("--api-port", args.api_port)):
        if not 0 <= port <= 65535:
            return _bad_input([f"{flag}: {port} is not a port (allowed: 0 to 65535)"])
    if not args.no_ui and args.port == args.api_port != 0:
        return _bad_input(
            [f"--api-port: {args.api_port} is the stand's --port too (allowed: another)"]
        )
    try:
        access = AccessPolicy(args.host, load_operator_token())
        from app.api import ApiPortBusyError, ApiServer, create_app
    except TokenError as exc:
        return _bad_input([str(exc)])
    except ImportError as exc:
        print(
            f"error: the API needs {exc.name}, which is not installed: pip install -e .",
            file=sys.stderr,
        )
        return EXIT_INTERNAL
    if not args.no_ui:
        try:
            from ui.stand import PortBusyError, check_port_free, serve
        except ImportError as exc:
            print(
                f"error: the browser stand needs {exc.name}, which is not installed: pip install -e .",
                file=sys.stderr,
            )
            return EXIT_INTERNAL
        try:
            sc = build_scenario(args.scenario, args.set or [])
        except ScenarioError as exc:
            return _bad_input(exc.problems)
        try:
            check_port_free(args.host, args.port)
        except PortBusyError as exc:
            print(f"error: {exc.strerror}", file=sys.stderr)
            return EXIT_BAD_INPUT
    db, user_dir = Path(args.db), Path(args.user_scenarios)
    try:
        api = ApiServer(create_app(db, access, user_dir=user_dir), args.host, args.api_port)
    except ApiPortBusyError as exc:
        print(f"error: {exc.strerror}", file=sys.stderr)
        return EXIT_BAD_INPUT
    except (OSError, sqlite3.Error) as exc:
        print(
            f"error: cannot serve the API on {args.host}:{args.api_port} with --db {db}: {exc}",
            file=sys.stderr,
        )
        return EXIT_BAD_INPUT
    api.start()

    def _stop(signum: int, frame: Any) -> None:  # SIGTERM stops as Ctrl-C does
        raise KeyboardInterrupt

    signal.signal(signal.SIGTERM, _stop)
    print(
        f"takeoff stand API: {api.url}  (OpenAPI: {api.url}docs; {access.describe()}; "
        f"results {db}" + ("; Ctrl-C stops)" if args.no_ui else ")"),
        flush=True,
    )
    try:
        if args.no_ui:
            while api.thread.is_alive():
                time.sleep(0.5)
        else:
            lib = ScenarioLibrary(SCENARIOS_DIR, user_dir)
            serve(sc, args.host, args.port, lib, db_path=db, access=access)
    except KeyboardInterrupt:
        pass
    except OSError as exc:  # the stand's port taken meanwhile, or another socket error
        print(
            f"error: cannot serve on {args.host}:{args.port}: {exc.strerror or exc}",
            file=sys.stderr,
        )
        return EXIT_BAD_INPUT
    finally:
        api.stop()
    return EXIT_OK


def make_parser() -> argparse.ArgumentParser:
    """The argument parser of `python -m app`."""
    ap = argparse.ArgumentParser(prog="python -m app", description="Takeoff test stand")
    sub = ap.add_subparsers(dest="cmd", required=True)
    r = sub.add_parser("run", help="run one takeoff headless")
    r.add_argument(
        "scenario",
        nargs="?",
        help="scenario file or name in scenarios/ (default: embedded defaults)",
    )
    r.add_argument(
        "--set", action="append", metavar="KEY=VALUE", help="override a scenario value (dotted key)"
    )
    r.add_argument("--json", action="store_true", help="print the summary as one JSON object")
    r.add_argument("--out", metavar="FILE", help="write the time series (.csv or .parquet)")
    r.set_defaults(func=cmd_run)
    sv = sub.add_parser("serve", help="start the browser stand (indicator and operator panel)")
    sv.add_argument("scenario", nargs="?", help="scenario to load (default: embedded defaults)")
    sv.add_argument("--set", action="append", metavar="KEY=VALUE")
    sv.add_argument("--host", default="127.0.0.1", help="address to listen on (default 127.0.0.1)")
    sv.add_argument("--port", type=int, default=8080, help="port (default 8080; 0: any free port)")
    sv.add_argument(
        "--user-scenarios",
        default=str(USER_SCENARIOS_DIR),
        metavar="DIR",
        help="folder the browser saves scenarios to (default scenarios/user)",
    )
    sv.add_argument(
        "--api-port", type=int, default=8081, help="HTTP API port (default 8081; 0: any free port)"
    )
    sv.add_argument("--no-ui", action="store_true", help="serve the HTTP API alone")
    sv.add_argument("--db", default=str(DEFAULT_DB), help="results database (SQLite) of campaigns")
    sv.set_defaults(func=cmd_serve)
    ca = sub.add_parser("campaign", help="statistical campaigns, stored in a results database")
    csub = ca.add_subparsers(dest="campaign_cmd", required=True)
    cs = csub.add_parser("stats", help="the statistical test: random mass and CG")
    cs.add_argument("scenario", nargs="?", help="the nominal scenario (default: embedded)")
    cs.add_argument(
        "--set", action="append", metavar="KEY=VALUE", help="change the nominal scenario (dotted)"
    )
    cs.add_argument("--trials", type=int, default=1000, help="trials (default 1000, the paper's)")
    cs.add_argument(
        "--mass-3sigma-pct", type=float, default=5.0, help="3 sigma of the mass, %% of nominal"
    )
    cs.add_argument(
        "--cg-3sigma-pct", type=float, default=10.0, help="3 sigma of the CG, %% of nominal"
    )
    cs.add_argument(
        "--dist",
        choices=["normal", "uniform"],
        default="normal",
        help="distribution of mass and CG (uniform: the same sigma)",
    )
    cs.add_argument(
        "--takeoff-data",
        choices=["nominal", "actual"],
        default="nominal",
        help="V-speeds of the nominal loading (default) or each trial's own data card",
    )
    cs.add_argument("--seed", type=int, default=None, help="default: drawn, printed and stored")
    cs.add_argument(
        "--db",
        default=str(DEFAULT_DB),
        help="results database, SQLite (default results/stand.sqlite)",
    )
    cs.add_argument("--workers", type=int, default=None, help="processes (default: every core)")
    cs.add_argument(
        "--dask", metavar="tcp://HOST:PORT", help="send the trials to a Dask cluster's scheduler"
    )
    cs.add_argument(
        "--keep-series",
        action="store_true",
        help="keep each trial's time series as Parquet beside the database (for x.sqlite: "
        "x.series/CAMPAIGN/NNNNNN.parquet)",
    )
    cs.add_argument(
        "--zone-inner-sigma", type=float, default=1.0, help="centre zone: mean +- this many sigma"
    )
    cs.add_argument(
        "--zone-outer-sigma", type=float, default=2.0, help="outer zones: beyond this many sigma"
    )
    cs.add_argument("--no-progress", action="store_true", help="no progress bar on stderr")
    cs.add_argument(
        "--no-sensitivity", action="store_true", help="skip the sensitivity table (8 more runs)"
    )
    cs.add_argument("--json", action="store_true")
    cs.set_defaults(func=cmd_campaign_stats)
    se = csub.add_parser("series", help="the paper's series: masses, obstacles, engine failure")
    se.add_argument("scenario", nargs="?", help="the base scenario (default: embedded)")
    se.add_argument("--set", action="append", metavar="KEY=VALUE")
    se.add_argument("--masses", type=int, default=5, help="masses from the lightest to the maximum")
    se.add_argument("--heights", default="50,100,150", help="obstacle heights, m")
    se.add_argument(
        "--distances", default="500,1000,1500,2000,2500,3000", help="past the runway end, m"
    )
    se.add_argument("--failure", choices=["both", "none", "early"], default="both")
    se.add_argument(
        "--failure-speed-kmh", type=float, default=100.0, help="the early failure's CAS"
    )
    se.add_argument("--db", default=str(DEFAULT_DB))
    se.add_argument("--workers", type=int, default=None)
    se.add_argument("--dask", metavar="tcp://HOST:PORT")
    se.add_argument("--plot", metavar="FILE.html", help="X_TVV against the obstacle distance")
    se.add_argument(
        "--keep-series",
        action="store_true",
        help="keep each trial's time series as Parquet beside the database (for x.sqlite: "
        "x.series/CAMPAIGN/NNNNNN.parquet)",
    )
    se.add_argument("--no-progress", action="store_true")
    se.add_argument("--json", action="store_true")
    se.set_defaults(func=cmd_campaign_series)
    cl = csub.add_parser("list", help="campaigns in the database")
    cl.add_argument("--db", default=str(DEFAULT_DB))
    cl.add_argument("--json", action="store_true")
    cl.set_defaults(func=cmd_campaign_list)
    ce = csub.add_parser("export", help="a campaign's trials as CSV or Parquet")
    ce.add_argument("campaign", help="campaign id (or a unique prefix)")
    ce.add_argument("--out", required=True, metavar="FILE.csv|FILE.parquet")
    ce.add_argument("--db", default=str(DEFAULT_DB))
    ce.set_defaults(func=cmd_campaign_export)
    rp = sub.add_parser("report", help="a campaign's report as one HTML file")
    rp.add_argument("campaign", help="campaign id (or a unique prefix)")
    rp.add_argument("--out", required=True, metavar="FILE.html")
    rp.add_argument("--db", default=str(DEFAULT_DB))
    rp.set_defaults(func=cmd_report)
    s = sub.add_parser("schema", help="print the scenario JSON Schema")
    s.set_defaults(func=cmd_schema)
    ck = sub.add_parser("check", help="run scenarios and hold each to its [expect] table")
    ck.add_argument(
        "paths",
        nargs="*",
        metavar="PATH",
        help="scenario files or folders (recursive *.toml; default scenarios/ without user/)",
    )
    ck.add_argument("--junit", metavar="FILE", help="write the results as JUnit XML")
    ck.add_argument("-j", "--jobs", type=int, default=None, help="processes (default: every core)")
    ck.set_defaults(func=cmd_check)
    li = sub.add_parser("list", help="list aircraft and scenarios")
    li.set_defaults(func=cmd_list)
    b = sub.add_parser("bench", help="benchmark against the bare JSBSim loop")
    b.add_argument("scenario", nargs="?", default="table1_090t_comfortable")
    b.add_argument("--set", action="append", metavar="KEY=VALUE")
    b.add_argument("--repeats", type=int, default=11)
    b.add_argument("--json", action="store_true")
    b.add_argument(
        "--no-browser",
        action="store_true",
        help="skip the browser figures (the live session headless and with one Chromium)",
    )
    b.add_argument(
        "--browser-seconds",
        type=float,
        default=12.0,
        metavar="S",
        help="timed full-speed takeoffs of the browser figures, each side (default 12)",
    )
    b.add_argument(
        "--campaign-trials",
        type=int,
        default=0,
        metavar="N",
        help="also time a statistical campaign: N trials per core against one core",
    )
    b.set_defaults(func=cmd_bench)
    c = sub.add_parser("calibrate", help="fit the prediction corrections on runs")
    c.add_argument("scenarios", nargs="+", help="scenario files, names or folders to fit on")
    c.add_argument("--holdout", nargs="+", help="scenarios to score on (default: leave one out)")
    c.add_argument(
        "--correction", default="all", choices=["all", "raw", "printed", "fixed", "energy"]
    )
    c.add_argument("--set", action="append", metavar="KEY=VALUE")
    c.add_argument("--workers", type=int, default=None)
    c.add_argument(
        "--write", action="store_true", help="store the best on held-out runs as the defaults"
    )
    c.add_argument("--json", action="store_true")
    c.set_defaults(func=cmd_calibrate)
    t = sub.add_parser("table1", help="the paper's Table 1 on our model")
    t.add_argument("--set", action="append", metavar="KEY=VALUE")
    t.add_argument("--json", action="store_true")
    t.set_defaults(func=cmd_table1)
    tr = sub.add_parser("transients", help="the paper's Fig. 4: airborne transients")
    tr.add_argument("--style", choices=["comfortable", "energetic"], default="comfortable")
    tr.add_argument("--set", action="append", metavar="KEY=VALUE")
    tr.add_argument("--plot", metavar="FILE.html", help="write altitude and speed plots (HTML)")
    tr.add_argument("--json", action="store_true")
    tr.set_defaults(func=cmd_transients)
    te = sub.add_parser("tune-energy", help="search the energy control gains")
    te.add_argument("scenarios", nargs="+", help="scenario files, names or folders to tune on")
    te.add_argument("--holdout", nargs="+", help="scenarios to score the result on")
    te.add_argument("--set", action="append", metavar="KEY=VALUE")
    te.add_argument("--max-evals", type=int, default=60)
    te.add_argument(
        "--write", action="store_true", help="store the optimum if it beats the defaults held out"
    )
    te.add_argument("--json", action="store_true")
    te.set_defaults(func=cmd_tune_energy)
    return ap


def main(argv: list[str] | None = None) -> int:
    """Run the command line; returns the exit status."""
    ap = make_parser()
    try:
        args = ap.parse_args(argv)
    except SystemExit as exc:
        return EXIT_BAD_INPUT if exc.code not in (0, None) else EXIT_OK
    try:
        return int(args.func(args))
    except KeyboardInterrupt:
        return 130
    except Exception as exc:  # an internal error: a message, not a bare traceback
        print(f"internal error: {type(exc).__name__}: {exc}", file=sys.stderr)
        if "--debug" in sys.argv:
            traceback.print_exc()
        return EXIT_INTERNAL
