"""`python -m app sensor-accuracy`: the takeoff-possible call through each grade of inertial
unit on the held-out cases without gusts, and the sensitivity to a 1-mg bias."""

from __future__ import annotations

import argparse
import json
from typing import Any

from app.inputs import EXIT_OK, bad_input
from services.campaign import tqdm_progress
from services.output import jsonable
from services.sensor_accuracy import CALM_CONDITIONS, SETUPS, sensor_accuracy

CONDITION_CHOICES = (*CALM_CONDITIONS, "engine_failure")
"""The conditions the command can be limited to."""


def listed(text: str | None, allowed: tuple[str, ...], flag: str) -> tuple[str, ...] | str | None:
    """A comma-separated choice list (None: all), or the message naming the bad entries."""
    if text is None:
        return None
    items = tuple(t.strip() for t in text.split(",") if t.strip())
    bad = [t for t in items if t not in allowed]
    if bad or not items:
        return f"{flag} {text!r}: {', '.join(bad) or 'empty'} (allowed: {', '.join(allowed)})"
    return items


def cmd_sensor_accuracy(args: argparse.Namespace) -> int:
    """The call's error through every unit set-up, per held-out case, and the 1-mg shift."""
    problems = []
    if args.seeds < 2:
        problems.append(f"--seeds: {args.seeds} (allowed: 2 or more)")
    if args.workers is not None and args.workers < 1:
        problems.append(f"--workers: {args.workers} (allowed: 1 or more)")
    only = listed(args.conditions, CONDITION_CHOICES, "--conditions")
    setups = listed(args.setups, tuple(u.key for u in SETUPS), "--setups")
    problems += [p for p in (only, setups) if isinstance(p, str)]
    if problems:
        return bad_input(problems)
    assert not isinstance(only, str) and not isinstance(setups, str)
    progress = None if args.no_progress else tqdm_progress(0)
    out = sensor_accuracy(args.seeds, only, setups, args.workers, progress)
    if args.json:
        print(json.dumps(jsonable({k: v for k, v in out.items() if k != "cases"})))
        return EXIT_OK
    for line in sensor_lines(out):
        print(line)
    return EXIT_OK


def sensor_lines(out: dict[str, Any]) -> list[str]:
    """The table as text lines, distances in m and times in s."""
    f = lambda v: "-" if v is None else f"{v:.1f}"  # noqa: E731
    out_lines = [
        f"X_TVV error through the inertial unit, held out, no gusts, {out['seeds']} units per "
        "case (predicted minus true decision point):",
        f"{'unit':46s} {'scored':>6s} {'mean m':>7s} {'std m':>6s} {'worst m':>8s} "
        f"{'worst case |mean|':>17s} {'worst case std':>14s} {'missed':>6s} {'false NO-GO':>11s} "
        f"{'NO-GO after failure':>20s}",
    ]
    for r in out["rows"]:
        n = r["nogo_after_failure_s"]
        span = "-" if n is None else f"{n['min']:.2f}-{n['max']:.2f} s"
        if r["no_nogo_after_failure"]:
            span += f", none in {r['no_nogo_after_failure']}"
        out_lines.append(
            f"{r['label']:46s} {r['scored']:6d} {f(r['mean_m']):>7s} {f(r['std_m']):>6s} "
            f"{f(r['worst_m']):>8s} {f(r['worst_case_abs_mean_m']):>17s} "
            f"{f(r['worst_case_std_m']):>14s} {r['missed_calls']:6d} {r['false_nogo']:11d} "
            f"{span:>20s}"
        )
    if out["sensitivity"]:
        out_lines.append("A constant 1 mg on n_x (ideal otherwise), X_TVV shift, m per mg:")
        out_lines.append(f"    {'case':30s} {'flown':>7s} {'method':>7s} {'L_obs/n_x':>9s}")
        for s in out["sensitivity"]:
            out_lines.append(
                f"    {s['case']:30s} {s['shift_m_per_mg']:7.2f} {s['predicted_m_per_mg']:7.2f} "
                f"{s['l_obs_over_nx_m_per_mg']:9.2f}"
            )
    return out_lines
