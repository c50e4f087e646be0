"""`python -m app calibrate`, `table1`, `accuracy`, `transients` and `tune-energy`: the
monitor's corrections fitted and scored, the paper's Table 1, the accuracy on the held-out
set, the energy control's transients and gains."""

from __future__ import annotations

import argparse
import json
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path
from typing import Any

from app.inputs import EXIT_OK, bad_input, scenarios_of, with_overrides
from dynamics.catalog import aircraft_type
from dynamics.prediction_settings import CORRECTIONS
from dynamics.scenario import Scenario
from dynamics.scenario_input import ScenarioError
from services.accuracy import accuracy, accuracy_figure
from services.calibrate import calibrate
from services.campaign import tqdm_progress
from services.defaults import write_energy_defaults, write_prediction_defaults
from services.energy_tuning import fly, tune, write_plot
from services.output import jsonable
from services.table1 import table1
from services.type_envelope import FIT_CONDITIONS, fitting_set, held_out_calm


def fit_and_holdout(
    args: argparse.Namespace, tuning: bool = False
) -> tuple[list[Scenario], list[Scenario]]:
    """The scenarios to fit (tune) on and the held-out ones, --set applied to both; with
    --aircraft, the type's generated envelope (tuning: its calm sea-level part only)."""
    name = getattr(args, "aircraft", None)
    if name is not None:
        if args.scenarios or args.holdout:
            raise ScenarioError(["--aircraft: give either --aircraft or scenario files, not both"])
        try:
            aircraft_type(name)
        except KeyError as exc:
            raise ScenarioError([f"--aircraft: {exc.args[0]}"]) from exc
        fit = fitting_set(name, FIT_CONDITIONS[:1] if tuning else FIT_CONDITIONS)
        sets = (fit, held_out_calm(name))
        return tuple(with_overrides(x, args.set or []) for x in sets)  # type: ignore[return-value]
    if not args.scenarios:
        raise ScenarioError(["give scenario files, names or folders, or --aircraft NAME"])
    return scenarios_of(args.scenarios, args.set or []), scenarios_of(
        args.holdout or [], args.set or []
    )


def cmd_calibrate(args: argparse.Namespace) -> int:
    """Fit the corrections on runs, report fit and held-out errors, optionally store them."""
    try:
        fit_sc, hold_sc = fit_and_holdout(args)
    except ScenarioError as exc:
        return bad_input(exc.problems)
    kinds = list(CORRECTIONS) if args.correction == "all" else [args.correction]
    if args.gust_seeds < 0:
        return bad_input([f"--gust-seeds {args.gust_seeds}: give 0 (no gust fit) or more"])
    try:
        groups = calibrate(fit_sc, hold_sc, kinds, workers=args.workers, gust_seeds=args.gust_seeds)
    except ValueError as exc:
        return bad_input([str(exc)])
    if args.write:
        for g in groups:
            best = next(c for c in g["corrections"] if c["correction"] == g["best"])
            note = (
                f"fitted on {len(g['runs'])} runs; held-out ({best['held_out_kind']}) "
                f"rms {best['held_out']['rms_m']} m, max {best['held_out']['max_abs_m']} m"
            )
            if g["gust_loss"] is not None and g["best"] == "energy":
                after = g["gust_loss"]["after_by_gust_mps"]
                note += "; gust loss fitted on {} turbulent runs (mean error {})".format(
                    g["gust_loss"]["runs"],
                    ", ".join(f"{v['mean_m']} m at {k} m/s" for k, v in after.items()),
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
        gl = g["gust_loss"]
        if gl is not None:
            print(
                f"  gust loss on {gl['runs']} turbulent fitting runs: {gl['coefficients']}"
                + (
                    ""
                    if gl["kept"]
                    else f" (the fit's {gl['fitted']} made the call worse: not kept)"
                )
            )
            for k, before in gl["before_by_gust_mps"].items():
                after = gl["after_by_gust_mps"][k]
                print(
                    f"    gusts {k} m/s: mean {before['mean_m']} -> {after['mean_m']} m, "
                    f"std {before['std_m']} -> {after['std_m']} m ({after['scored']} scored)"
                )
        print(
            f"  best on held-out runs: {g['best']}"
            + ("  (written to the defaults file)" if args.write else "")
        )
    return EXIT_OK


def cmd_table1(args: argparse.Namespace) -> int:
    """Rerun the paper's Table 1 on our model."""
    refs = [f"table1_{m:03d}t_{s}" for m in (70, 90, 105) for s in ("comfortable", "energetic")]
    try:
        scs = scenarios_of(refs, args.set or [])
    except ScenarioError as exc:
        return bad_input(exc.problems)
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

    refs = [f"table1_{m:03d}t_{args.style}" for m in (70, 90, 105)]
    try:
        scs = scenarios_of(refs, args.set or [])
    except ScenarioError as exc:
        return bad_input(exc.problems)
    if args.plot:
        pp = Path(args.plot)
        if pp.suffix.lower() not in (".html", ".htm") or not pp.parent.exists() or pp.is_dir():
            return bad_input([f"--plot {pp}: give an .html file in an existing folder"])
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
    try:
        tune_sc, hold_sc = fit_and_holdout(args, tuning=True)
    except ScenarioError as exc:
        return bad_input(exc.problems)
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


def cmd_accuracy(args: argparse.Namespace) -> int:
    """The takeoff-possible call's accuracy by condition on the held-out set."""
    if args.seeds < 2:
        return bad_input([f"--seeds: {args.seeds} (allowed: 2 or more)"])
    if args.workers is not None and args.workers < 1:
        return bad_input([f"--workers: {args.workers} (allowed: 1 or more)"])
    if args.plot:
        pp = Path(args.plot)
        if pp.suffix.lower() not in (".html", ".htm") or not pp.parent.exists() or pp.is_dir():
            return bad_input([f"--plot {pp}: give an .html file in an existing folder"])
    progress = None if args.no_progress else tqdm_progress(0)
    acc = accuracy(args.seeds, max(2, args.seeds // 2), args.workers, progress)
    if args.plot:
        accuracy_figure(acc).write_html(args.plot, include_plotlyjs=True)
    if args.json:
        print(json.dumps(jsonable(acc.rows)))
        return EXIT_OK
    for line in accuracy_lines(acc.rows, args.seeds, max(2, args.seeds // 2)):
        print(line)
    if args.plot:
        print(f"plot: {args.plot}")
    return EXIT_OK


def accuracy_lines(rows: list[dict[str, Any]], light_seeds: int, moderate_seeds: int) -> list[str]:
    """The accuracy table as text lines, distances in m and call times in s."""
    f = lambda v: "-" if v is None else f"{v:.1f}"  # noqa: E731
    out = [
        "X_TVV error, held out (predicted minus true decision point; the truth in the mean "
        f"air mass), turbulence {light_seeds} / {moderate_seeds} seeds per case:",
        f"{'condition':48s} {'scored':>6s} {'mean m':>7s} {'std m':>6s} {'worst m':>8s} "
        f"{'floor m':>8s} {'std/floor':>9s} {'false NO-GO':>11s} {'std, wind known':>15s}",
    ]
    for r in rows:
        out.append(
            f"{r['label']:48s} {r['scored']:6d} {f(r['mean_m']):>7s} {f(r['std_m']):>6s} "
            f"{f(r['worst_m']):>8s} {f(r['floor_std_m']):>8s} {f(r['std_over_floor']):>9s} "
            f"{r['false_nogo']:11d} {f(r['known_wind_std_m']):>15s}"
        )
        if r["condition"] in ("light", "moderate"):
            for case, v in r["per_case"].items():
                if v["scored"]:
                    out.append(
                        f"    {case:44s} {v['scored']:6d} {f(v['mean_m']):>7s} "
                        f"{f(v['std_m']):>6s} {f(v['worst_m']):>8s} {f(v['floor_std_m']):>8s} "
                        f"{f(v['std_over_floor']):>9s} {v['false_nogo']:11d} "
                        f"{f(v['known_wind_std_m']):>15s}"
                    )
        if r.get("energy_call_after_failure_s") or r.get("deficit_call_after_failure_s"):
            out.append(
                "    after the failure: energy call (L_res < 0) "
                f"{_span(r.get('energy_call_after_failure_s'))}, NO-GO from the acceleration "
                f"{_span(r.get('deficit_call_after_failure_s'))}; no energy call in "
                f"{r.get('no_energy_call', 0)} of {r['trials']}"
            )
    return out


def _span(v: dict[str, float] | None) -> str:
    return "-" if v is None else f"{v['min']:.2f}-{v['max']:.2f} s"
