"""The Statistics tab and "Take control" with the operator token, in a real browser.

Debian's Chromium, headless, driven by Playwright, on a real stand (viser), a real SQLite
results file and real takeoffs (JSBSim) run by the campaign's own child process. The numbers
shown are checked against `services.campaign.stats_summary` read from the same file.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

from browser_steps import ARTIFACTS, UI_WAIT_MS, choose, set_number, tab
from browser_steps import open_page as _open_page
from playwright.sync_api import Page, expect

from dynamics.scenario import Scenario
from services.auth import AccessPolicy
from services.results import ResultsDB
from services.stats_campaign import StatsOptions, run_stats_campaign, stats_summary
from ui.stand import StandServer
from ui.stats_html import campaign_label

TOKEN = "a-long-test-token"


def open_page(browser: Any, stand: StandServer) -> Page:
    """A taller window: the Statistics tab's plots below its numbers."""
    return _open_page(browser, stand, height_px=1000)


def text_box(page: Page, label: str) -> Any:
    """viser's text box: its label's row holds the input (the label has no input id)."""
    return page.locator(f"xpath=//label[normalize-space()='{label}']/following::input[1]")


def test_statistics_tab_runs_shows_and_browses_campaigns(browser: Any, tmp_path: Path) -> None:
    """Set up a small campaign in the browser, start it, follow it to its end: the numbers
    shown are stats_summary's of the same file, the plots are drawn; an earlier campaign
    picked in the list shows its own numbers; a read-only browser cannot start one."""
    db_path = tmp_path / "results.sqlite"
    db = ResultsDB(db_path)
    earlier = run_stats_campaign(Scenario(), StatsOptions(trials=40), db, seed=11, workers=1)
    stand = StandServer(Scenario(), port=0, db_path=db_path)
    try:
        page = open_page(browser, stand)
        viewer = open_page(browser, stand)
        tab(page, "Statistics")
        # out of range: a clear message, nothing started
        set_number(page, "Trials", 0)
        page.get_by_role("button", name="Start campaign").click()
        expect(page.get_by_text("Trials: 0 (allowed: 1 to 5000)")).to_be_visible(timeout=UI_WAIT_MS)
        assert stand.stats.job.status.state == "idle"
        set_number(page, "Trials", 8)
        set_number(page, "Mass 3σ, % of nominal", 6)
        page.get_by_role("button", name="Start campaign").click()
        progress = page.locator("#st-progress")
        expect(progress).to_have_attribute("data-state", "done", timeout=60_000)
        expect(page.locator("#st-done")).to_have_text("8 / 8")
        expect(progress).to_contain_text("(drawn)")  # the empty seed was drawn, and shown
        cid = progress.get_attribute("data-campaign") or ""
        seed = int(progress.get_attribute("data-seed") or "-1")
        camp = db.campaign(cid)
        assert camp is not None and camp.trials == 8 and camp.seed == seed
        assert camp.options["mass_3sigma_pct"] == 6.0
        expected = stats_summary(db, camp)
        assert expected["stored"] == 8
        summary = page.locator("#st-summary")
        expect(summary).to_have_attribute("data-campaign", cid, timeout=UI_WAIT_MS)
        for key in ("mean", "std", "skewness", "kurtosis"):
            unit = " m" if key in ("mean", "std") else ""
            expect(page.locator(f"#st-{key}")).to_have_text(f"{expected[key]['value']:.2f}{unit}")
        expect(page.locator("#st-kurt-normal")).to_have_attribute(
            "data-differs", str(expected["kurtosis_differs_from_normal"]).lower()
        )
        # the three plots: density with its kernel estimate, distribution function, zones
        plots = page.locator(".js-plotly-plot")
        expect(plots).to_have_count(3, timeout=UI_WAIT_MS)
        expect(page.get_by_text("Probability density of the X_TVV error")).to_be_visible()
        expect(page.get_by_text("Distribution function", exact=True)).to_be_visible()
        expect(page.get_by_text("5-zone histogram", exact=True)).to_be_visible()
        # the zone bounds are the browser's: the counts follow stats_summary's
        set_number(page, "Centre zone, ± σ", 0.5)
        z = stats_summary(db, camp, zones=(0.5, 2.0))["zones"]
        zones = page.locator("#st-zones")
        expect(page.locator("#st-summary")).to_contain_text("±0.5 σ", timeout=UI_WAIT_MS)
        cells = zones.locator("tr").nth(2).locator("td")  # the centre zone
        expect(cells.nth(2)).to_have_text(str(z["counts"][2]))
        # browse: the earlier campaign (made headless beforehand) shows its own numbers
        row = next(c for c in db.campaigns() if c["id"] == earlier.id)
        choose(page, "Campaign", campaign_label(row))
        expect(summary).to_have_attribute("data-campaign", earlier.id, timeout=UI_WAIT_MS)
        old = stats_summary(db, earlier, zones=(0.5, 2.0))
        expect(page.locator("#st-mean")).to_have_text(f"{old['mean']['value']:.2f} m")
        expect(page.locator("#st-std")).to_have_text(f"{old['std']['value']:.2f} m")
        expect(plots).to_have_count(3)
        ARTIFACTS.mkdir(parents=True, exist_ok=True)
        page.set_viewport_size({"width": 1400, "height": 1700})
        page.get_by_text("New campaign", exact=True).click()  # fold the set-up for the picture
        page.locator("#st-summary").scroll_into_view_if_needed()
        page.wait_for_timeout(800)
        page.screenshot(path=str(ARTIFACTS / "stats.png"))  # docs/stats.png is copied by hand
        # the read-only browser saw the campaign run but cannot start one
        tab(viewer, "Statistics")
        expect(viewer.locator("#st-progress")).to_have_attribute("data-campaign", cid)
        start = viewer.get_by_role("button", name="Start campaign")
        expect(start).to_be_disabled()
        start.click(force=True)
        viewer.wait_for_timeout(500)
        assert stand.stats.job.status.campaign_id == cid
        assert len(db.campaigns()) == 2
    finally:
        stand.close()


def test_take_control_needs_the_operator_token(browser: Any, tmp_path: Path) -> None:
    """Bound beyond loopback: read-only at first; a wrong token is refused with a message,
    the right one grants control; the token is not left anywhere in the page."""
    stand = StandServer(
        Scenario(),
        host="0.0.0.0",
        port=0,
        db_path=tmp_path / "r.sqlite",
        access=AccessPolicy("0.0.0.0", TOKEN),
    )
    try:
        page = open_page(browser, stand)
        expect(page.get_by_text("take control with the operator token")).to_be_visible(
            timeout=UI_WAIT_MS
        )
        expect(page.get_by_role("button", name="Start takeoff")).to_be_disabled()
        assert stand.operator is None
        page.get_by_role("button", name="Take control").click()
        box = text_box(page, "Operator token")
        expect(box).to_be_visible(timeout=UI_WAIT_MS)
        assert box.evaluate("e => getComputedStyle(e).webkitTextSecurity") == "disc"
        box.fill("not-the-right-token")
        page.wait_for_timeout(200)
        page.get_by_role("button", name="Submit token").click()
        expect(page.get_by_text("wrong operator token").first).to_be_visible(timeout=UI_WAIT_MS)
        expect(box).to_have_value("")
        assert stand.operator is None
        expect(page.get_by_role("button", name="Start takeoff")).to_be_disabled()
        page.wait_for_timeout(1100)  # a wrong token costs a second
        box.fill(TOKEN)
        page.wait_for_timeout(200)
        page.get_by_role("button", name="Submit token").click()
        expect(page.get_by_text("You are the operator.")).to_be_visible(timeout=UI_WAIT_MS)
        expect(page.get_by_role("button", name="Start takeoff")).to_be_enabled()
        page.wait_for_timeout(300)
        assert TOKEN not in page.content()
        assert TOKEN not in page.locator("body").inner_text()
        assert all(TOKEN not in i.input_value() for i in page.locator("input").all())
    finally:
        stand.close()


def test_no_token_configured_means_read_only(browser: Any, tmp_path: Path) -> None:
    """Beyond loopback with no token configured, every browser is read-only and says why."""
    stand = StandServer(
        Scenario(),
        host="0.0.0.0",
        port=0,
        db_path=tmp_path / "r.sqlite",
        access=AccessPolicy("0.0.0.0", None),
    )
    try:
        page = open_page(browser, stand)
        expect(page.get_by_text("with no operator token: read-only")).to_be_visible(
            timeout=UI_WAIT_MS
        )
        expect(page.get_by_role("button", name="Start takeoff")).to_be_disabled()
        expect(page.get_by_role("button", name="Take control")).to_be_disabled()
        tab(page, "Statistics")
        expect(page.get_by_role("button", name="Start campaign")).to_be_disabled()
        assert stand.operator is None
    finally:
        stand.close()
