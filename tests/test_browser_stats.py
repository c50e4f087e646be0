"""The Statistics tab and "Take control" with the operator token, in a real browser.

Debian's Chromium, headless, driven by Playwright, on a real stand (viser), a real SQLite
results file and real takeoffs (JSBSim) run by the campaign's own child process (beside one
campaign written into the file directly, with chosen errors). The numbers shown are checked
against `services.stats_campaign.stats_summary` read from the same file.
"""

from __future__ import annotations

import re
from pathlib import Path
from typing import Any

import numpy as np
from browser_steps import ARTIFACTS, UI_WAIT_MS, choose, set_number, tab
from browser_steps import open_page as _open_page
from playwright.sync_api import Page, expect
from stats_fixture import synthetic_campaign

from dynamics.scenario import Scenario
from predictors.statistics import kurtosis_standard_error
from services.auth import AccessPolicy
from services.results import ResultsDB
from services.stats_campaign import stats_summary
from ui.stand import StandServer
from ui.stats_html import campaign_label

TOKEN = "a-long-test-token"
PYTHON_WORDS = re.compile(r"\b(True|False|None|nan|NaN|inf)\b")


def open_page(browser: Any, stand: StandServer) -> Page:
    """A taller window: the Statistics tab's plots below its numbers."""
    return _open_page(browser, stand, height_px=1000)


def text_box(page: Page, label: str) -> Any:
    """viser's text box: its label's row holds the input (the label has no input id)."""
    return page.locator(f"xpath=//label[normalize-space()='{label}']/following::input[1]")


def no_python_words(page: Page) -> None:
    """The page's text (the Statistics tab, the plots window if open) has no Python value."""
    text = page.locator("body").inner_text()
    assert not PYTHON_WORDS.search(text), PYTHON_WORDS.findall(text)


def bars_drawn(plot: Any) -> int:
    """How many bars a plotly plot draws."""
    return int(plot.locator(".barlayer .point").count())


def check_plots_window(page: Page, summary: dict[str, Any]) -> None:
    """The plots in their window: most of the page's width, the 3D view hidden behind an opaque
    backdrop, each title below plotly's toolbar, the histogram's bins by the stated rule."""
    plots = page.locator(".js-plotly-plot")
    expect(plots).to_have_count(3, timeout=UI_WAIT_MS)
    expect(page.get_by_text("Probability density of the X_TVV error")).to_be_visible()
    page.wait_for_timeout(500)  # plotly lays the plots out at the window's width
    viewport_w = page.viewport_size["width"] if page.viewport_size else 0
    for i in range(3):
        plot = plots.nth(i)
        box = plot.bounding_box()
        assert box is not None and box["width"] > 0.8 * viewport_w, box
        plot.hover()
        title = plot.locator(".gtitle").bounding_box()
        bar = plot.locator(".modebar").bounding_box()
        assert title is not None and bar is not None
        assert title["y"] >= bar["y"] + bar["height"], (title, bar)  # not under the toolbar
    # the stale takeoff is not shown: an opaque backdrop over the whole 3D view, the plots on it
    hidden = page.evaluate(
        """() => {
        const c = document.querySelector('canvas').getBoundingClientRect();
        const o = document.querySelector('.mantine-Modal-overlay');
        if (o === null) return 'no backdrop';
        const b = o.getBoundingClientRect(), st = getComputedStyle(o);
        const rgba = st.backgroundColor.match(/[\\d.]+/g).map(Number);
        if (st.opacity !== '1' || (rgba.length > 3 && rgba[3] < 1)) return 'see-through backdrop';
        if (b.left > c.left || b.top > c.top || b.right < c.right || b.bottom < c.bottom)
            return 'backdrop smaller than the 3D view';
        const e = document.elementFromPoint(c.x + c.width / 2, c.y + c.height / 2);
        return e.closest('.mantine-Modal-root') !== null ? 'hidden' : 'the 3D view shows';
        }"""
    )
    assert hidden == "hidden", hidden
    density = plots.nth(0)
    n_bins = len(summary["histogram"]["edges"]) - 1
    assert n_bins == len(np.histogram_bin_edges(summary_errors(summary), "fd")) - 1
    assert bars_drawn(density) == n_bins
    expect(density.locator(".xtitle")).to_contain_text(f"{n_bins} bins of")
    expect(density.locator(".xtitle")).to_contain_text("Freedman–Diaconis")


def summary_errors(summary: dict[str, Any]) -> Any:
    """The scored errors of a summary, from its distribution function (sorted), m."""
    return np.asarray(summary["cdf"]["x"], dtype=float)


def test_statistics_tab_runs_shows_and_browses_campaigns(browser: Any, tmp_path: Path) -> None:
    """Set up a small campaign in the browser, start it, follow it to its end: the numbers
    shown are stats_summary's of the same file, the verdicts those of their intervals, the
    plots drawn large over the 3D view with their titles clear of the toolbar and the
    histogram's bins by Freedman-Diaconis; an earlier campaign picked in the list shows its
    own numbers; no Python value in the tab; a read-only browser cannot start one."""
    db_path = tmp_path / "results.sqlite"
    db = ResultsDB(db_path)
    earlier = synthetic_campaign(db)  # 30 trials, written without flying them
    stand = StandServer(Scenario(), port=0, db_path=db_path)
    try:
        page = open_page(browser, stand)
        viewer = open_page(browser, stand)
        tab(page, "Statistics")
        start = page.get_by_role("button", name="Start campaign")
        stop = page.get_by_role("button", name="Stop campaign")
        expect(start).to_be_enabled()
        expect(stop).to_be_disabled()  # nothing runs
        no_python_words(page)
        # out of range: a clear message, nothing started
        set_number(page, "Trials", 0)
        start.click()
        expect(page.get_by_text("Trials: 0 (allowed: 1 to 5000)")).to_be_visible(timeout=UI_WAIT_MS)
        assert stand.stats.job.status.state == "idle"
        set_number(page, "Trials", 8)
        set_number(page, "Mass 3σ, % of nominal", 6)
        start.click()
        progress = page.locator("#st-progress")
        expect(progress).to_have_attribute("data-state", "done", timeout=60_000)
        expect(page.locator("#st-done")).to_have_text("8 / 8")
        expect(progress).to_contain_text("(drawn)")  # the empty seed was drawn, and shown
        expect(stop).to_be_disabled()  # the campaign ended
        expect(start).to_be_enabled()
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
        for key in ("mean", "skewness"):
            expect(page.locator(f"#st-verdict-{key}")).to_have_attribute(
                "data-verdict", expected["verdicts"][key]
            )
        no_python_words(page)
        # the plots: in their own window over the page, at 1600 x 1000
        expect(page.locator(".js-plotly-plot")).to_have_count(0)
        page.set_viewport_size({"width": 1600, "height": 1000})
        page.get_by_role("button", name="Show plots").click()
        check_plots_window(page, expected)
        expect(page.get_by_text("Distribution function", exact=True)).to_be_visible()
        no_python_words(page)
        ARTIFACTS.mkdir(parents=True, exist_ok=True)
        page.screenshot(path=str(ARTIFACTS / "stats_plots.png"))
        page.get_by_role("button", name="Close plots").click()
        expect(page.locator(".js-plotly-plot")).to_have_count(0, timeout=UI_WAIT_MS)
        # the zone bounds are the browser's: the counts follow stats_summary's
        set_number(page, "Centre zone, ± σ", 0.5)
        z = stats_summary(db, camp, zones=(0.5, 2.0))["zones"]
        zones = page.locator("#st-zones")
        expect(page.locator("#st-summary")).to_contain_text("±0.5 σ", timeout=UI_WAIT_MS)
        cells = zones.locator("tr").nth(2).locator("td")  # the centre zone
        expect(cells.nth(2)).to_have_text(str(z["counts"][2]))
        # browse: the earlier campaign shows its own numbers; its kurtosis is beyond 1.96
        # normal standard errors but its interval includes 0: "not distinguishable"
        row = next(c for c in db.campaigns() if c["id"] == earlier.id)
        choose(page, "Campaign", campaign_label(row))
        expect(summary).to_have_attribute("data-campaign", earlier.id, timeout=UI_WAIT_MS)
        old = stats_summary(db, earlier, zones=(0.5, 2.0))
        k = old["kurtosis"]
        assert abs(k["value"]) > 1.96 * kurtosis_standard_error(old["scored"])
        assert k["ci_low"] < 0.0 < k["ci_high"] and old["mean"]["ci_low"] > 0.0
        expect(page.locator("#st-mean")).to_have_text(f"{old['mean']['value']:.2f} m")
        expect(page.locator("#st-std")).to_have_text(f"{old['std']['value']:.2f} m")
        verdict = page.locator("#st-kurt-normal")
        expect(verdict).to_have_attribute("data-differs", "false")
        expect(verdict).to_contain_text("not distinguishable from a normal distribution")
        expect(verdict).to_contain_text(f"{k['ci_low']:.2f} to {k['ci_high']:.2f} includes 0")
        expect(page.locator("#st-verdict-mean")).to_contain_text("biased")
        expect(page.locator("#st-verdict-mean")).to_contain_text("excludes 0")
        no_python_words(page)
        page.set_viewport_size({"width": 1400, "height": 1700})
        page.get_by_text("New campaign", exact=True).click()  # fold the set-up for the picture
        page.locator("#st-summary").scroll_into_view_if_needed()
        page.wait_for_timeout(800)
        page.screenshot(path=str(ARTIFACTS / "stats.png"))  # docs/: python -m app pictures
        page.set_viewport_size({"width": 1600, "height": 1000})
        page.get_by_role("button", name="Show plots").click()
        check_plots_window(page, old)  # 30 trials: a few bins, not a comb of 30
        assert bars_drawn(page.locator(".js-plotly-plot").nth(0)) < 15
        page.get_by_role("button", name="Close plots").click()
        # the read-only browser saw the campaign run but cannot start or stop one
        tab(viewer, "Statistics")
        expect(viewer.locator("#st-progress")).to_have_attribute("data-campaign", cid)
        v_start = viewer.get_by_role("button", name="Start campaign")
        expect(v_start).to_be_disabled()
        expect(viewer.get_by_role("button", name="Stop campaign")).to_be_disabled()
        v_start.click(force=True)
        viewer.wait_for_timeout(500)
        assert stand.stats.job.status.campaign_id == cid
        assert len(db.campaigns()) == 2
    finally:
        stand.close()


def test_start_and_stop_follow_the_campaign(browser: Any, tmp_path: Path) -> None:
    """Stop is enabled only while a campaign runs and Start only while none does, for the
    operator; a read-only browser has neither; stopping ends the campaign and swaps them back."""
    stand = StandServer(Scenario(), port=0, db_path=tmp_path / "r.sqlite")
    try:
        page = open_page(browser, stand)
        viewer = open_page(browser, stand)
        for p in (page, viewer):
            tab(p, "Statistics")
        start = page.get_by_role("button", name="Start campaign")
        stop = page.get_by_role("button", name="Stop campaign")
        expect(stop).to_be_disabled()
        expect(start).to_be_enabled()
        set_number(page, "Trials", 500)
        start.click()
        progress = page.locator("#st-progress")
        expect(progress).to_have_attribute("data-state", "running", timeout=60_000)
        expect(stop).to_be_enabled()
        expect(start).to_be_disabled()
        expect(viewer.get_by_role("button", name="Stop campaign")).to_be_disabled()
        expect(viewer.get_by_role("button", name="Start campaign")).to_be_disabled()
        no_python_words(page)
        stop.click()
        expect(progress).to_have_attribute("data-state", "stopped", timeout=60_000)
        expect(stop).to_be_disabled()
        expect(start).to_be_enabled()
        assert stand.stats.job.status.done < 500
        no_python_words(page)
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
