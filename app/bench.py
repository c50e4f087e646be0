"""`python -m app bench`: the stand's speed against a bare JSBSim loop on the same model, a
campaign's parallel efficiency, and the browser's cost (`app.bench_browser`)."""

from __future__ import annotations

import argparse
import json
import os
import tempfile
import time
from pathlib import Path
from typing import Any

from app.bench_browser import browser_figures
from app.bench_stand import navigation_bench, run_bench, sensor_bench
from app.inputs import EXIT_OK, bad_input, build_scenario
from dynamics.scenario import Scenario
from dynamics.scenario_input import ScenarioError
from services.results import ResultsDB
from services.stats_campaign import StatsOptions, run_stats_campaign, trial_scenario


def campaign_bench(
    sc: Scenario, trials_per_core: int = 20, workers: int | None = None
) -> dict[str, Any]:
    """Parallel efficiency of a statistical campaign: N trials on every core against one core.

    Efficiency = (trials x one trial's wall time on one core) / (cores x wall time of the
    parallel campaign), each campaign in a fresh database file.
    """
    cores = max(1, workers or os.cpu_count() or 1)
    trial_scenario(sc, StatsOptions())  # the nominal data card once, outside both timings
    with tempfile.TemporaryDirectory() as d:
        n1 = trials_per_core
        t0 = time.perf_counter()
        run_stats_campaign(
            sc, StatsOptions(trials=n1), ResultsDB(Path(d) / "one.sqlite"), seed=1, workers=1
        )
        one = (time.perf_counter() - t0) / n1
        n = trials_per_core * cores
        t0 = time.perf_counter()
        run_stats_campaign(
            sc, StatsOptions(trials=n), ResultsDB(Path(d) / "par.sqlite"), seed=2, workers=cores
        )
        wall = time.perf_counter() - t0
    return {
        "campaign_cores": cores,
        "campaign_trial_s_one_core": round(one, 4),
        "campaign_trials_per_s": round(n / wall, 2),
        "campaign_parallel_efficiency": round(n * one / (cores * wall), 3),
        "campaign_1000_trials_s_estimate": round(1000 / (n / wall), 1),
    }


def cmd_bench(args: argparse.Namespace) -> int:
    """Benchmark the stand against a bare JSBSim loop, and the browser's cost to the session."""
    try:
        sc = build_scenario(args.scenario, args.set or [])
    except ScenarioError as exc:
        return bad_input(exc.problems)
    if args.browser_seconds <= 0:
        return bad_input([f"--browser-seconds: {args.browser_seconds} (allowed: above 0)"])
    out = run_bench(sc, repeats=args.repeats)
    out.update(sensor_bench(sc, repeats=args.repeats))
    out.update(navigation_bench(sc, repeats=args.repeats))
    if args.campaign_trials:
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
