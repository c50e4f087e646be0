"""The indicator (paper Fig. 8) in viser's 3D view: a schematic side profile of the takeoff.

Scene axes: x along the runway (m, to scale), z up (the height times the vertical
exaggeration, which the scene states), y across (unused: the camera looks along +y).
Drawn for one client; the stand calls `update()` with the latest frame at its publish rate.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
import viser

from services.end_state import EndState, reject_word
from services.session import Frame
from ui.profile import COASTING_LABEL, Geometry, indicator_markers
from ui.units import System, fmt_length, length_unit, runway_ticks

EXAGGERATION = 5.0
"""Vertical exaggeration of the profile (heights drawn this many times their scale)."""
SYMBOL_LENGTH_M = 70.0
"""Drawn length of the aircraft symbol, m (about twice the real one, to be seen)."""

GREY = (90, 90, 96)
DARK = (40, 40, 44)
GREEN = (20, 150, 60)
AMBER = (220, 140, 0)
RED = (200, 30, 30)
BLUE = (30, 90, 200)
PURPLE = (130, 60, 170)
MAGENTA = (200, 0, 140)  # the end marker of a bad outcome: not the obstacle's red
END_COLORS = {"ok": GREEN, "stopped": BLUE, "bad": MAGENTA, "none": DARK}
"""The end marker's colour by the end state's severity."""
END_MARK_M = 30.0
"""Half size of the end marker's cross, scene m."""
END_MAST_M = 320.0
"""The end marker's mast above its cross (its label over the aircraft's own), scene m."""


def symbol_vertices() -> tuple[np.ndarray, np.ndarray]:
    """A side-view aircraft symbol (fuselage, wing, tail fin) as a flat mesh, nose at +x, m."""
    L = SYMBOL_LENGTH_M
    h = L * 0.09
    pts = [
        (0.50 * L, 0.0),  # nose
        (0.40 * L, h),
        (-0.38 * L, h),
        (-0.50 * L, 3.2 * h),  # fin top
        (-0.56 * L, 3.2 * h),
        (-0.50 * L, 0.3 * h),
        (-0.30 * L, -0.2 * h),
        (0.35 * L, -0.3 * h),
    ]
    v = []
    for y in (-2.0, 2.0):
        for x, z in pts:
            v.append((x, y, z * EXAGGERATION / 2.0))
    n = len(pts)
    faces = []
    for side in (0, n):
        for i in range(1, n - 1):
            faces.append((side, side + i, side + i + 1))
    return np.array(v, dtype=np.float32), np.array(faces, dtype=np.uint32)


def pitch_wxyz(theta_deg: float) -> tuple[float, float, float, float]:
    """Quaternion for a nose-up pitch about +y as drawn (x forward, z up; exaggerated)."""
    a = -math.atan(EXAGGERATION * math.tan(math.radians(theta_deg))) / 2.0
    return (math.cos(a), 0.0, math.sin(a), 0.0)


def _colors(rgb: tuple[int, int, int]) -> np.ndarray:
    """Per-point colours of a one-segment line."""
    return np.array([[rgb, rgb]], dtype=np.uint8)


def z_of(h_m: float) -> float:
    """Scene height of a true height, m (exaggerated)."""
    return h_m * EXAGGERATION


class IndicatorScene:
    """The indicator's scene nodes for one client, and their updates."""

    def __init__(self, scene: viser.SceneApi, prefix: str = "/ind") -> None:
        self.scene = scene
        self.p = prefix
        self.geometry: Geometry | None = None
        self.system: System = "si"
        self._static: list[Any] = []
        v, f = symbol_vertices()
        self.symbol = scene.add_mesh_simple(
            f"{prefix}/aircraft", v, f, color=BLUE, side="double", flat_shading=True
        )
        self.advisory_label = scene.add_label(
            f"{prefix}/aircraft_advisory", "", font_screen_scale=1.4, anchor="bottom-center"
        )
        self.callout_label = scene.add_label(
            f"{prefix}/aircraft_callout", "", font_screen_scale=1.1, anchor="top-center"
        )
        self.markers: dict[str, Any] = {}
        self.marker_labels: dict[str, Any] = {}
        for name, color, z in (
            ("tvv", AMBER, 420.0),
            ("v1", BLUE, 330.0),
            ("vr", PURPLE, 240.0),
            ("true_dp", DARK, 560.0),
            ("true_v1", DARK, 680.0),
            ("true_vr", DARK, 800.0),
        ):
            pts = np.array([[[0.0, 0.0, 0.0], [0.0, 0.0, z]]], dtype=np.float32)
            self.markers[name] = scene.add_line_segments(
                f"{prefix}/marker_{name}", pts, color, thickness=3.0, thickness_units="screen"
            )
            self.marker_labels[name] = scene.add_label(
                f"{prefix}/marker_{name}_label",
                "",
                position=(0.0, 0.0, z),
                anchor="bottom-center",
                font_screen_scale=0.9,
            )
            self.markers[name].visible = False
            self.marker_labels[name].visible = False
        self.end_marker: Any = None  # the outcome's own marker, once a run has ended
        self.end_label = scene.add_label(
            f"{prefix}/end_label", "", anchor="bottom-center", font_screen_scale=1.0
        )
        self.end_label.visible = False
        self._end_drawn: tuple[Any, ...] | None = None
        self.trail = scene.add_line_segments(
            f"{prefix}/trail",
            np.zeros((1, 2, 3), dtype=np.float32),
            GREEN,
            thickness=2.0,
            thickness_units="screen",
        )
        self.trail.visible = False

    # --- the fixed parts ----------------------------------------------------------------------
    def build(self, g: Geometry, system: System) -> None:
        """Draw the runway, declared distances, obstacle, ticks and labels of a scenario."""
        for h in self._static:
            h.remove()
        self._static = []
        self.geometry, self.system = g, system
        s, p = self.scene, self.p
        add = self._static.append
        x_far = g.x_obstacle_m + 1500.0
        add(
            s.add_box(
                f"{p}/ground",
                (150, 175, 140),
                (x_far + 600.0, 400.0, 1.0),
                position=((x_far - 600.0) / 2.0, 210.0, -1.5),
                cast_shadow=False,
            )
        )
        add(
            s.add_box(
                f"{p}/runway",
                GREY,
                (g.tora_m, 45.0, 2.0),
                position=(g.tora_m / 2.0, 0.0, -1.0),
                cast_shadow=False,
            )
        )
        if g.asda_m > g.tora_m + 1.0:
            add(
                s.add_box(
                    f"{p}/stopway",
                    (150, 150, 150),
                    (g.asda_m - g.tora_m, 45.0, 1.5),
                    position=((g.asda_m + g.tora_m) / 2.0, 0.0, -1.0),
                )
            )
        if g.toda_m > g.tora_m + 1.0:
            add(
                s.add_box(
                    f"{p}/clearway",
                    (110, 160, 110),
                    (g.toda_m - g.tora_m, 60.0, 1.0),
                    position=((g.toda_m + g.tora_m) / 2.0, 0.0, -1.2),
                )
            )
        zh = z_of(g.h_obstacle_m)
        add(
            s.add_box(
                f"{p}/obstacle",
                RED,
                (25.0, 25.0, max(zh, 1.0)),
                position=(g.x_obstacle_m, 0.0, zh / 2.0),
            )
        )
        add(
            s.add_label(
                f"{p}/obstacle_label",
                f"OBSTACLE {fmt_length(g.h_obstacle_m, system)} high",
                position=(g.x_obstacle_m, 0.0, zh + 8.0),
                anchor="bottom-center",
            )
        )
        ticks = runway_ticks(0.0, x_far, system)
        seg = np.array([[[x, -30.0, -2.0], [x, -30.0, -30.0]] for x, _ in ticks], dtype=np.float32)
        add(s.add_line_segments(f"{p}/ticks", seg, DARK, thickness=1.5, thickness_units="screen"))
        for i, (x, text) in enumerate(ticks):
            add(
                s.add_label(
                    f"{p}/tick_{i}",
                    text,
                    position=(x, -30.0, -34.0),
                    anchor="top-center",
                    font_screen_scale=0.8,
                )
            )
        add(
            s.add_label(
                f"{p}/axis_label",
                f"distance from the brake release, {length_unit(system)}; "
                f"heights x{EXAGGERATION:.0f} (vertical exaggeration)",
                position=(0.0, -30.0, -120.0),
                anchor="top-left",
                font_screen_scale=0.8,
            )
        )
        add(
            s.add_label(
                f"{p}/runway_end_label",
                "RUNWAY END",
                position=(g.tora_m, 0.0, 6.0),
                anchor="bottom-center",
                font_screen_scale=0.8,
            )
        )
        if g.h_cmd_m is not None:
            x0, x1 = max(0.0, g.tora_m - 1500.0), x_far
            zc = z_of(g.h_cmd_m)
            dash = np.array(
                [[[x, 0.0, zc], [min(x + 60.0, x1), 0.0, zc]] for x in np.arange(x0, x1, 120.0)],
                dtype=np.float32,
            )
            add(
                s.add_line_segments(
                    f"{p}/h_cmd", dash, GREEN, thickness=1.5, thickness_units="screen"
                )
            )
            add(
                s.add_label(
                    f"{p}/h_cmd_label",
                    f"commanded altitude {fmt_length(g.h_cmd_m, system)}",
                    position=(x1, 0.0, zc + 5.0),
                    anchor="bottom-right",
                    font_screen_scale=0.8,
                )
            )
        for h in self.markers.values():
            h.visible = False
        for h in self.marker_labels.values():
            h.visible = False
        self.trail.visible = False
        self.set_end(None, system)

    def clear(self) -> None:
        """Remove the fixed parts and hide the moving ones (the 3D view not shown)."""
        for h in self._static:
            h.remove()
        self._static = []
        self.geometry = None
        for h in [*self.markers.values(), *self.marker_labels.values()]:
            h.visible = False
        for h in (self.symbol, self.trail, self.advisory_label, self.callout_label):
            h.visible = False
        self.set_end(None, self.system)

    # --- the moving parts ---------------------------------------------------------------------
    def _marker(self, name: str, x_m: float | None, text: str) -> None:
        line, label = self.markers[name], self.marker_labels[name]
        if x_m is None or not math.isfinite(x_m):
            line.visible = label.visible = False
            return
        line.position = (x_m, 0.0, 0.0)
        label.position = (x_m, 0.0, float(line.points[0, 1, 2]) + 2.0)
        label.text = text
        line.visible = label.visible = True

    def set_end(self, end: EndState | None, system: System) -> None:
        """The outcome's own marker: a cross where the run ended (the strike on the obstacle
        top, the stop of a reject, the excursion or overrun point, the obstacle passed) on a
        mast, with a short label; hidden without an end state."""
        key = None if end is None else (end, system)
        if key == self._end_drawn:
            return
        self._end_drawn = key
        if end is None:
            if self.end_marker is not None:
                self.end_marker.visible = False
            self.end_label.visible = False
            return
        zt = z_of(max(end.h_m, 0.0))
        top = zt + END_MAST_M
        d = END_MARK_M
        pts = np.array(
            [
                [[0.0, 0.0, 0.0], [0.0, 0.0, top]],
                [[-d, 0.0, zt - d], [d, 0.0, zt + d]],
                [[-d, 0.0, zt + d], [d, 0.0, zt - d]],
            ],
            dtype=np.float32,
        )
        self.end_marker = self.scene.add_line_segments(
            f"{self.p}/end_marker",
            pts,
            END_COLORS[end.severity],
            thickness=4.0,
            thickness_units="screen",
            position=(end.x_m, -1.0, 0.0),
        )
        self.end_label.position = (end.x_m, 0.0, top + 2.0)
        self.end_label.text = end.label(lambda x: fmt_length(x, system))
        self.end_label.visible = True

    def update(
        self,
        f: Frame,
        system: System,
        truth: dict[str, Any] | None = None,
        end: EndState | None = None,
    ) -> None:
        """Move the symbol and the markers to a frame (truth: after the run, the true points;
        end: how it ended, its own marker)."""
        self.set_end(end, system)
        self.symbol.visible = self.advisory_label.visible = self.callout_label.visible = True
        self.symbol.position = (f.x_m, 0.0, z_of(max(f.h_m, 0.0)) + 2.0)
        self.symbol.wxyz = pitch_wxyz(f.theta_deg)
        self.advisory_label.position = (f.x_m, 0.0, z_of(max(f.h_m, 0.0)) + 40.0)
        # the coasting cue is the advisory label's top line: one block, never over the advisory
        lines = [COASTING_LABEL] if f.coasting else []
        if end is not None:  # the end in words, never the last advisory against it
            lines.append(end.word)
        elif f.rejected_by:
            lines.append(reject_word(f.rejected_by, done=f.phase == "stopped"))
        else:
            lines += [f.advisory] if f.advisory != "-" else []
        self.advisory_label.text = "\n".join(lines)
        self.callout_label.position = (f.x_m, 0.0, z_of(max(f.h_m, 0.0)) - 12.0)
        self.callout_label.text = f.callouts[-1] if f.callouts else ""
        shown = {m.key: m for m in indicator_markers(f, system, truth) if m.key != "end"}
        for name in self.markers:
            m = shown.get(name)
            self._marker(name, m.x_m if m is not None else None, m.text if m is not None else "")
            if m is not None and name == "tvv":
                self.markers["tvv"].colors = _colors(GREEN if m.tone == "reached" else AMBER)

    def label_texts(self) -> list[str]:
        """The texts of the labels the scene shows now: the fixed ones (obstacle, ticks, axis,
        commanded altitude), the markers', the aircraft's advisory and callout, the end's."""
        labels = [h for h in self._static if isinstance(h, viser.LabelHandle)]
        labels += [*self.marker_labels.values(), self.advisory_label, self.callout_label]
        labels.append(self.end_label)
        return [h.text for h in labels if h.visible and h.text]

    def set_trail(self, trail_xz: np.ndarray | None) -> None:
        """The flown trajectory as scene (x, z) points, or None to hide it."""
        if trail_xz is not None and len(trail_xz) >= 2:
            p3 = np.zeros((len(trail_xz) - 1, 2, 3), dtype=np.float32)
            p3[:, 0, 0], p3[:, 1, 0] = trail_xz[:-1, 0], trail_xz[1:, 0]
            p3[:, 0, 2], p3[:, 1, 2] = trail_xz[:-1, 1], trail_xz[1:, 1]
            self.trail.points = p3
            self.trail.visible = True
        else:
            self.trail.visible = False
