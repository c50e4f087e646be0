"""Shared fixtures: one headless Chromium (Debian's, through Playwright) per test module."""

from __future__ import annotations

from collections.abc import Iterator
from typing import Any

import pytest


@pytest.fixture(scope="module")
def browser() -> Iterator[Any]:
    """One headless Chromium for the module (a fresh context per page)."""
    from playwright.sync_api import sync_playwright

    from ui.browser import launch

    with sync_playwright() as p:
        b = launch(p)
        yield b
        b.close()
