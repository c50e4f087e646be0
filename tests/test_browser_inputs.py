"""The panel's inputs and units in a real browser (issue 17): one unit choice in every text of
a browser, number boxes that refuse what they cannot read, every input with its label, one
mass range, a tab bar that stays where it is.
"""

from __future__ import annotations

import re
import time
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import pytest
from browser_steps import (
    ROOT,
    UI_WAIT_MS,
    choose,
    display_texts,
    open_folders,
    open_page,
    open_throttle_until,
    set_number,
    shot,
    tab,
    type_into,
)
from playwright.sync_api import Page, expect

from dynamics.scenario import Scenario
from services.library import ScenarioLibrary
from ui.stand import StandServer

TABS = ("Run", "Scenario", "Pilot", "Files", "Statistics")
METRES = re.compile(r"\d m\b")  # a distance in metres ("54.1 m below"), not "m/s" nor "mg"
TU204_RANGE = "allowed: the tu204's range, 62000 to 115000 kg (62\u2013115 t)"


@pytest.fixture
def stand(tmp_path: Path) -> Iterator[StandServer]:
    """The stand on a free port, with the shipped scenarios and a fresh user folder."""
    app = StandServer(Scenario(), port=0, library=ScenarioLibrary(ROOT / "scenarios", tmp_path))
    yield app
    app.close()


def _wait_done(stand: StandServer, page: Page, limit_s: float) -> None:
    """Wait for the session's run to end."""
    t0 = time.monotonic()
    while stand.session.run is None or not stand.session.run.done:
        assert time.monotonic() - t0 < limit_s, "the run did not end"
        page.wait_for_timeout(300)


def test_one_unit_choice_in_debrief_after_run_reason_callouts_and_scene(
    browser: Any, stand: StandServer
) -> None:
    """A trainee's rejected takeoff read in km/h, then in kt/ft; an obstacle strike read in
    kt/ft: the debrief, the after-run table, the outcome reason, the callouts, the charts and
    the cockpit display's labels all speak the browser's unit, no other."""
    page = open_page(browser, stand)
    tab(page, "Pilot")
    open_throttle_until(page, stand, 12.0, 30)
    page.get_by_role("button", name="Reject").click()
    _wait_done(stand, page, 60)
    debrief = page.get_by_text("Outcome: rejected takeoff").locator("xpath=ancestor::ul[1]")
    expect(debrief).to_contain_text("You rejected at", timeout=UI_WAIT_MS)
    expect(debrief).to_contain_text("km/h")
    reason = page.locator("#ro-reason")
    expect(reason).to_contain_text("stopped at x=", timeout=UI_WAIT_MS)
    km_h = {
        "debrief": debrief.inner_text(),
        "after the run": page.locator("#ro-after").inner_text(),
        "pilot readout": page.locator("#pilot-ro").inner_text(),
    }
    for where, text in km_h.items():
        assert " kt" not in text and " ft" not in text, (where, text)
    assert METRES.search(reason.inner_text()), reason.inner_text()
    shot(page, "i17_units_kmh_debrief")

    choose(page, "Units", "kt / ft")
    expect(debrief).to_contain_text(" kt", timeout=UI_WAIT_MS)
    expect(reason).to_contain_text(" ft", timeout=UI_WAIT_MS)
    kt_ft = {
        "debrief": debrief.inner_text(),
        "after the run": page.locator("#ro-after").inner_text(),
        "pilot readout": page.locator("#pilot-ro").inner_text(),
    }
    for where, text in kt_ft.items():
        assert "km/h" not in text and not METRES.search(text), (where, text)
    assert " ft" in kt_ft["debrief"] and " ft" in kt_ft["after the run"]
    shot(page, "i17_units_kt_debrief")

    # an obstacle strike in kt/ft: "... m below the obstacle top" was left in metres
    tab(page, "Scenario")
    set_number(page, "Obstacle height, m", 300)
    set_number(page, "Obstacle past runway end, m", 0)
    tab(page, "Run")
    choose(page, "Time acceleration", "max")
    page.get_by_role("button", name="Start takeoff").click()
    after = page.locator("#ro-after")
    expect(after).to_have_attribute("data-outcome", "obstacle_strike", timeout=60_000)
    expect(reason).to_contain_text("ft below the obstacle top", timeout=UI_WAIT_MS)
    page.wait_for_timeout(800)  # the charts follow at 5 Hz
    texts = {
        "reason": reason.inner_text(),
        "after the run": after.inner_text(),
        "readout": page.locator("#ro").inner_text(),
        "callout": page.locator("#ro-callout").inner_text(),
        "charts": " | ".join(page.locator(".u-title").all_inner_texts()),
        "display": " | ".join(display_texts(page)),
    }
    for where, text in texts.items():
        assert "km/h" not in text and not METRES.search(text), (where, text)
    assert "kt" in texts["charts"] and "ft" in texts["charts"], texts["charts"]
    assert "OBSTACLE 984 ft at" in texts["display"], texts["display"]
    assert "distance from the brake release, ft" in texts["display"]
    shot(page, "i17_units_kt_strike")

    choose(page, "Units", "km/h / m")  # and back: the same texts in km/h and m
    expect(reason).to_contain_text(" m below the obstacle top", timeout=UI_WAIT_MS)
    page.wait_for_timeout(800)
    texts = {
        "after the run": after.inner_text(),
        "readout": page.locator("#ro").inner_text(),
        "charts": " | ".join(page.locator(".u-title").all_inner_texts()),
        "display": " | ".join(display_texts(page)),
    }
    for where, text in texts.items():
        assert " kt" not in text and " ft" not in text, (where, text)
    assert "OBSTACLE 300 m at" in texts["display"], texts["display"]


def _refused(page: Page, key: str) -> Any:
    """The message beside a control that names its key."""
    return page.get_by_text(f"{key}:").first


def test_a_number_box_refuses_what_it_cannot_read_and_keeps_the_value(
    browser: Any, stand: StandServer
) -> None:
    """'abc' and '12abc' in the mass box: a message naming the field and the type's range,
    the mass kept, no run started; '1e12' is read as 1e12 (not 112) and refused with the same
    range; a fractional seed is refused, never rounded; a number clears the message."""
    page = open_page(browser, stand)
    tab(page, "Scenario")
    box = page.get_by_label("Mass, kg", exact=True)
    for text in ("abc", "12abc"):
        type_into(page, "Mass, kg", text)
        msg = _refused(page, "mass.gross_kg")
        expect(msg).to_contain_text(f"'{text}' is not a number; 90000 kept", timeout=UI_WAIT_MS)
        expect(msg).to_contain_text(TU204_RANGE)
        expect(box).to_have_value(text)  # what was typed: never another value
        assert stand.draft.data["mass"]["gross_kg"] == 90000.0
    shot(page, "i17_number_box_refused")
    tab(page, "Run")
    page.get_by_role("button", name="Start takeoff").click()
    expect(page.get_by_text("the scenario has problems")).to_be_visible(timeout=UI_WAIT_MS)
    assert stand.session.run is None
    tab(page, "Scenario")
    type_into(page, "Mass, kg", "1e12")
    msg = _refused(page, "mass.gross_kg")
    expect(msg).to_contain_text("given 1000000000000.0", timeout=UI_WAIT_MS)
    expect(msg).to_contain_text(TU204_RANGE)
    expect(box).to_have_value("1e12")
    assert stand.draft.data["mass"]["gross_kg"] == 1e12
    page.get_by_text("Inertial unit", exact=True).click()
    type_into(page, "Seed", "12.5")
    seed_msg = _refused(page, "sim.seed")
    expect(seed_msg).to_contain_text("fractional part; given 12.5", timeout=UI_WAIT_MS)
    expect(seed_msg).to_contain_text("allowed: 0 to 2147483647")
    assert stand.draft.data["sim"]["seed"] == 12.5  # refused by the model, not rounded
    type_into(page, "Seed", "7")
    type_into(page, "Mass, kg", "95000")
    expect(page.get_by_text("mass.gross_kg:")).to_have_count(0, timeout=UI_WAIT_MS)
    expect(page.get_by_text("sim.seed:")).to_have_count(0)
    expect(box).to_have_value("95000")
    assert stand.draft.valid and stand.draft.scenario is not None
    assert (stand.draft.scenario.mass.gross_kg, stand.draft.scenario.sim.seed) == (95000.0, 7)


def test_statistics_and_slider_number_boxes_never_read_another_value(
    browser: Any, stand: StandServer
) -> None:
    """The Statistics tab's boxes are read as written: '1e12' trials is 1e12, refused with
    the range, 'abc' is refused as not a number and stays in the box, nothing starts; a
    slider's number box refuses a letter (viser's box would read '1e12' as 112), visibly."""
    page = open_page(browser, stand)
    tab(page, "Statistics")
    start = page.get_by_role("button", name="Start campaign")
    type_into(page, "Trials", "1e12")
    start.click()
    expect(page.get_by_text("Trials: 1e+12 (allowed: 1 to 5000)")).to_be_visible(timeout=UI_WAIT_MS)
    type_into(page, "Trials", "abc")
    type_into(page, "Mass 3σ, % of nominal", "12abc")
    start.click()
    expect(page.get_by_text("Trials: 'abc' is not a number")).to_be_visible(timeout=UI_WAIT_MS)
    expect(page.get_by_text("Mass 3σ, %: '12abc'")).to_be_visible()
    expect(page.get_by_label("Trials", exact=True)).to_have_value("abc")
    assert stand.stats.job.status.state == "idle"
    tab(page, "Pilot")
    box = page.get_by_label("Throttle, % of takeoff thrust (value)", exact=True)
    box.click()
    box.press("End")
    page.keyboard.type("1e")
    assert "e" not in box.input_value(), box.input_value()
    expect(box).to_have_attribute("aria-invalid", "true")
    expect(box).to_have_attribute("title", re.compile("refused"))


UNLABELLED = """() => [...document.querySelectorAll(
    "input:not([type=hidden]), textarea, select, [role=slider]")]
  .filter((e) => e.getClientRects().length > 0 && e.checkVisibility())
  .filter((e) => {
    if (e.labels && [...e.labels].some((l) => l.textContent.trim())) return false;
    if ((e.getAttribute("aria-label") || "").trim()) return false;
    const ids = (e.getAttribute("aria-labelledby") || "").split(/\\s+/).filter(Boolean);
    return !ids.some((id) => (document.getElementById(id)?.textContent || "").trim());
  })
  .map((e) => e.outerHTML.slice(0, 160))"""


def test_every_visible_input_has_its_label(browser: Any, stand: StandServer) -> None:
    """In every tab, every folder open, each visible input has an accessible label; 'Save
    as', 'Seed' and 'Replay at, s' are found by their labels."""
    page = open_page(browser, stand)
    for name in TABS:
        tab(page, name)
        open_folders(page)
        page.wait_for_timeout(300)
        missing = page.evaluate(UNLABELLED)
        assert not missing, (name, missing)
        if name == "Run":
            expect(page.get_by_role("slider", name="Replay at, s", exact=True)).to_be_visible()
        elif name == "Scenario":
            expect(page.get_by_label("Seed", exact=True)).to_have_value("0")
        elif name == "Files":
            expect(page.get_by_label("Save as", exact=True)).to_have_value(stand.loaded_name)
    shot(page, "i17_labels_files")


def _tooltip(page: Page, label: str) -> str:
    """The hint a control shows when the pointer rests on it."""
    page.get_by_label(label, exact=True).hover()
    tip = page.get_by_role("tooltip")
    expect(tip).to_be_visible(timeout=UI_WAIT_MS)
    text = tip.inner_text()
    page.mouse.move(0, 0)
    page.wait_for_timeout(300)
    return text


def test_the_mass_has_one_range_the_type_s_in_hint_and_message(
    browser: Any, stand: StandServer
) -> None:
    """The mass's hint and its message name the aircraft type's range (62-115 t for the
    tu204), whether the value is outside the type's range or the field's own bounds; another
    type, its range."""
    page = open_page(browser, stand)
    tab(page, "Scenario")
    assert TU204_RANGE in _tooltip(page, "Mass, kg")
    for mass in (300000, 600000):  # outside the type's range; outside the field's bounds
        set_number(page, "Mass, kg", mass)
        msgs = page.get_by_text("mass.gross_kg:")
        expect(msgs).to_have_count(1, timeout=UI_WAIT_MS)
        expect(msgs).to_have_text(f"\u26a0 mass.gross_kg: given {mass:.1f}; {TU204_RANGE}")
    shot(page, "i17_mass_range")
    choose(page, "Aircraft", "737")
    expected = "allowed: the 737's range, 42000 to 70000 kg (42\u201370 t)"
    expect(page.get_by_text("mass.gross_kg:")).to_have_text(
        f"\u26a0 mass.gross_kg: given 600000.0; {expected}", timeout=UI_WAIT_MS
    )
    assert expected in _tooltip(page, "Mass, kg")


@pytest.mark.parametrize("size", [(1280, 800), (1600, 1000)])
def test_the_tab_bar_stays_on_one_row(
    browser: Any, stand: StandServer, size: tuple[int, int]
) -> None:
    """Selecting each tab in turn leaves the tab bar where it was: one row, same box."""
    page = open_page(browser, stand, height_px=size[1], width_px=size[0])
    bar = page.get_by_role("tablist").first
    first = bar.bounding_box()
    assert first is not None
    for name in (*TABS, "Run"):
        tab(page, name)
        page.wait_for_timeout(200)
        assert bar.bounding_box() == first, name
        tops = {
            round((page.get_by_role("tab", name=n).bounding_box() or {"y": -1.0})["y"])
            for n in TABS
        }
        assert len(tops) == 1, (name, tops)  # every tab on one row
    shot(page, f"i17_tabs_{size[0]}")
