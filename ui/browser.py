"""A headless Chromium for the browser tests and the benchmark: Debian's, driven by Playwright.

No browser is downloaded: the system's chromium (`apt-get install -y chromium`) is used, with
the flags that let it render viser's WebGL through SwiftShader on a machine without a GPU.
"""

from __future__ import annotations

import os
import shutil
from pathlib import Path
from typing import Any

CHROMIUM_CANDIDATES = ("/usr/bin/chromium", "/usr/bin/chromium-browser")
CHROMIUM_ARGS = (
    "--headless",
    "--no-sandbox",
    "--disable-gpu",
    "--disable-quic",
    "--no-first-run",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
)


def chromium_path() -> str | None:
    """The system Chromium's executable ($STAND_CHROMIUM first), or None."""
    env = os.environ.get("STAND_CHROMIUM")
    if env:
        return env if Path(env).exists() else None
    for c in CHROMIUM_CANDIDATES:
        if Path(c).exists():
            return c
    found = shutil.which("chromium")
    return found


def launch(playwright: Any) -> Any:
    """Start a headless system Chromium with a fresh profile; raises RuntimeError when absent."""
    exe = chromium_path()
    if exe is None:
        raise RuntimeError(
            "no system Chromium found: install Debian's package (apt-get install -y chromium) "
            "or set STAND_CHROMIUM to its executable"
        )
    # Playwright gives every launch a fresh temporary profile of its own
    return playwright.chromium.launch(executable_path=exe, headless=True, args=list(CHROMIUM_ARGS))
