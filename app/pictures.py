"""`python -m app pictures`: the README's pictures, taken anew in a real browser.

A stand on a free port with a temporary results database and user folder, Debian's Chromium
(headless, through Playwright) at 1600 x 1000, driven as a user would: a 95 t takeoff on the
default scenario (the whole takeoff after the run, then the same takeoff held mid-roll), then
a small statistical campaign in the Statistics tab and its plots. The tests run it into a
temporary folder only; the pictures in docs/ change only when someone runs this command.
"""

from __future__ import annotations

import argparse
import contextlib
import sys
import tempfile
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

from playwright.sync_api import sync_playwright

from app.inputs import EXIT_BAD_INPUT, EXIT_INTERNAL, EXIT_OK
from dynamics.scenario import Scenario
from services.library import SCENARIOS_DIR, ScenarioLibrary
from services.limits import BROWSER_CAMPAIGN
from services.output import write_file_atomic
from services.session import Frame
from ui.browser import chromium_path, launch
from ui.page_steps import UI_WAIT_MS, choose, open_page, set_number, tab
from ui.stand import StandServer

WIDTH_PX, HEIGHT_PX = 1600, 1000
"""The browser window of every picture, px."""
MASS_KG = 95_000.0
"""The takeoff's gross mass (the README's 95 t takeoff), kg."""
ROLL_CAS_MPS = 50.0
"""Where the takeoff is held mid-roll for its picture: the calibrated airspeed, m/s."""
ROLL_ACCELERATION = "8"
"""The time acceleration of the held takeoff (its pause lands close to ROLL_CAS_MPS)."""
DEFAULT_TRIALS = 30
"""The statistical campaign's trials (`--trials`'s default in app/cli.py)."""
PICTURES = ("stand.png", "stand_roll.png", "stats.png", "stats_plots.png")
"""The files the command writes, in its output folder."""
RUN_TIMEOUT_S = 120.0
SETTLE_MS = 800


class PicturesError(RuntimeError):
    """The pictures could not be taken: the page did not show what it should."""


class NoBrowserError(PicturesError):
    """No system Chromium to take the pictures with (or it would not start)."""


def _wait_for(reached: Callable[[], bool], what: str, timeout_s: float) -> None:
    """Poll until `reached()` holds; PicturesError after `timeout_s`."""
    deadline = time.monotonic() + timeout_s
    while not reached():
        if time.monotonic() > deadline:
            raise PicturesError(f"{what} not reached within {timeout_s:.0f} s")
        time.sleep(0.02)


def _last_frame(stand: StandServer) -> Frame | None:
    """The live run's latest frame, or None."""
    run = stand.session.run
    return run.frames[-1] if run is not None and run.frames else None


def _save(page: Any, path: Path) -> Path:
    """The page's screenshot written to `path` whole (overwriting); returns the path."""
    write_file_atomic(path, page.screenshot())
    print(f"wrote {path}")
    return path


def _takeoff(page: Any, stand: StandServer, acceleration: str) -> None:
    """Start a takeoff at `acceleration` from the Run tab; returns once its run has begun."""
    before = stand.session.run
    tab(page, "Run")
    choose(page, "Time acceleration", acceleration)
    page.get_by_role("button", name="Start takeoff").click()

    def begun() -> bool:
        run = stand.session.run
        return run is not None and run is not before

    _wait_for(begun, "the takeoff's start", 30.0)


def _after_run(page: Any) -> None:
    """Wait for the run's end: the after-run table shown, the display redrawn."""
    page.locator("#ro-after").wait_for(state="visible", timeout=RUN_TIMEOUT_S * 1000)
    page.wait_for_timeout(SETTLE_MS)


def stand_pictures(page: Any, stand: StandServer, out: Path) -> list[Path]:
    """The 95 t takeoff: after the run (stand.png) and held mid-roll at x8 (stand_roll.png)."""
    page.locator("#cockpit-svg").wait_for(state="visible", timeout=UI_WAIT_MS)
    tab(page, "Scenario")
    set_number(page, "Mass, kg", MASS_KG)
    sc = stand.draft.scenario
    got = sc.mass.gross_kg if sc is not None else None
    if got != MASS_KG:
        raise PicturesError(f"the Scenario tab's mass is {got} kg, not {MASS_KG:.0f} kg")
    written = []
    _takeoff(page, stand, "max")
    _after_run(page)
    written.append(_save(page, out / "stand.png"))
    _takeoff(page, stand, ROLL_ACCELERATION)

    def mid_roll() -> bool:
        f = _last_frame(stand)
        run = stand.session.run
        if run is not None and run.done:
            raise PicturesError(f"the takeoff ended before {ROLL_CAS_MPS:g} m/s in the roll")
        return f is not None and f.phase == "roll" and f.cas_mps >= ROLL_CAS_MPS

    _wait_for(mid_roll, f"{ROLL_CAS_MPS:g} m/s CAS in the roll", RUN_TIMEOUT_S)
    stand.session.pause()
    page.wait_for_timeout(SETTLE_MS)
    written.append(_save(page, out / "stand_roll.png"))
    stand.session.resume()
    _after_run(page)
    return written


def stats_pictures(page: Any, stand: StandServer, out: Path, trials: int) -> list[Path]:
    """A campaign of `trials` in the Statistics tab: its summary (stats.png) and its plots
    window (stats_plots.png)."""
    tab(page, "Statistics")
    set_number(page, "Trials", trials)
    page.get_by_role("button", name="Start campaign").click()
    progress = page.locator("#st-progress")
    limit_s = RUN_TIMEOUT_S + 10.0 * trials
    deadline = time.monotonic() + limit_s
    while progress.get_attribute("data-state") != "done":
        if time.monotonic() > deadline:
            raise PicturesError(f"the campaign of {trials} trials not done within {limit_s:.0f} s")
        page.wait_for_timeout(250)
    cid = progress.get_attribute("data-campaign") or ""
    summary = page.locator(f"#st-summary[data-campaign='{cid}']")
    summary.wait_for(state="attached", timeout=UI_WAIT_MS)
    page.get_by_text("New campaign", exact=True).click()  # fold the set-up for the picture
    summary.scroll_into_view_if_needed()
    page.wait_for_timeout(SETTLE_MS)
    written = [_save(page, out / "stats.png")]
    page.get_by_role("button", name="Show plots").click()
    plots = page.locator(".js-plotly-plot")
    plots.nth(2).wait_for(state="visible", timeout=UI_WAIT_MS)
    page.mouse.move(0, 0)  # no plot hovered: no toolbar, no tooltip
    page.wait_for_timeout(SETTLE_MS)  # plotly lays the plots out at the window's width
    written.append(_save(page, out / "stats_plots.png"))
    page.get_by_role("button", name="Close plots").click()
    return written


def make_pictures(out: Path, trials: int = DEFAULT_TRIALS) -> list[Path]:
    """Take the README's pictures into `out` (PICTURES, overwritten); returns the files written.

    Raises NoBrowserError when the system Chromium is missing, PicturesError when the page does
    not show what it should.
    """
    if chromium_path() is None:
        raise NoBrowserError(
            "no system Chromium found: install Debian's package (apt-get install -y chromium) "
            "or set STAND_CHROMIUM to its executable"
        )
    out.mkdir(parents=True, exist_ok=True)
    with tempfile.TemporaryDirectory(prefix="stand-pictures-") as tmp:
        user = Path(tmp) / "user"
        user.mkdir()
        with contextlib.redirect_stdout(sys.stderr):  # viser's banner: stdout lists the files
            stand = StandServer(
                Scenario(),
                port=0,
                library=ScenarioLibrary(SCENARIOS_DIR, user),
                db_path=Path(tmp) / "results.sqlite",
            )
        try:
            with sync_playwright() as pw:
                try:
                    browser = launch(pw)
                except Exception as exc:  # Playwright's Error when the executable fails
                    raise NoBrowserError(f"Chromium could not be launched: {exc}") from exc
                try:
                    page = open_page(browser, stand, height_px=HEIGHT_PX, width_px=WIDTH_PX)
                    written = stand_pictures(page, stand, out)
                    written += stats_pictures(page, stand, out, trials)
                finally:
                    browser.close()
        finally:
            stand.close()
    return written


def cmd_pictures(args: argparse.Namespace) -> int:
    """`pictures`: the README's pictures taken anew into --out (docs/ by default)."""
    trials, most = int(args.trials), BROWSER_CAMPAIGN.max_trials
    if not 1 <= trials <= most:
        print(f"error: --trials {trials}: allowed 1 to {most} (the browser's)", file=sys.stderr)
        return EXIT_BAD_INPUT
    t0 = time.monotonic()
    try:
        make_pictures(Path(args.out), trials)
    except NoBrowserError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return EXIT_BAD_INPUT
    except PicturesError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return EXIT_INTERNAL
    print(f"{len(PICTURES)} pictures in {time.monotonic() - t0:.0f} s")
    return EXIT_OK
