"""`python -m app serve`: the browser stand and the HTTP API beside it (or the API alone)."""

from __future__ import annotations

import argparse
import signal
import sqlite3
import sys
import time
from dataclasses import replace
from pathlib import Path
from typing import Any

from api.app import create_app
from api.server import ApiServer
from app.inputs import EXIT_BAD_INPUT, EXIT_OK, bad_input, build_scenario
from dynamics.scenario_input import ScenarioError
from services.auth import AccessPolicy, OriginPolicy, TokenError, load_operator_token
from services.library import SCENARIOS_DIR, ScenarioLibrary
from services.limits import ApiLimits
from services.net import PortBusyError, check_port_free
from ui.stand import serve


def names(text: str | None) -> tuple[str, ...]:
    """A comma-separated option as a tuple of its non-empty items."""
    return tuple(x.strip() for x in (text or "").split(",") if x.strip())


def api_limits(args: argparse.Namespace) -> tuple[ApiLimits, list[str]]:
    """The API's limits with the command's options, and a message per option out of range."""
    problems = []
    if not 0.1 <= args.api_header_timeout_s <= 3600:
        problems.append(
            f"--api-header-timeout-s: {args.api_header_timeout_s} (allowed: 0.1 to 3600)"
        )
    if not 1 <= args.api_max_connections_per_address <= 100_000:
        problems.append(
            f"--api-max-connections-per-address: {args.api_max_connections_per_address} "
            "(allowed: 1 to 100000)"
        )
    if not 1 <= args.api_runs_kept <= 1_000_000:
        problems.append(f"--api-runs-kept: {args.api_runs_kept} (allowed: 1 to 1000000)")
    lim = replace(
        ApiLimits(),
        header_timeout_s=args.api_header_timeout_s,
        max_connections_per_address=args.api_max_connections_per_address,
        max_runs_kept=args.api_runs_kept,
    )
    return lim, problems


def cmd_serve(args: argparse.Namespace) -> int:
    """Start the browser stand and the HTTP API beside it (or the API alone); runs until Ctrl-C."""
    for flag, port in (("--port", args.port), ("--api-port", args.api_port)):
        if not 0 <= port <= 65535:
            return bad_input([f"{flag}: {port} is not a port (allowed: 0 to 65535)"])
    if not args.no_ui and args.port == args.api_port != 0:
        return bad_input(
            [f"--api-port: {args.api_port} is the stand's --port too (allowed: another)"]
        )
    limits, problems = api_limits(args)
    if problems:
        return bad_input(problems)
    origins = OriginPolicy(args.host, names(args.allowed_hosts), names(args.allowed_origins))
    try:
        access = AccessPolicy(args.host, load_operator_token())
    except TokenError as exc:
        return bad_input([str(exc)])
    if not args.no_ui:
        try:
            sc = build_scenario(args.scenario, args.set or [])
        except ScenarioError as exc:
            return bad_input(exc.problems)
        try:
            check_port_free(args.host, args.port)
        except PortBusyError as exc:
            print(f"error: {exc.strerror}", file=sys.stderr)
            return EXIT_BAD_INPUT
    db, user_dir = Path(args.db), Path(args.user_scenarios)
    try:
        app = create_app(db, access, limits, user_dir=user_dir, origins=origins)
        api = ApiServer(app, args.host, args.api_port)
    except PortBusyError as exc:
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
            serve(sc, args.host, args.port, lib, db_path=db, access=access, origins=origins)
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
