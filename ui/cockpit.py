"""The cockpit display: what one browser's page draws as the takeoff's side profile.

The drawing itself is `cockpit.js`, installed once in each page (ui/page.py's script
message). It reads three hidden elements of the panel, which `CockpitFeed` rewrites:
- static: the runway, stopway, clearway and obstacle (m), the commanded height, the V-speeds
  (CAS m/s), the display's units and their factors, the view (whole takeoff or following);
- trail: the flown path as (x, h) points, m, a few times a second;
- live: one frame (position, CAS, pitch, the 10 s speed trend, the commands), its markers
  (ui/markers.py) and the annunciator's words (ui/readout.py's `annunciation`).
SI inside: the page multiplies by the factors it is given and prints the words Python wrote,
so the display, the panel and the debrief speak one unit. The live feed goes in the panel's
own batch, so the display and the panel's numbers always show the same moment.
"""

from __future__ import annotations

import html
import json
import math
from importlib import resources
from typing import Any

import numpy as np

from services.end_state import EndState
from services.session import CALLOUTS, Frame, LiveRun
from ui.profile import COASTING_LABEL, Geometry, indicator_markers
from ui.readout import annunciation
from ui.units import System, fmt_length, length_unit, length_value, speed_unit, speed_value

DISPLAY_SCRIPT = resources.files("ui").joinpath("cockpit.js").read_text(encoding="utf-8")
"""The page's drawing of the display (JavaScript, run once per page)."""
FOLLOW_WINDOW_M = 1600.0
"""The stretch of track shown while the display follows the aircraft, m."""
TREND_S = 10.0
"""The speed and height trend vectors show where the value will be this many seconds on, s."""
TREND_WINDOW_S = 1.0
"""The trend's rate is taken over the last this many seconds of samples, s."""
TRAIL_POINTS = 300
"""Most points of the flown path sent to a page."""
IDLE_TEXT = "READY \u2014 no run yet"
"""The annunciator before the first run."""
TAPE_SPAN = {"si": (120.0, 10.0, 600.0, 50.0), "pilot": (70.0, 5.0, 2000.0, 100.0)}
"""The tapes' windows by unit system: speed span and tick step (km/h or kt), height span and
tick step (m or ft)."""


def _finite(v: float | None) -> float | None:
    """A number a page can read (JSON has no inf or NaN): None when not finite."""
    return None if v is None or not math.isfinite(v) else float(v)


def feed_html(name: str, payload: dict[str, Any]) -> str:
    """A hidden feed element carrying its payload as JSON in `data-json`."""
    text = html.escape(json.dumps(payload, separators=(",", ":"), allow_nan=False), quote=True)
    return f'<div id="cockpit-{name}" data-cockpit-feed="{name}" data-json="{text}" hidden></div>'


def static_payload(
    g: Geometry,
    system: System,
    speeds: dict[str, float] | None,
    follow: bool,
    show: bool,
) -> dict[str, Any]:
    """The display's fixed parts for one run (or the draft scenario before one), m and m/s,
    with the display's units and their factors (display units per m and per m/s)."""
    spd_span, spd_step, h_span, h_step = TAPE_SPAN[system]
    fl = lambda x: fmt_length(x, system)  # noqa: E731
    parts = [f"runway {fl(g.tora_m)}"]
    if g.asda_m > g.tora_m + 1.0:
        parts.append(f"stopway {fl(g.asda_m - g.tora_m)}")
    if g.toda_m > g.tora_m + 1.0:
        parts.append(f"clearway {fl(g.toda_m - g.tora_m)}")
    return {
        "show": show,
        "follow": follow,
        "follow_m": FOLLOW_WINDOW_M,
        "tora": g.tora_m,
        "asda": g.asda_m,
        "toda": g.toda_m,
        "x_obs": g.x_obstacle_m,
        "h_obs": g.h_obstacle_m,
        "h_cmd": _finite(g.h_cmd_m),
        "obs_text": f"OBSTACLE {fl(g.h_obstacle_m)} at {fl(g.x_obstacle_m)}",
        "parts": " · ".join(parts),
        "len_u": length_unit(system),
        "k_len": length_value(1.0, system),
        "spd_u": speed_unit(system),
        "k_spd": speed_value(1.0, system),
        "spd_span": spd_span,
        "spd_step": spd_step,
        "h_span": h_span,
        "h_step": h_step,
        "speeds": {k: _finite(v) for k, v in speeds.items()} if speeds else None,
        "idle": IDLE_TEXT,
        "coasting_text": COASTING_LABEL,
        "callouts": list(CALLOUTS.values()),
    }


def speed_trend_mps(frames: list[Frame], n: int, window_s: float = TREND_WINDOW_S) -> float:
    """The CAS change over the next TREND_S seconds at the rate of the last `window_s` of the
    first n frames, m/s (0 before two samples)."""
    if n < 2:
        return 0.0
    last = frames[n - 1]
    j = n - 2
    while j > 0 and last.t_s - frames[j].t_s < window_s:
        j -= 1
    dt = last.t_s - frames[j].t_s
    if dt <= 1e-6:
        return 0.0
    return (last.cas_mps - frames[j].cas_mps) / dt * TREND_S


def live_payload(
    f: Frame,
    run: LiveRun | None,
    n_frames: int,
    generation: int,
    system: System,
    truth: dict[str, Any] | None,
    end: EndState | None,
) -> dict[str, Any]:
    """One frame for the display: the aircraft (m, m/s CAS, deg), the 10 s speed trend (m/s),
    the commands in the air (m/s, m), the markers and the annunciator's words."""
    airborne = f.phase in ("rotate", "airborne")
    v_cmd = h_cmd = None
    trend = 0.0
    if run is not None and n_frames > 0:
        i = min(n_frames, len(run.v_cmd_mps)) - 1
        if airborne and i >= 0:  # the rotation's command is VR; the height's from lift-off
            v_cmd = run.v_cmd_mps[i]
            h_cmd = run.h_cmd_m[i] if f.phase == "airborne" else None
        if f.phase not in ("hold", "stopped"):
            trend = speed_trend_mps(run.frames, min(n_frames, len(run.frames)))
    return {
        "gen": generation,
        "t": f.t_s,
        "x": f.x_m,
        "h": f.h_m,
        "cas": f.cas_mps,
        "theta": f.theta_deg,
        "phase": f.phase,
        "climb": f.climb_mps if airborne else 0.0,
        "trend10": trend,
        "v_cmd": _finite(v_cmd),
        "h_cmd": _finite(h_cmd),
        "markers": [m.as_dict() for m in indicator_markers(f, system, truth, end)],
        "ann": annunciation(f, system, end).as_dict(),
        "callout": f.callouts[-1] if f.callouts else "",
        "coasting": f.coasting,
        "final": truth is not None,
    }


def trail_payload(frames: list[Frame], generation: int) -> dict[str, Any]:
    """The flown path for the display: at most TRAIL_POINTS (x, h) points, m."""
    n = len(frames)
    idx: list[int] = (
        np.unique(np.linspace(0, n - 1, TRAIL_POINTS).round().astype(int)).tolist() if n else []
    )
    pts = [[round(frames[i].x_m, 1), round(max(frames[i].h_m, 0.0), 2)] for i in idx]
    return {"gen": generation, "pts": pts}


class CockpitFeed:
    """One browser's three feed elements, rewritten only when what they carry changed."""

    def __init__(self, gui: Any) -> None:
        self._handles = {name: gui.add_html(feed_html(name, {})) for name in FEEDS}
        self._sent: dict[str, str] = {}

    def _put(self, name: str, payload: dict[str, Any]) -> None:
        text = feed_html(name, payload)
        if self._sent.get(name) != text:
            self._handles[name].content = text
            self._sent[name] = text

    def push_static(self, payload: dict[str, Any]) -> None:
        """Send the display's fixed parts (`static_payload`) when they changed."""
        self._put("static", payload)

    def push_live(self, payload: dict[str, Any]) -> None:
        """Send one frame (`live_payload`) when it changed."""
        self._put("live", payload)

    def push_trail(self, payload: dict[str, Any]) -> None:
        """Send the flown path (`trail_payload`) when it changed."""
        self._put("trail", payload)


FEEDS = ("static", "trail", "live")
"""The feed elements' names: #cockpit-static, #cockpit-trail, #cockpit-live in the page."""
