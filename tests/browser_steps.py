"""What a user does in the stand's page, as Playwright steps shared by the browser tests."""

from __future__ import annotations

from pathlib import Path
from typing import Any

from playwright.sync_api import Page

from ui.stand import StandServer

ROOT = Path(__file__).resolve().parent.parent
ARTIFACTS = ROOT / "artifacts" / "browser"
UI_WAIT_MS = 20_000


def open_page(browser: Any, stand: StandServer, height_px: int = 900, width_px: int = 1400) -> Page:
    """A new browser window on the stand, once its panel is up."""
    page = browser.new_context(viewport={"width": width_px, "height": height_px}).new_page()
    page.goto(stand.url)
    page.get_by_role("button", name="Start takeoff").wait_for(timeout=UI_WAIT_MS)
    # viser's "software WebGL" notice covers the runway start in screenshots: hide it
    page.add_style_tag(content=".mantine-Notification-root { display: none !important; }")
    return page


def shot(page: Page, name: str) -> None:
    """Keep a screenshot as a test artifact."""
    ARTIFACTS.mkdir(parents=True, exist_ok=True)
    page.screenshot(path=str(ARTIFACTS / f"{name}.png"))


def set_number(page: Page, label: str, value: float) -> None:
    """Type a value into a number box and leave it (viser applies it on blur)."""
    box = page.get_by_label(label, exact=True)
    box.fill(str(value))
    box.press("Tab")
    page.wait_for_timeout(200)


def type_into(page: Page, label: str, text: str) -> None:
    """Type text into a box (a number box takes text too) and leave it."""
    box = page.get_by_label(label, exact=True)
    box.fill(text)
    box.press("Tab")
    page.wait_for_timeout(200)


def open_folders(page: Page) -> None:
    """Expand every collapsed folder of the open tab."""
    for _ in range(30):
        closed = page.locator("svg.tabler-icon-chevron-down:visible")
        if closed.count() == 0:
            return
        closed.first.click()
        page.wait_for_timeout(150)


def choose(page: Page, label: str, option: str) -> None:
    """Pick a dropdown entry."""
    page.get_by_label(label, exact=True).click()
    page.get_by_role("option", name=option, exact=True).click()
    page.wait_for_timeout(200)


def tab(page: Page, name: str) -> None:
    """Open a panel tab."""
    page.get_by_role("tab", name=name).click()
    page.wait_for_timeout(150)
