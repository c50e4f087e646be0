"""Measured navigation in the browser stand (Debian's Chromium, headless, driven by Playwright):
the Navigation folder's fields, the coasting cue while the satellite fixes are away, and the
estimator against the truth after the run; an ideal-mode run says the monitor read the truth.
"""

from __future__ import annotations

import math
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import pytest
from browser_steps import ROOT, UI_WAIT_MS, choose, open_page, set_number, shot, tab
from playwright.sync_api import Page, expect

from dynamics.scenario import Scenario
from dynamics.scenario_input import derive
from services.library import ScenarioLibrary
from services.takeoff_run import run_scenario
from ui.indicator_view import COAST_LABEL, NAV_IDEAL, NAV_TITLE
from ui.profile import COASTING_LABEL
from ui.stand import StandServer

DROPOUT_START_S = 10.0
DROPOUT_S = 5.0
WIND = {"weather.wind_speed_mps": 8.0, "weather.wind_from_deg": 30.0}
"""A wind 30 degrees off the nose: a headwind and a crosswind from the right."""
MEASURED = {
    **WIND,
    "prediction.navigation.mode": "measured",
    "prediction.navigation.dropout_start_s": DROPOUT_START_S,
    "prediction.navigation.dropout_s": DROPOUT_S,
}
"""The scenario the panel composes: the default one, measured, with a satellite dropout."""
WATCH_COASTING = """() => {
  window.__coasting = [];
  new MutationObserver(() => {
    const e = document.getElementById('ro-coasting');
    if (e && window.__coasting.length < 100) window.__coasting.push(e.textContent);
  }).observe(document.body, {subtree: true, childList: true, characterData: true});
}"""
"""Records every text of the coasting cue the page shows (a live cue lasts a second or so)."""


@pytest.fixture
def stand(tmp_path: Path) -> Iterator[StandServer]:
    """The stand on a free port, with the shipped scenarios and a fresh user folder."""
    app = StandServer(Scenario(), port=0, library=ScenarioLibrary(ROOT / "scenarios", tmp_path))
    yield app
    app.close()


def set_text(page: Page, label: str, value: str) -> None:
    """Type into a text box (viser's text box carries no id for its label: the row's input)."""
    box = page.locator(f"xpath=//label[normalize-space()='{label}']/following::input[1]")
    box.fill(value)
    box.press("Tab")
    page.wait_for_timeout(200)


def si(page: Page, element_id: str) -> float:
    """The SI value an element of the page carries."""
    return float(page.locator(f"#{element_id}").get_attribute("data-si") or "nan")


def test_a_dropout_shows_coasting_and_the_estimates_against_the_truth(
    browser: Any, stand: StandServer
) -> None:
    """Measured mode with a 5 s satellite dropout at 10 s: the fields' messages name them, the
    coasting cue shows while the fixes are away, and after the run the estimated-against-true
    charts and note carry the run's own figures (those of the same scenario run headless)."""
    page = open_page(browser, stand)
    tab(page, "Scenario")
    page.get_by_text("Climate", exact=True).click()
    set_number(page, "Wind, m/s", WIND["weather.wind_speed_mps"])
    set_number(page, "Wind from, deg", WIND["weather.wind_from_deg"])
    page.get_by_text("Navigation", exact=True).click()
    choose(page, "Navigation mode", "measured")
    # a dropout without its start, then a start that is no number: field-named messages
    set_number(page, "Satellite dropout length, s", DROPOUT_S)
    expect(page.get_by_text("a dropout needs its start").first).to_be_visible(timeout=UI_WAIT_MS)
    set_text(page, "Satellite dropout start, s", "soon")
    expect(page.get_by_text("prediction.navigation.dropout_start_s:").first).to_be_visible(
        timeout=UI_WAIT_MS
    )
    shot(page, "nav_1_bad_values")
    set_text(page, "Satellite dropout start, s", f"{DROPOUT_START_S:g}")
    expect(page.get_by_text("prediction.navigation.")).to_have_count(0, timeout=UI_WAIT_MS)
    assert stand.draft.valid and stand.draft.scenario is not None
    nav = stand.draft.scenario.prediction.navigation
    assert (nav.mode, nav.dropout_start_s, nav.dropout_s) == ("measured", 10.0, 5.0)
    assert stand.draft.scenario.weather.wind_speed_mps == WIND["weather.wind_speed_mps"]
    shot(page, "nav_2_fields")

    tab(page, "Run")
    page.evaluate(WATCH_COASTING)
    choose(page, "Time acceleration", "8")
    page.get_by_role("button", name="Start takeoff").click()
    expect(page.locator("#ro-after")).to_be_visible(timeout=60_000)
    run = stand.session.run
    assert run is not None and run.result is not None
    s = run.result.summary
    # the cue showed while the fixes were away, and is gone since they came back
    seen = page.evaluate("window.__coasting")
    assert seen and all(COASTING_LABEL in text for text in seen), seen
    expect(page.locator("#ro-coasting")).to_have_count(0)
    coasting_t = [f.t_s for f in run.frames if f.coasting]
    assert DROPOUT_START_S < coasting_t[0] < DROPOUT_START_S + 1.5
    assert coasting_t[-1] < DROPOUT_START_S + DROPOUT_S + 1.0
    assert DROPOUT_S - 1.0 < s["coasting_s"] <= DROPOUT_S

    # the note's figures are the summary's, in the panel's units
    note = page.locator("#nav-note")
    expect(note).to_have_attribute("data-mode", "measured", timeout=UI_WAIT_MS)
    assert si(page, "nav-x_error") == pytest.approx(s["x_error_at_tvv_m"], abs=1e-3)
    assert si(page, "nav-wind_error") == pytest.approx(s["mean_wind_error_at_v1_mps"], abs=1e-3)
    assert si(page, "nav-coasting") == pytest.approx(s["coasting_s"], abs=1e-3)
    expect(page.locator("#nav-coasting")).to_have_text(f"{s['coasting_s']:.1f} s")
    expect(page.locator("#ro-nav_coasting")).to_contain_text(f"{s['coasting_s']:.1f} s")
    # the charts: the coasting stretch shaded and named, in the title and the legend
    title = page.get_by_text(f"{NAV_TITLE}: X error, m")
    expect(title).to_be_visible(timeout=UI_WAIT_MS)
    assert f"coasting {s['coasting_s']:.1f} s shaded, {coasting_t[0]:.1f}-" in title.inner_text()
    expect(page.get_by_text(COAST_LABEL).first).to_be_attached()
    # the true mean wind in runway axes beside the estimate: 8 m/s from 30 degrees off the nose
    along_mps, across_mps = run.result.constants.reported_wind_mps or (0.0, 0.0)
    assert along_mps == pytest.approx(-8.0 * math.cos(math.radians(30.0)), abs=1e-6)
    wind_title = page.get_by_text(f"{NAV_TITLE}: mean wind, km/h")
    expect(wind_title).to_contain_text(
        f"true {along_mps * 3.6:.1f} km/h along, {across_mps * 3.6:.1f} km/h across"
    )
    title.scroll_into_view_if_needed()
    shot(page, "nav_3_estimated_against_true")
    page.get_by_text("across true").first.scroll_into_view_if_needed()  # the legend
    shot(page, "nav_3b_mean_wind")
    # the same scenario run headless gives the same estimator figures
    r = run_scenario(derive(Scenario(), MEASURED))
    for k in ("x_error_at_tvv_m", "mean_wind_error_at_v1_mps", "coasting_s"):
        assert s[k] == pytest.approx(r.summary[k], abs=0.01), k
    # pilots read feet and knots
    choose(page, "Units", "kt / ft")
    expect(page.get_by_text(f"{NAV_TITLE}: X error, ft")).to_be_visible(timeout=UI_WAIT_MS)
    expect(page.get_by_text(f"{NAV_TITLE}: mean wind, kt")).to_be_visible()
    expect(page.locator("#nav-x_error")).to_contain_text(" ft")
    shot(page, "nav_4_pilot_units")
    # replayed in the middle of the dropout, the cue shows again (and goes back to live)
    page.get_by_text("Replay the last run", exact=True).click()
    at = page.locator(
        "xpath=//label[normalize-space()='Replay at, s']/following::input[not(@type='hidden')][1]"
    )
    at.fill(f"{DROPOUT_START_S + DROPOUT_S / 2:g}")
    at.press("Tab")
    expect(page.locator("#ro-state")).to_contain_text("(REPLAY)", timeout=UI_WAIT_MS)
    expect(page.locator("#ro-coasting")).to_contain_text(COASTING_LABEL)
    page.wait_for_timeout(500)  # the 3D view's label follows at its own rate
    shot(page, "nav_5_replay_coasting")
    page.get_by_role("button", name="Live", exact=True).click()
    expect(page.locator("#ro-coasting")).to_have_count(0, timeout=UI_WAIT_MS)


def test_an_ideal_run_says_the_monitor_read_the_truth(browser: Any, stand: StandServer) -> None:
    """In ideal mode (the default) no cue and no estimate charts: a line says the monitor read
    the model's truth, and how to see estimates."""
    page = open_page(browser, stand)
    page.evaluate(WATCH_COASTING)
    choose(page, "Time acceleration", "max")
    page.get_by_role("button", name="Start takeoff").click()
    expect(page.locator("#ro-after")).to_be_visible(timeout=60_000)
    note = page.locator("#nav-note")
    expect(note).to_have_attribute("data-mode", "ideal", timeout=UI_WAIT_MS)
    expect(note).to_contain_text(NAV_IDEAL)
    expect(page.get_by_text(f"{NAV_TITLE}: X error")).to_have_count(0)
    assert page.evaluate("window.__coasting") == []
    run = stand.session.run
    assert run is not None and run.result is not None
    assert "coasting_s" not in run.result.summary
    expect(page.locator("#ro-nav_coasting")).to_have_count(0)
