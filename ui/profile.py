"""The indicator's profile in numbers, for every view of it (the cockpit display,
ui/cockpit.py; the 3D view, ui/scene.py), so that they never disagree: its fixed parts
(`Geometry`: runway, stopway, clearway, obstacle, commanded height) and its markers at one
moment (which points along the track are shown, where, and their words in a display's units).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

from dynamics.scenario import Scenario
from services.end_state import EndState
from services.session import Frame, LiveRun
from ui.units import System, fmt_length

COASTING_LABEL = "POSITION COASTING \u2014 no satellite fix"
"""Over the aircraft while its position coasts without satellite fixes (ui/readout.py's cue)."""


@dataclass(frozen=True)
class Geometry:
    """The fixed parts of the indicator for one scenario, runway coordinates (m)."""

    tora_m: float
    toda_m: float
    asda_m: float
    x_obstacle_m: float
    h_obstacle_m: float
    h_cmd_m: float | None


def geometry_of(run: LiveRun | None, sc: Scenario | None) -> Geometry:
    """The indicator's fixed parts: from the run when there is one, else from the scenario."""
    if run is not None:
        sim = run.sim
        prof = sim.pilot.profile
        return Geometry(
            tora_m=sim.x_end_m,
            toda_m=sim.sc.airfield.toda_eff_m,
            asda_m=sim.x_asda_m,
            x_obstacle_m=sim.x_obs_m,
            h_obstacle_m=sim.h_obs_m,
            h_cmd_m=prof.h_final_m if prof is not None else None,
        )
    sc = sc or Scenario()
    a = sc.airfield
    return Geometry(
        tora_m=a.tora_eff_m,
        toda_m=a.toda_eff_m,
        asda_m=a.asda_eff_m,
        x_obstacle_m=a.tora_eff_m + sc.obstacle.distance_m,
        h_obstacle_m=sc.obstacle.height_m,
        h_cmd_m=sc.obstacle.height_m + sc.energy_control.altitude_margin_m
        if sc.energy_control.enabled
        else None,
    )


TONES = ("predicted", "reached", "v1", "vr", "true", "ok", "stopped", "bad", "none")
"""What a marker's colour says, each view choosing its own colours for it: the predicted
takeoff-possible point (it moves until reached), the reached one, XG_V1, XG_Vr, the true
points after a run, and the end marker by the end state's severity (ok, stopped, bad, none)."""


@dataclass(frozen=True)
class Marker:
    """One point of the indicator along the track: its key, where (m from the brake release;
    inf: never), its words, its tone (one of TONES); `h_m` above the runway for the end
    marker."""

    key: str
    x_m: float
    text: str
    tone: str
    h_m: float = 0.0

    def as_dict(self) -> dict[str, Any]:
        """The marker for a page: finite positions only (None where it is never reached)."""
        x = self.x_m if math.isfinite(self.x_m) else None
        return {"k": self.key, "x": x, "t": self.text, "tone": self.tone, "h": self.h_m}


def indicator_markers(
    f: Frame,
    system: System,
    truth: dict[str, Any] | None = None,
    end: EndState | None = None,
) -> list[Marker]:
    """The markers a frame shows: X_TVV (predicted on the ground, or reached), XG_V1 and XG_Vr
    while on the ground and ahead, after the run the true points (truth: the run's summary)
    and the outcome's own marker (end)."""
    out: list[Marker] = []
    fl = lambda x: fmt_length(x, system)  # noqa: E731
    if f.tvv_reached and f.x_tvv_m is not None:
        out.append(Marker("tvv", f.x_tvv_m, f"X_TVV {fl(f.x_tvv_m)} REACHED", "reached"))
    elif f.phase in ("roll", "hold") and not math.isnan(f.x_dp_pred_m):
        x = f.x_dp_pred_m
        words = f"X_TVV {fl(x)} predicted" if math.isfinite(x) else f"X_TVV {fl(x)}"
        out.append(Marker("tvv", x, words, "predicted"))
    if f.phase in ("hold", "roll"):
        for key, name, x, tone in (
            ("v1", "XG_V1", f.xg_v1_m, "v1"),
            ("vr", "XG_Vr", f.xg_vr_m, "vr"),
        ):
            if not math.isnan(x) and x > f.x_m:
                out.append(Marker(key, x, f"{name} {fl(x)}", tone))
    t = truth or {}
    for key, name, field in (
        ("true_dp", "true decision point", "x_dp_true_m"),
        ("true_v1", "true V1", "x_v1_m"),
        ("true_vr", "true VR", "x_vr_m"),
    ):
        xt = t.get(field)
        if xt is not None and math.isfinite(xt):
            out.append(Marker(key, float(xt), f"{name} {fl(xt)}", "true"))
    if end is not None:
        out.append(Marker("end", end.x_m, end.label(fl), end.severity, max(end.h_m, 0.0)))
    return out
