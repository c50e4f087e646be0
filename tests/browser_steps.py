"""What a user does in the stand's page, as Playwright steps shared by the browser tests: the
generic steps are ui/page_steps.py's (re-exported here), the tests' own checks beside them."""

from __future__ import annotations

import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

import pytest
from playwright.sync_api import Page, expect

from ui.page_steps import (
    UI_WAIT_MS,
    choose,
    hide_notices,
    open_folders,
    open_page,
    set_number,
    tab,
    type_into,
)
from ui.stand import StandServer

__all__ = [
    "ARTIFACTS",
    "ROOT",
    "UI_WAIT_MS",
    "choose",
    "display_labels",
    "display_lines",
    "display_overlaps",
    "display_texts",
    "hide_notices",
    "open_folders",
    "open_page",
    "open_throttle_until",
    "set_number",
    "shot",
    "tab",
    "type_into",
]

ROOT = Path(__file__).resolve().parent.parent
ARTIFACTS = ROOT / "artifacts" / "browser"


def shot(page: Page, name: str) -> None:
    """Keep a screenshot as a test artifact."""
    ARTIFACTS.mkdir(parents=True, exist_ok=True)
    page.screenshot(path=str(ARTIFACTS / f"{name}.png"))


def open_throttle_until(
    page: Page,
    stand: StandServer,
    cas_mps: float,
    within_s: float,
    before_throttle: Callable[[], None] | None = None,
) -> None:
    """As a trainee in the Pilot tab: start pilot mode, open the throttle fully once the run
    is up (the start sets it to 0; `before_throttle` is checked then), and wait until the
    airspeed passes `cas_mps`, m/s."""
    page.get_by_role("button", name="Start pilot mode (x1)").click()
    expect(page.get_by_text("pilot mode: set the throttle")).to_be_attached(timeout=UI_WAIT_MS)
    if before_throttle is not None:
        before_throttle()
    page.wait_for_timeout(500)
    slider = page.get_by_role("slider").first
    slider.focus()
    slider.press("End")
    t0 = time.monotonic()
    while time.monotonic() - t0 < within_s:
        run = stand.session.run
        if run is not None and run.frames and run.frames[-1].cas_mps > cas_mps:
            return
        page.wait_for_timeout(200)
    pytest.fail("the trainee's throttle did not move the aircraft")


DISPLAY_LABELS_JS = """() => [...document.querySelectorAll('#cockpit [data-label]')].map((e) => {
    const r = e.getBoundingClientRect();
    return { key: e.dataset.label, text: e.textContent, edge: e.dataset.edge || '',
             x: e.dataset.x || '', left: r.left, top: r.top, right: r.right, bottom: r.bottom };
})"""
"""Every label the cockpit display shows: its key, text, edge arrow side, marker position (m)
and its box in the page (px)."""
DISPLAY_LINES_JS = """() => [...document.querySelectorAll('#cockpit [data-line]')].map((e) => {
    const r = e.getBoundingClientRect();
    const half = parseFloat(e.getAttribute('stroke-width') || '1') / 2;
    return { kind: e.dataset.line, left: r.left - half, top: r.top - half,
             right: r.right + half, bottom: r.bottom + half };
})"""
"""Every line the cockpit display draws (markers, ticks, ground, commands, trends) and its box
with its stroke (px)."""


def display_labels(page: Page) -> list[dict[str, Any]]:
    """The cockpit display's labels now (DISPLAY_LABELS_JS)."""
    return list(page.evaluate(DISPLAY_LABELS_JS))


def display_texts(page: Page) -> list[str]:
    """The texts of the cockpit display's labels now."""
    return [str(b["text"]) for b in display_labels(page)]


def display_lines(page: Page) -> list[dict[str, Any]]:
    """The cockpit display's lines now (DISPLAY_LINES_JS)."""
    return list(page.evaluate(DISPLAY_LINES_JS))


def _cross(a: dict[str, Any], b: dict[str, Any], tol_px: float) -> bool:
    """Whether two boxes (left, top, right, bottom, px) share more than a `tol_px` sliver."""
    return (
        min(a["right"], b["right"]) - max(a["left"], b["left"]) > tol_px
        and min(a["bottom"], b["bottom"]) - max(a["top"], b["top"]) > tol_px
    )


def display_overlaps(page: Page, tol_px: float = 0.5) -> list[tuple[str, str]]:
    """Every pair on the cockpit display where a label overlaps another label or a line, read
    from the page's own boxes: (label, other label or line kind); [] when none does."""
    both = page.evaluate(f"() => [({DISPLAY_LABELS_JS})(), ({DISPLAY_LINES_JS})()]")
    labels, lines = both[0], both[1]  # read at one moment: the display moves between calls
    bad = []
    for i, a in enumerate(labels):
        bad += [(a["key"], b["key"]) for b in labels[i + 1 :] if _cross(a, b, tol_px)]
        bad += [(a["key"], f"line {ln['kind']}") for ln in lines if _cross(a, ln, tol_px)]
    return bad
