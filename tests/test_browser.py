"""The browser stand in a real browser: Debian's Chromium, headless, driven by Playwright.

Screenshots are kept in artifacts/browser/ (ignored); the README's pictures are taken by
`python -m app pictures`.
"""

from __future__ import annotations

import json
import subprocess
import sys
import time
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from browser_steps import (
    ROOT,
    UI_WAIT_MS,
    choose,
    open_page,
    open_throttle_until,
    set_number,
    shot,
    tab,
)
from playwright.sync_api import expect

from dynamics.scenario import Scenario
from dynamics.scenario_input import derive, load_scenario
from services.library import ScenarioLibrary
from services.takeoff_run import run_scenario
from ui.indicator_view import NX_WAITING
from ui.stand import StandServer


@pytest.fixture
def stand(tmp_path: Path) -> Iterator[StandServer]:
    """The stand on a free port, with the shipped scenarios and a fresh user folder."""
    app = StandServer(Scenario(), port=0, library=ScenarioLibrary(ROOT / "scenarios", tmp_path))
    yield app
    app.close()


def cli_summary(*sets: str, scenario: str | None = None) -> dict[str, Any]:
    """`python -m app run --json` on the same scenario."""
    args = [sys.executable, "-m", "app", "run", "--json"]
    if scenario:
        args.insert(4, scenario)
    for s in sets:
        args += ["--set", s]
    out = subprocess.run(args, cwd=ROOT, capture_output=True, text=True, check=True)
    return dict(json.loads(out.stdout))


def test_change_mass_start_and_xtvv_matches_the_cli(browser: Any, stand: StandServer) -> None:
    """Load, change the mass, start: the X_TVV marker's number is the CLI's X_TVV."""
    page = open_page(browser, stand)
    shot(page, "1_opened")
    expect(page.locator("#ro-state")).to_contain_text("READY")
    expect(page.locator("#ro-disclaimer")).to_contain_text("not certified")
    tab(page, "Scenario")
    set_number(page, "Mass, kg", 95000)
    tab(page, "Run")
    choose(page, "Time acceleration", "32")
    page.get_by_role("button", name="Start takeoff").click()
    tvv = page.locator("#ro-tvv")
    expect(tvv).to_contain_text("REACHED", timeout=60_000)
    shot(page, "2_tvv_reached")
    shown = float(tvv.get_attribute("data-si") or "nan")
    cli = cli_summary("mass.gross_kg=95000")
    assert shown == pytest.approx(cli["x_tvv_m"], abs=1e-3)
    assert f"{cli['x_tvv_m']:.0f} m" in tvv.inner_text()
    # after the run: the true points beside the predicted ones
    after = page.locator("#ro-after")
    expect(after).to_be_visible(timeout=60_000)
    expect(page.locator("#ro-dp_true")).to_contain_text(f"{cli['x_dp_true_m']:.0f} m")
    assert after.get_attribute("data-outcome") == cli["outcome"]
    shot(page, "3_after_run")
    page.get_by_text("Airspeed CAS, km/h (actual, commanded)").scroll_into_view_if_needed()
    shot(page, "3b_charts")
    # pilots read knots and feet
    choose(page, "Units", "kt / ft")
    expect(page.locator("#ro-cas")).to_contain_text("kt")
    expect(page.locator("#ro-tvv")).to_contain_text(f"{cli['x_tvv_m'] / 0.3048:.0f} ft")
    shot(page, "4_pilot_units")


def test_the_unit_s_n_x_is_shown_against_the_truth_after_a_run(
    browser: Any, stand: StandServer
) -> None:
    """Choose the MS9010 unit in the panel and run: after the run the n_x chart shows the
    unit's measurement against the truth, its error's mean and spread those of the same
    scenario run headless."""
    page = open_page(browser, stand)
    tab(page, "Scenario")
    page.get_by_text("Inertial unit", exact=True).click()
    choose(page, "Unit grade", "ms9010")
    tab(page, "Run")
    expect(page.get_by_text(NX_WAITING)).to_be_visible(timeout=UI_WAIT_MS)
    choose(page, "Time acceleration", "32")
    page.get_by_role("button", name="Start takeoff").click()
    expect(page.locator("#ro-after")).to_be_visible(timeout=90_000)
    title = page.get_by_text("ms9010 unit against the truth")
    expect(title).to_be_visible(timeout=UI_WAIT_MS)
    title.scroll_into_view_if_needed()
    shot(page, "5_nx_measured_against_true")
    r = run_scenario(derive(Scenario(), {"prediction.sensor": "ms9010"}))
    err_mg = (r.series["nx_measured"] - r.series["nx"]) * 1e3
    assert f"error {np.mean(err_mg):+.2f} mg mean, {np.std(err_mg):.2f} mg sd" in title.inner_text()


def test_second_browser_sees_the_run_and_cannot_change_it(browser: Any, stand: StandServer) -> None:
    """The operator's run shows live in a second browser, whose panel is read-only."""
    op = open_page(browser, stand)
    expect(op.get_by_text("You are the operator.")).to_be_visible()
    viewer = open_page(browser, stand)
    expect(viewer.get_by_text("another browser is the operator")).to_be_visible()
    expect(viewer.get_by_role("button", name="Start takeoff")).to_be_disabled()
    tab(viewer, "Scenario")
    expect(viewer.get_by_label("Mass, kg", exact=True)).to_be_disabled()
    tab(viewer, "Run")
    op.get_by_role("button", name="Start takeoff").click()
    expect(viewer.locator("#ro-state")).to_contain_text("RUNNING", timeout=UI_WAIT_MS)
    expect(viewer.locator("#ro-tvv")).to_contain_text("REACHED", timeout=60_000)
    expect(op.locator("#ro-tvv")).to_contain_text("REACHED", timeout=UI_WAIT_MS)
    assert viewer.locator("#ro-tvv").get_attribute("data-si") == op.locator(
        "#ro-tvv"
    ).get_attribute("data-si")
    # a forced click on the disabled button changes nothing
    gen = stand.session.generation
    viewer.get_by_role("button", name="Start takeoff").click(force=True)
    viewer.wait_for_timeout(300)
    assert stand.session.generation == gen
    shot(viewer, "5_viewer")
    # the operator leaves: the viewer can take control
    op.context.close()
    viewer.get_by_role("button", name="Take control").click()
    expect(viewer.get_by_text("You are the operator.")).to_be_visible(timeout=UI_WAIT_MS)
    expect(viewer.get_by_role("button", name="Start takeoff")).to_be_enabled()


def test_bad_value_shows_its_message_and_starts_nothing(browser: Any, stand: StandServer) -> None:
    """A mass out of range: its message beside the control, and Start starts nothing."""
    page = open_page(browser, stand)
    tab(page, "Scenario")
    set_number(page, "Mass, kg", 600000)
    msg = page.get_by_text("mass.gross_kg:")
    expect(msg.first).to_be_visible(timeout=UI_WAIT_MS)
    expect(msg.first).to_contain_text("allowed: the tu204's range, 62000 to 115000 kg")
    shot(page, "6_bad_value")
    tab(page, "Run")
    page.get_by_role("button", name="Start takeoff").click()
    expect(page.get_by_text("the scenario has problems")).to_be_visible(timeout=UI_WAIT_MS)
    page.wait_for_timeout(500)
    assert stand.session.run is None
    expect(page.locator("#ro-state")).to_contain_text("READY")
    # fixing it clears the message and the run starts
    tab(page, "Scenario")
    set_number(page, "Mass, kg", 90000)
    expect(page.get_by_text("mass.gross_kg:")).to_have_count(0, timeout=UI_WAIT_MS)


def test_save_load_and_the_saved_file_runs_the_same(
    browser: Any, stand: StandServer, tmp_path: Path
) -> None:
    """Compose in the browser, save to the user folder, run the file with the CLI: same result."""
    page = open_page(browser, stand)
    tab(page, "Files")
    choose(page, "Scenario", "table1_105t_energetic (shipped)")
    page.get_by_role("button", name="Load").click()
    expect(page.get_by_text("loaded table1_105t_energetic")).to_be_visible(timeout=UI_WAIT_MS)
    tab(page, "Scenario")
    expect(page.get_by_label("Mass, kg", exact=True)).to_have_value("105000", timeout=UI_WAIT_MS)
    set_number(page, "Obstacle height, m", 60)
    tab(page, "Files")
    name_box = page.get_by_label("Save as", exact=True)
    name_box.fill("table1_105t_energetic")
    name_box.press("Tab")
    page.wait_for_timeout(200)
    page.get_by_role("button", name="Save to my scenarios").click()
    expect(page.get_by_text("is a shipped scenario")).to_be_visible(timeout=UI_WAIT_MS)
    name_box.fill("browser_case")
    name_box.press("Tab")
    page.wait_for_timeout(200)
    page.get_by_role("button", name="Save to my scenarios").click()
    expect(page.get_by_text("saved ")).to_be_visible(timeout=UI_WAIT_MS)
    saved = tmp_path / "browser_case.toml"
    sc = load_scenario(saved)
    assert (sc.mass.gross_kg, sc.obstacle.height_m, sc.procedure.style) == (
        105000.0,
        60.0,
        "energetic",
    )
    cli = cli_summary(scenario=str(saved))
    tab(page, "Run")
    choose(page, "Time acceleration", "max")
    page.get_by_role("button", name="Start takeoff").click()
    expect(page.locator("#ro-after")).to_be_visible(timeout=60_000)
    assert stand.session.run is not None and stand.session.run.result is not None
    s = stand.session.run.result.summary
    for k in ("outcome", "x_tvv_m", "x_v1_m", "obstacle_clearance_m"):
        assert s[k] == cli[k], k


def test_pilot_mode_reject_and_debrief(browser: Any, stand: StandServer) -> None:
    """A trainee opens the throttle at x1, rejects early, and reads the debrief."""
    page = open_page(browser, stand)
    tab(page, "Pilot")
    open_throttle_until(page, stand, 15.0, 30)
    page.get_by_role("button", name="Reject").click()
    t0 = time.monotonic()
    while stand.session.run is not None and not stand.session.run.done:
        assert time.monotonic() - t0 < 60
        page.wait_for_timeout(300)
    assert stand.session.run is not None and stand.session.run.result is not None
    assert stand.session.run.result.summary["outcome"] == "rejected_stopped"
    expect(page.locator("#ro-after")).to_have_attribute("data-outcome", "rejected_stopped")
    lines = stand.debrief_lines("si")
    assert lines, "no debrief"
    expect(page.get_by_text(lines[0][:30], exact=False).first).to_be_visible(timeout=UI_WAIT_MS)
    shot(page, "7_pilot_debrief")
