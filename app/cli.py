"""The command line, `python -m app`: its parser, and each command to its module."""

from __future__ import annotations

import argparse
import sys
import traceback
import typing

from app.aircraft_commands import cmd_aircraft_check
from app.campaign_commands import (
    cmd_campaign_export,
    cmd_campaign_list,
    cmd_campaign_series,
    cmd_campaign_stats,
    cmd_report,
)
from app.fit_commands import (
    cmd_accuracy,
    cmd_calibrate,
    cmd_table1,
    cmd_transients,
    cmd_tune_energy,
)
from app.inputs import EXIT_BAD_INPUT, EXIT_INTERNAL, EXIT_OK
from app.navigation_commands import cmd_navigation_accuracy
from app.run_commands import cmd_check, cmd_list, cmd_run, cmd_schema
from app.sensor_commands import CONDITION_CHOICES, cmd_sensor_accuracy
from dynamics.prediction_settings import CORRECTIONS
from dynamics.scenario_fields import choices, literal_values
from services.library import DEFAULT_DB, ROOT, USER_SCENARIOS_DIR
from services.limits import CLI_CAMPAIGN, ApiLimits
from services.navigation_accuracy import PARTS
from services.results import ResultsDatabaseError
from services.sensor_accuracy import SETUPS
from services.series_campaign import SeriesOptions
from services.stats_campaign import StatsOptions

STATS = StatsOptions()
"""The statistical test's defaults (the paper's)."""
SERIES_HINTS = typing.get_type_hints(SeriesOptions)
DOCS_DIR = ROOT / "docs"
"""Where the README's pictures live: `pictures` writes there by default."""


def _missing(args: argparse.Namespace, exc: ImportError) -> int:
    print(
        f"error: `{args.cmd}` needs {exc.name}, which is not installed: pip install -e .",
        file=sys.stderr,
    )
    return EXIT_INTERNAL


def cmd_serve(args: argparse.Namespace) -> int:
    """`serve`: its module is imported when it runs, for the browser stand (viser) and the API
    server (FastAPI, uvicorn), which no other command needs at start-up."""
    try:
        from app.serve import cmd_serve as serve
    except ImportError as exc:
        return _missing(args, exc)
    return serve(args)


def cmd_bench(args: argparse.Namespace) -> int:
    """`bench`: its module is imported when it runs, for the browser's figures (viser,
    Playwright), which no other command needs at start-up."""
    try:
        from app.bench import cmd_bench as bench
    except ImportError as exc:
        return _missing(args, exc)
    return bench(args)


def cmd_pictures(args: argparse.Namespace) -> int:
    """`pictures`: its module is imported when it runs, for the browser stand (viser) and
    Playwright, which no other command needs at start-up."""
    try:
        from app.pictures import cmd_pictures as pictures
    except ImportError as exc:
        return _missing(args, exc)
    return pictures(args)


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
    api_lim = ApiLimits()
    sv.add_argument(
        "--allowed-hosts",
        metavar="NAMES",
        help="comma-separated names a request's Host may carry (default: bound to loopback, "
        "127.0.0.1,localhost,::1; beyond it, any: '*')",
    )
    sv.add_argument(
        "--allowed-origins",
        metavar="ORIGINS",
        help="comma-separated origins (scheme://name:port) of other pages allowed to call the "
        "API (default: none; its own origin always)",
    )
    sv.add_argument(
        "--api-header-timeout-s",
        type=float,
        default=api_lim.header_timeout_s,
        help=f"time a connection has to send a request's headers, s (default "
        f"{api_lim.header_timeout_s:g})",
    )
    sv.add_argument(
        "--api-max-connections-per-address",
        type=int,
        default=api_lim.max_connections_per_address,
        help=f"connections one client address may hold (default "
        f"{api_lim.max_connections_per_address})",
    )
    sv.add_argument(
        "--api-runs-kept",
        type=int,
        default=api_lim.max_runs_kept,
        help=f"finished API runs whose summaries are kept in --db (default "
        f"{api_lim.max_runs_kept}; the oldest beyond are deleted)",
    )
    sv.set_defaults(func=cmd_serve)
    ca = sub.add_parser("campaign", help="statistical campaigns, stored in a results database")
    csub = ca.add_subparsers(dest="campaign_cmd", required=True)
    cs = csub.add_parser("stats", help="the statistical test: random mass and CG")
    cs.add_argument("scenario", nargs="?", help="the nominal scenario (default: embedded)")
    cs.add_argument(
        "--set", action="append", metavar="KEY=VALUE", help="change the nominal scenario (dotted)"
    )
    cs.add_argument(
        "--trials",
        type=int,
        default=CLI_CAMPAIGN.default_trials,
        help=f"trials (default {CLI_CAMPAIGN.default_trials}, the paper's)",
    )
    cs.add_argument(
        "--mass-3sigma-pct",
        type=float,
        default=STATS.mass_3sigma_pct,
        help="3 sigma of the mass, %% of nominal",
    )
    cs.add_argument(
        "--cg-3sigma-pct",
        type=float,
        default=STATS.cg_3sigma_pct,
        help="3 sigma of the CG, %% of nominal",
    )
    cs.add_argument(
        "--dist",
        choices=choices("dist", root=StatsOptions),
        default=STATS.dist,
        help="distribution of mass and CG (uniform: the same sigma)",
    )
    cs.add_argument(
        "--takeoff-data",
        choices=choices("takeoff_data", root=StatsOptions),
        default=STATS.takeoff_data,
        help="V-speeds of the nominal loading (default) or each trial's own data card",
    )
    cs.add_argument("--seed", type=int, default=None, help="default: drawn, printed and stored")
    cs.add_argument(
        "--db",
        default=str(DEFAULT_DB),
        help="results database, SQLite (default results/stand.sqlite)",
    )
    cs.add_argument(
        "--workers",
        type=int,
        default=CLI_CAMPAIGN.default_workers,
        help="processes (default: every core)",
    )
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
    se.add_argument("--failure", choices=literal_values(SERIES_HINTS["failure"]), default="both")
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
    ak = sub.add_parser("aircraft", help="an aircraft type's checks against its published figures")
    aksub = ak.add_subparsers(dest="aircraft_command", required=True)
    akc = aksub.add_parser(
        "check", help="VR/V2 against the published table, field length, engine-out climb, crosswind"
    )
    akc.add_argument("name", help="the type (python -m app list)")
    akc.add_argument("--speeds-only", action="store_true", help="only the speeds (nothing flown)")
    akc.add_argument("--json", action="store_true")
    akc.set_defaults(func=cmd_aircraft_check)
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
    pc = sub.add_parser(
        "pictures", help="take the README's pictures anew in headless Chromium (docs/)"
    )
    pc.add_argument(
        "--out",
        default=str(DOCS_DIR),
        metavar="DIR",
        help="the folder to write stand.png, stand_roll.png, stats.png, stats_plots.png into "
        "(default: the repository's docs/)",
    )
    pc.add_argument(
        "--trials",
        type=int,
        default=30,
        metavar="N",
        help="the statistical campaign's trials (default 30)",
    )
    pc.set_defaults(func=cmd_pictures)
    c = sub.add_parser("calibrate", help="fit the prediction corrections on runs")
    c.add_argument("scenarios", nargs="*", help="scenario files, names or folders to fit on")
    c.add_argument(
        "--aircraft",
        metavar="NAME",
        help="fit on the type's generated envelope (masses, elevations, temperatures, winds, "
        "both procedures) and score on its held-out calm cases; no scenario files",
    )
    c.add_argument("--holdout", nargs="+", help="scenarios to score on (default: leave one out)")
    c.add_argument("--correction", default="all", choices=["all", *CORRECTIONS])
    c.add_argument("--set", action="append", metavar="KEY=VALUE")
    c.add_argument("--workers", type=int, default=None)
    c.add_argument(
        "--gust-seeds",
        type=int,
        default=16,
        metavar="N",
        help="fit the energy correction's gust loss on the fitting scenarios flown in light and "
        "moderate gusts (1 and 2 m/s), N turbulence seeds each (default 16; 0: not fitted)",
    )
    c.add_argument(
        "--write", action="store_true", help="store the best on held-out runs as the defaults"
    )
    c.add_argument("--json", action="store_true")
    c.set_defaults(func=cmd_calibrate)
    t = sub.add_parser("table1", help="the paper's Table 1 on our model")
    t.add_argument("--set", action="append", metavar="KEY=VALUE")
    t.add_argument("--json", action="store_true")
    t.set_defaults(func=cmd_table1)
    ac = sub.add_parser("accuracy", help="the call's accuracy by condition, held out")
    ac.add_argument(
        "--seeds",
        type=int,
        default=400,
        help="light-turbulence trials per case (moderate: half as many); default 400",
    )
    ac.add_argument("--workers", type=int, default=None, help="processes (default: every core)")
    ac.add_argument("--plot", metavar="FILE.html", help="the error's distribution per condition")
    ac.add_argument("--no-progress", action="store_true", help="no progress bar on stderr")
    ac.add_argument("--json", action="store_true")
    ac.set_defaults(func=cmd_accuracy)
    sa = sub.add_parser(
        "sensor-accuracy", help="the call through each grade of inertial unit, held out"
    )
    sa.add_argument("--seeds", type=int, default=100, help="units per case; default 100")
    sa.add_argument(
        "--conditions", metavar="A,B", help=f"only these: {', '.join(CONDITION_CHOICES)}"
    )
    sa.add_argument(
        "--setups", metavar="A,B", help=f"only these units: {', '.join(u.key for u in SETUPS)}"
    )
    sa.add_argument("--workers", type=int, default=None, help="processes (default: every core)")
    sa.add_argument("--no-progress", action="store_true", help="no progress bar on stderr")
    sa.add_argument("--json", action="store_true")
    sa.set_defaults(func=cmd_sensor_accuracy)
    na = sub.add_parser(
        "navigation-accuracy",
        help="the call through all the aircraft's sensors and the estimator, held out",
    )
    na.add_argument("--seeds", type=int, default=100, help="sets of sensors per case; default 100")
    na.add_argument(
        "--light-seeds",
        type=int,
        default=100,
        help="light-turbulence flights per case; default 100",
    )
    na.add_argument("--parts", metavar="A,B", help=f"only these: {', '.join(PARTS)}")
    na.add_argument("--workers", type=int, default=None, help="processes (default: every core)")
    na.add_argument("--no-progress", action="store_true", help="no progress bar on stderr")
    na.add_argument("--json", action="store_true")
    na.set_defaults(func=cmd_navigation_accuracy)
    tr = sub.add_parser("transients", help="the paper's Fig. 4: airborne transients")
    tr.add_argument("--style", choices=choices("procedure.style"), default="comfortable")
    tr.add_argument("--set", action="append", metavar="KEY=VALUE")
    tr.add_argument("--plot", metavar="FILE.html", help="write altitude and speed plots (HTML)")
    tr.add_argument("--json", action="store_true")
    tr.set_defaults(func=cmd_transients)
    te = sub.add_parser("tune-energy", help="search the energy control gains")
    te.add_argument("scenarios", nargs="*", help="scenario files, names or folders to tune on")
    te.add_argument(
        "--aircraft",
        metavar="NAME",
        help="tune on the type's generated calm sea-level takeoffs, score on its held-out ones",
    )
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
    except ResultsDatabaseError as exc:  # the file named, what to do: bad input, nothing written
        print(f"error: {exc}", file=sys.stderr)
        return EXIT_BAD_INPUT
    except Exception as exc:  # an internal error: a message, not a bare traceback
        print(f"internal error: {type(exc).__name__}: {exc}", file=sys.stderr)
        if "--debug" in sys.argv:
            traceback.print_exc()
        return EXIT_INTERNAL
