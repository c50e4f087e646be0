"""Honest end states in a real browser (issue 17, item 2): once a run has ended the annunciator
and the after-run table say what happened in words, the outcome has its own marker on the
profile, a reject by the trainee is named as the trainee's, "not judging" says why.
"""

from __future__ import annotations

import time
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import pytest
from browser_steps import (
    ROOT,
    UI_WAIT_MS,
    choose,
    display_overlaps,
    display_texts,
    open_page,
    open_throttle_until,
    shot,
    tab,
)
from playwright.sync_api import Page, expect

from dynamics.scenario import Scenario
from dynamics.scenario_input import load_scenario
from services.library import ScenarioLibrary
from ui.stand import StandServer

RAW_OUTCOMES = ("obstacle_strike", "rejected_stopped", "rejected_overrun", "runway_excursion")
DEFICIT_WORDS = "acceleration below the card"


def _stand(sc: Scenario, tmp_path: Path) -> StandServer:
    return StandServer(sc, port=0, library=ScenarioLibrary(ROOT / "scenarios", tmp_path))


@pytest.fixture
def stand(tmp_path: Path) -> Iterator[StandServer]:
    """The stand on its defaults (90 t, 3000 m, the obstacle cleared)."""
    app = _stand(Scenario(), tmp_path)
    yield app
    app.close()


def _run_to_the_end(page: Page, stand: StandServer) -> dict[str, Any]:
    """Start the takeoff at full speed and wait for the after-run table; the summary."""
    choose(page, "Time acceleration", "max")
    page.get_by_role("button", name="Start takeoff").click()
    expect(page.locator("#ro-after")).to_be_visible(timeout=90_000)
    run = stand.session.run
    assert run is not None and run.result is not None and run.end is not None
    return run.result.summary


def _check_end(page: Page, stand: StandServer, words: str, label: str, name: str) -> None:
    """The annunciator and the after-run outcome row say `words`, no raw identifier; the
    profile shows the outcome's marker labelled `label`."""
    head = page.locator("#ro-advisory-head")
    expect(head).to_have_text(words, timeout=UI_WAIT_MS)
    expect(page.locator("#ro-outcome")).to_have_text(words)
    after = page.locator("#ro-after").inner_text()
    box = page.locator("#ro-advisory").inner_text()
    for raw in RAW_OUTCOMES:
        assert raw not in after and raw not in box, (raw, after, box)
    expect(page.locator("#ro-advisory-second")).to_contain_text("advisory at the end:")
    assert "CONTINUE" not in box and "STOP" not in box.replace("STOPPED", ""), box
    deadline = time.monotonic() + 10.0
    while not any(label in text for text in display_texts(page)):  # the cockpit display's
        assert time.monotonic() < deadline, (label, display_texts(page))
        page.wait_for_timeout(200)
    assert not display_overlaps(page), display_overlaps(page)  # the end's marker among the rest
    shot(page, name)


def test_engine_failure_that_strikes_the_obstacle_says_so(browser: Any, tmp_path: Path) -> None:
    """105 t, the left engine failing at V1, the 100 m obstacle 1000 m past the runway end:
    an obstacle strike, said so in the box (not 'GO (past V1) - ENERGY SHORT ... CONTINUE'),
    in the outcome row and with a STRIKE marker; in kt/ft too."""
    stand = _stand(load_scenario(ROOT / "scenarios" / "engine_failure_v1_105t.toml"), tmp_path)
    try:
        page = open_page(browser, stand)
        s = _run_to_the_end(page, stand)
        assert s["outcome"] == "obstacle_strike"
        below = -s["obstacle_clearance_m"]
        _check_end(
            page,
            stand,
            f"OBSTACLE STRIKE \u2014 {below:.0f} m below the obstacle top",
            f"STRIKE {below:.0f} m below",
            "i17_end_obstacle_strike",
        )
        choose(page, "Units", "kt / ft")
        expect(page.locator("#ro-advisory-head")).to_have_text(
            f"OBSTACLE STRIKE \u2014 {below / 0.3048:.0f} ft below the obstacle top",
            timeout=UI_WAIT_MS,
        )
        expect(page.locator("#ro-outcome")).to_contain_text("ft below the obstacle top")
    finally:
        stand.close()


def test_automatic_reject_says_who_and_where_it_stopped(browser: Any, tmp_path: Path) -> None:
    """The scenario's reject after an engine failure at 200 km/h: 'REJECTED (engine failure)
    - stopped at ..., ... before the runway end', never the deficit's words; a STOPPED marker."""
    stand = _stand(load_scenario(ROOT / "scenarios" / "rejected_takeoff_90t.toml"), tmp_path)
    try:
        page = open_page(browser, stand)
        s = _run_to_the_end(page, stand)
        assert s["outcome"] == "rejected_stopped"
        x = next(e["x_m"] for e in s["events"] if e["name"] == "stopped")
        rest = 3000.0 - x
        _check_end(
            page,
            stand,
            f"REJECTED (engine failure) \u2014 stopped at {x:.0f} m, {rest:.0f} m before "
            "the runway end",
            f"STOPPED {x:.0f} m",
            "i17_end_automatic_reject",
        )
        assert DEFICIT_WORDS not in page.locator("#ro").inner_text()
    finally:
        stand.close()


def test_cleared_run_says_how_high_it_passed(browser: Any, stand: StandServer) -> None:
    """The defaults: 'CLEARED - obstacle passed ... above' and a CLEARED marker."""
    page = open_page(browser, stand)
    s = _run_to_the_end(page, stand)
    assert s["outcome"] == "cleared"
    c = s["obstacle_clearance_m"]
    _check_end(
        page,
        stand,
        f"CLEARED \u2014 obstacle passed {c:.0f} m above",
        f"CLEARED +{c:.0f} m",
        "i17_end_cleared",
    )


def test_trainee_reject_is_named_the_pilot_s(browser: Any, stand: StandServer) -> None:
    """Pilot mode: before the throttle the box says why it is not judging; after the
    trainee's reject the box, the Pilot tab and the debrief say the pilot rejected and where
    it stopped, never 'acceleration below the card'; a STOPPED marker."""
    page = open_page(browser, stand)
    tab(page, "Pilot")

    def not_judging_yet() -> None:
        expect(page.locator("#pilot-advisory-head")).to_have_text(
            "not judging: takeoff thrust not set", timeout=UI_WAIT_MS
        )

    open_throttle_until(page, stand, 35.0, 40, not_judging_yet)
    page.get_by_role("button", name="Reject").click()
    expect(page.locator("#pilot-advisory-head")).to_have_text(
        "REJECT BY THE PILOT", timeout=UI_WAIT_MS
    )
    t0 = time.monotonic()
    while stand.session.run is not None and not stand.session.run.done:
        assert time.monotonic() - t0 < 90
        assert DEFICIT_WORDS not in page.locator("#pilot-ro").inner_text()
        page.wait_for_timeout(300)
    run = stand.session.run
    assert run is not None and run.result is not None
    s = run.result.summary
    assert s["outcome"] == "rejected_stopped"
    x = next(e["x_m"] for e in s["events"] if e["name"] == "stopped")
    words = (
        f"REJECTED BY THE PILOT \u2014 stopped at {x:.0f} m, {3000.0 - x:.0f} m before "
        "the runway end"
    )
    expect(page.locator("#pilot-advisory-head")).to_have_text(words, timeout=UI_WAIT_MS)
    expect(page.locator("#pilot-advisory-second")).to_have_text(
        "advisory at the end: not judging: airspeed below 54 km/h"
    )
    debrief = page.get_by_text("Outcome: rejected takeoff by the pilot").locator(
        "xpath=ancestor::ul[1]"
    )
    expect(debrief).to_contain_text(f"stopped at {x:.0f} m", timeout=UI_WAIT_MS)
    assert DEFICIT_WORDS not in debrief.inner_text()
    tab(page, "Run")
    _check_end(page, stand, words, f"STOPPED {x:.0f} m", "i17_end_trainee_reject")
    assert DEFICIT_WORDS not in page.locator("#ro").inner_text()
