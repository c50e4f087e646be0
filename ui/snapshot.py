"""What every browser shows at one publish tick: the run, its present frame and its result.

The stand (ui/stand.py) takes one `Snapshot` per tick, of the live run or of the replay; each
browser's panel and indicator draw from it. Between two samples of the model the live frame is
carried forward to the paced time, so the aircraft symbol moves smoothly at 30 Hz.
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from typing import Any

from services.session import Frame, LiveRun


@dataclass
class Snapshot:
    """What every browser shows at one publish tick."""

    run: LiveRun | None
    frame: Frame | None
    n_frames: int
    state: str
    generation: int
    replay: bool
    summary: dict[str, Any] | None


def extrapolated(f: Frame, t_now_s: float | None, most_s: float) -> Frame:
    """The last sample carried forward to the paced time (at most one control step), for display.

    At x1 the model gives a sample every 1/15 s of flight; the indicator updates at 30 Hz, so
    between samples the aircraft symbol moves on at its ground speed and climb rate.
    """
    if t_now_s is None or f.phase in ("hold", "stopped"):
        return f
    dt = min(max(t_now_s - f.t_s, 0.0), most_s)
    if dt <= 0.0:
        return f
    airborne = f.phase in ("rotate", "airborne")
    h = f.h_m + f.climb_mps * dt if airborne else f.h_m
    return replace(f, t_s=f.t_s + dt, x_m=f.x_m + f.gs_mps * dt, h_m=h)
