"""What a user does in the stand's page, as Playwright steps: open it, pick a tab, a dropdown
entry, type into a box, open the folders.

Shared by the browser tests and `python -m app pictures`. The page is Playwright's, typed
`Any` so that this module does not import Playwright (a test tool, the dev extra).
"""

from __future__ import annotations

from typing import Any

from ui.stand import StandServer

UI_WAIT_MS = 20_000
"""How long a step waits for the page to show what it expects, ms."""
NOTICE_HIDDEN_CSS = ".mantine-Notification-root { display: none !important; }"
"""viser's "software WebGL" notice, hidden: it covers the runway start in screenshots."""


def hide_notices(page: Any) -> None:
    """Hide viser's notices (its software-WebGL notice) in the page."""
    page.add_style_tag(content=NOTICE_HIDDEN_CSS)


def open_page(browser: Any, stand: StandServer, height_px: int = 900, width_px: int = 1400) -> Any:
    """A new browser window on the stand, once its panel is up, viser's notices hidden."""
    page = browser.new_context(viewport={"width": width_px, "height": height_px}).new_page()
    page.goto(stand.url)
    page.get_by_role("button", name="Start takeoff").wait_for(timeout=UI_WAIT_MS)
    hide_notices(page)
    return page


def set_number(page: Any, label: str, value: float) -> None:
    """Type a value into a number box and leave it (viser applies it on blur)."""
    box = page.get_by_label(label, exact=True)
    box.fill(str(value))
    box.press("Tab")
    page.wait_for_timeout(200)


def type_into(page: Any, label: str, text: str) -> None:
    """Type text into a box (a number box takes text too) and leave it."""
    box = page.get_by_label(label, exact=True)
    box.fill(text)
    box.press("Tab")
    page.wait_for_timeout(200)


def open_folders(page: Any) -> None:
    """Expand every collapsed folder of the open tab."""
    for _ in range(30):
        closed = page.locator("svg.tabler-icon-chevron-down:visible")
        if closed.count() == 0:
            return
        closed.first.click()
        page.wait_for_timeout(150)


def choose(page: Any, label: str, option: str) -> None:
    """Pick a dropdown entry."""
    page.get_by_label(label, exact=True).click()
    page.get_by_role("option", name=option, exact=True).click()
    page.wait_for_timeout(200)


def tab(page: Any, name: str) -> None:
    """Open a panel tab."""
    page.get_by_role("tab", name=name).click()
    page.wait_for_timeout(150)
