"""`python -m app navigation-accuracy`: the takeoff-possible call with the monitor fed only
through the aircraft's sensors and the estimator, held out (services.navigation_accuracy)."""

from __future__ import annotations

import argparse
import json
from typing import Any

from app.inputs import EXIT_OK, bad_input
from app.sensor_commands import listed
from services.campaign import tqdm_progress
from services.navigation_accuracy import DROPOUT_S, PARTS, WIND_MPS, navigation_accuracy
from services.output import jsonable


def cmd_navigation_accuracy(args: argparse.Namespace) -> int:
    """The measured-mode figures over the held-out cases, part by part."""
    problems = []
    if args.seeds < 2:
        problems.append(f"--seeds: {args.seeds} (allowed: 2 or more)")
    if args.light_seeds < 2:
        problems.append(f"--light-seeds: {args.light_seeds} (allowed: 2 or more)")
    if args.workers is not None and args.workers < 1:
        problems.append(f"--workers: {args.workers} (allowed: 1 or more)")
    parts = listed(args.parts, PARTS, "--parts")
    if isinstance(parts, str):
        problems.append(parts)
    if problems:
        return bad_input(problems)
    assert not isinstance(parts, str)
    progress = None if args.no_progress else tqdm_progress(0)
    out = navigation_accuracy(args.seeds, args.light_seeds, parts or PARTS, args.workers, progress)
    if args.json:
        print(json.dumps(jsonable(out)))
        return EXIT_OK
    for line in navigation_lines(out):
        print(line)
    return EXIT_OK


def _f(v: float | None, d: int = 2) -> str:
    return "-" if v is None else f"{v:.{d}f}"


def _calm_lines(title: str, c: dict[str, Any]) -> list[str]:
    lines = [
        f"{title}: {c['scored_cases']} scored cases of {c['cases']}; worst case |mean| "
        f"{_f(c['worst_case_abs_mean_m'])} m, worst case std {_f(c['worst_case_std_m'])} m; X at "
        f"the call: worst std {_f(c['worst_x_std_m'])} m, worst |error| {_f(c['worst_x_abs_m'])} "
        f"m; missed calls {c['missed']}, false NO-GO {c['false_nogo']}",
        f"    {'case':30s} {'ideal m':>8s} {'mean m':>7s} {'std m':>6s} {'worst m':>8s} "
        f"{'X std m':>8s} {'X worst m':>9s}",
    ]
    for name, v in c["per_case"].items():
        e, x = v["error_m"], v["x_error_at_call_m"]
        lines.append(
            f"    {name:30s} {_f(v['ideal_error_m']):>8s} {_f(e['mean']):>7s} {_f(e['std']):>6s} "
            f"{_f(e['worst']):>8s} {_f(x['std']):>8s} {_f(x['worst']):>9s}"
        )
    return lines


def navigation_lines(out: dict[str, Any]) -> list[str]:
    """The figures as text lines, distances in m, speeds in m/s, times in s."""
    s = out["sensors"]
    lines = [
        f"Measured mode, held out: unit {s['prediction.sensor']}, air data "
        f"{s['prediction.navigation.air_data']}, satellite at its defaults; {out['seeds']} sets "
        "of sensors per case (the call's error: predicted minus true decision point)"
    ]
    if "calm" in out:
        lines += _calm_lines("No gusts (Table 1, hot and high, winds)", out["calm"])
    for key, c in out.get("rates", {}).items():
        lines += _calm_lines(f"Table 1 at {key.replace('_hz', ' Hz')}", c)
    if "wind" in out:
        w = out["wind"]
        dirs = ", ".join(f"{d} deg {_f(v)}" for d, v in w["by_direction"].items())
        lines.append(
            f"Mean wind of {WIND_MPS:g} m/s estimated by V1, {w['trials']} trials on "
            f"{w['flights']} flights: largest error {_f(w['largest_error_mps'], 3)} m/s, mean "
            f"{_f(w['mean_error_mps'], 3)} m/s; largest by direction off the runway: {dirs}"
        )
    if "light" in out:
        lt = out["light"]
        a = lt["all"]
        lines.append(
            f"Light turbulence, {lt['flights']} flights: std ideal {_f(a['ideal_std_m'])} m, "
            f"measured {_f(a['measured_std_m'])} m, ratio {_f(a['ratio'], 3)}; false NO-GO "
            f"ideal {lt['false_nogo_ideal']}, measured {lt['false_nogo_measured']}"
        )
        for name, v in lt["per_case"].items():
            lines.append(
                f"    {name:30s} n {v['n']:4d} ideal {_f(v['ideal_std_m']):>6s} m measured "
                f"{_f(v['measured_std_m']):>6s} m ratio {_f(v['ratio'], 3)}"
            )
    if "dropout" in out:
        lines.append(f"A satellite dropout of {DROPOUT_S:g} s about the call:")
        for place, v in out["dropout"].items():
            lines.append(
                f"    {place:16s} {v['trials']:4d} trials: largest X_TVV shift "
                f"{_f(v['largest_shift_m'])} m, largest jump of the X_TVV marker as fixes return "
                f"{_f(v['largest_marker_jump_m'])} m, largest step of the X error "
                f"{_f(v['largest_x_error_step_m'], 3)} m, coasting said for at least "
                f"{_f(v['least_coasting_s'])} s, no call {v['no_call']}"
            )
    return lines
