"""One browser's indicator: the cockpit display, the 3D view, the height and airspeed charts.

Each browser has its own (its units, its view); the panel (ui/client_view.py) owns one and
hands it every publish tick's `Snapshot`. The cockpit display (ui/cockpit.py) is fed every
tick in the panel's own batch, so both show the same moment; the 3D view (off unless asked
for: it costs the most to draw) is redrawn less often than the panel (15 Hz, about 4 Hz at
full speed) and the charts and trajectory less often still (5 Hz).
After a run: the inertial unit's n_x against the truth, and in measured navigation mode the
estimator against the truth (the X error, the ground speed and TAS, the mean wind), the
stretch where the position coasted without satellite fixes shaded.
"""

from __future__ import annotations

import contextlib
import html
import math
from typing import Any

import numpy as np
import viser
import viser.uplot as uplot

from dynamics.scenario import Scenario
from services.session import Frame, LiveRun
from ui.cockpit import (
    DISPLAY_SCRIPT,
    IDLE_TEXT,
    CockpitFeed,
    live_payload,
    static_payload,
    trail_payload,
)
from ui.page import run_script
from ui.profile import Geometry, geometry_of
from ui.scene import IndicatorScene, z_of
from ui.snapshot import Snapshot
from ui.units import (
    System,
    fmt_length,
    fmt_speed,
    length_unit,
    length_value,
    speed_unit,
    speed_value,
)

SCENE_EVERY = 2
"""The 3D view is redrawn every this many publish ticks (15 Hz); the panel every tick."""
SCENE_EVERY_FULL_SPEED = 8
"""At full speed a takeoff lasts a fraction of a second: the 3D view at about 4 Hz, which
lets a software-rendering browser rest between frames (the panel stays at 30 Hz)."""
CHART_EVERY = 6
"""Charts and the trajectory every this many ticks (5 Hz)."""
CHART_POINTS = 300
"""Most points per chart series sent to a browser."""
FOLLOW_WIDTH_M = 1800.0
"""Width of the runway shown around the aircraft by the following camera, m."""


NX_WAITING = "n_x, g: measured against the truth after the run"
"""The n_x chart's title before a run has finished."""
NAV_TITLE = "Estimated against true"
"""The navigation note's heading and the first words of its charts' titles."""
NAV_WAITING = f"{NAV_TITLE}: after a run in measured navigation mode"
"""The navigation note before a run has finished."""
NAV_IDEAL = (
    "Navigation ideal: the monitor read the model's truth "
    "(set Navigation mode to measured to see its estimates against the truth)."
)
"""The navigation note after an ideal-mode run."""
COAST_LABEL = "position coasting (no satellite fix)"
"""The legend entry of the shaded coasting stretch."""
COAST_FILL = "rgba(255, 160, 0, 0.28)"


def _decimate(n: int, most: int) -> np.ndarray:
    if n <= most:
        return np.arange(n)
    idx = np.linspace(0, n - 1, most).round().astype(int)
    return np.unique(idx)


def _chart(g: Any, title: str, label: str, color: str, second: str = "commanded") -> Any:
    """A uPlot chart of a quantity and its command (or its truth) against time (x: seconds,
    not a date)."""
    return g.add_uplot(
        (np.zeros(1), np.zeros(1), np.zeros(1)),
        (
            uplot.Series(label="t, s"),
            uplot.Series(label=label, stroke=color, width=2),
            uplot.Series(label=second, stroke=color, dash=(6.0, 4.0), width=1),
        ),
        title=title,
        scales={"x": uplot.Scale(time=False)},
        aspect=2.2,
    )


def _nx_chart(g: Any) -> Any:
    """The chart of the measured n_x against the true one (g, left axis) and their difference
    (mg, right axis) against time."""
    return g.add_uplot(
        (np.zeros(1), np.zeros(1), np.zeros(1), np.zeros(1)),
        (
            uplot.Series(label="t, s"),
            uplot.Series(label="measured, g", stroke="#6a1b9a", width=2),
            uplot.Series(label="true, g", stroke="#212121", dash=(6.0, 4.0), width=1),
            uplot.Series(label="error, mg", stroke="#e65100", width=1, scale="mg"),
        ),
        title=NX_WAITING,
        scales={"x": uplot.Scale(time=False)},
        axes=(
            uplot.Axis(),
            uplot.Axis(label="n_x, g"),
            uplot.Axis(scale="mg", side=1, label="error, mg", grid={"show": False}),
        ),
        aspect=2.0,
    )


def _coast_series() -> uplot.Series:
    """The shaded coasting stretch: 1 while coasting, 0 otherwise, filled on a scale of its own."""
    return uplot.Series(
        label=COAST_LABEL, stroke=COAST_FILL, fill=COAST_FILL, width=0, scale="coast"
    )


def _motion_axes(s: System) -> tuple[uplot.Axis, ...]:
    """The axes of the X error and speeds chart, their units the panel's."""
    return (
        uplot.Axis(),
        uplot.Axis(label=f"speed, {speed_unit(s)}"),
        uplot.Axis(scale="len", side=1, label=f"X error, {length_unit(s)}", grid={"show": False}),
    )


def _wind_axes(s: System) -> tuple[uplot.Axis, ...]:
    """The axes of the mean wind chart, its unit the panel's."""
    return (uplot.Axis(), uplot.Axis(label=f"mean wind, {speed_unit(s)}"))


def _nav_charts(g: Any) -> tuple[Any, Any, Any]:
    """The navigation note, the chart of the X error with the ground speed and TAS estimated
    and true, and the chart of the mean wind estimated and true; the charts hidden at first."""
    note = g.add_html(f"<div id='nav-note'>{html.escape(NAV_WAITING)}</div>")
    scales = {"x": uplot.Scale(time=False), "coast": uplot.Scale(range=(0.0, 1.0))}
    motion = g.add_uplot(
        tuple(np.zeros(1) for _ in range(7)),
        (
            uplot.Series(label="t, s"),
            uplot.Series(label="X error", stroke="#c62828", width=2, scale="len"),
            uplot.Series(label="GS est", stroke="#1565c0", width=2),
            uplot.Series(label="GS true", stroke="#1565c0", dash=(6.0, 4.0), width=1),
            uplot.Series(label="TAS est", stroke="#2e7d32", width=2),
            uplot.Series(label="TAS true", stroke="#2e7d32", dash=(6.0, 4.0), width=1),
            _coast_series(),
        ),
        title=NAV_TITLE,
        scales=scales,
        axes=_motion_axes("si"),
        aspect=1.8,
        visible=False,
    )
    wind = g.add_uplot(
        tuple(np.zeros(1) for _ in range(6)),
        (
            uplot.Series(label="t, s"),
            uplot.Series(label="along est", stroke="#6a1b9a", width=2),
            uplot.Series(label="along true", stroke="#6a1b9a", dash=(6.0, 4.0), width=1),
            uplot.Series(label="across est", stroke="#00838f", width=2),
            uplot.Series(label="across true", stroke="#00838f", dash=(6.0, 4.0), width=1),
            _coast_series(),
        ),
        title=f"{NAV_TITLE}: mean wind",
        scales=scales,
        axes=_wind_axes("si"),
        aspect=2.2,
        visible=False,
    )
    return note, motion, wind


def coasting_stretches(t_s: np.ndarray, coasting: np.ndarray) -> list[tuple[float, float]]:
    """The (first, last) run times of each stretch of samples where the position coasted, s."""
    on = (np.asarray(coasting, dtype=float) > 0.5).astype(int)
    edges = np.flatnonzero(np.diff(np.concatenate(([0], on, [0]))))
    return [
        (float(t_s[a]), float(t_s[b - 1])) for a, b in zip(edges[::2], edges[1::2], strict=True)
    ]


def _nav_item(key: str, label: str, text: str, si: float | None) -> str:
    """One figure of the navigation note, its SI value as a data attribute."""
    data = "" if si is None or not math.isfinite(si) else f"{si:.3f}"
    return (
        f"<li>{html.escape(label)}: <b id='nav-{key}' data-si='{data}'>{html.escape(text)}</b></li>"
    )


def nav_note_html(summary: dict[str, Any] | None, measured: bool, system: System) -> str:
    """The navigation note: waiting (no summary), the ideal-mode line, or a measured-mode
    run's estimator figures from its summary (X error at the call, mean wind error at V1,
    coasting)."""
    if summary is None:
        return f"<div id='nav-note'>{html.escape(NAV_WAITING)}</div>"
    if not measured:
        body = html.escape(NAV_IDEAL)
    else:
        x_err, w_err, coast_s = (
            summary.get(k) for k in ("x_error_at_tvv_m", "mean_wind_error_at_v1_mps", "coasting_s")
        )
        body = (
            "<ul style='margin:2px 0;padding-left:1.2em'>"
            + _nav_item("x_error", "X error at X_TVV", fmt_length(x_err, system, 1, True), x_err)
            + _nav_item("wind_error", "mean wind error at V1", fmt_speed(w_err, system, 1), w_err)
            + _nav_item("coasting", "position coasting", f"{coast_s or 0.0:.1f} s", coast_s)
            + "</ul>"
        )
    mode = "measured" if measured else "ideal"
    return (
        f"<div id='nav-note' data-mode='{mode}' style='margin-top:4px'>"
        f"<b>{html.escape(NAV_TITLE)}</b><div>{body}</div></div>"
    )


def _parked_frame() -> Frame:
    """The symbol at the brake-release point before any run."""
    return Frame(
        t_s=0.0,
        x_m=0.0,
        h_m=0.0,
        cas_mps=0.0,
        gs_mps=0.0,
        climb_mps=0.0,
        theta_deg=0.0,
        phase="hold",
        x_tvv_m=None,
        tvv_reached=False,
        x_dp_pred_m=math.inf,
        xg_v1_m=math.inf,
        xg_vr_m=math.inf,
        l_res_m=math.nan,
        advisory="-",
        callouts=(),
    )


class IndicatorView:
    """One browser's indicator: the cockpit display, the 3D view, the charts and the camera.

    Made before the rest of the panel: the display's feed elements are the panel's first,
    outside every tab and folder, so that they stay in the page whichever tab is open."""

    def __init__(self, client: viser.ClientHandle) -> None:
        self.client = client
        self.follow = True  # the display (and the 3D view's camera) follows the aircraft
        self.show_3d = False  # the 3D view instead of the cockpit display
        self.feed = CockpitFeed(client.gui)
        run_script(client, DISPLAY_SCRIPT)
        self._display_tick = 0
        self._trail_key: tuple[int, int] = (-1, -1)
        self.scene = IndicatorScene(client.scene)
        self.scene.clear()  # the cockpit display first; the 3D view when asked for
        self.h_chart: Any = None  # the charts: made by add_charts, in the panel's layout
        self.v_chart: Any = None
        self.nx_chart: Any = None
        self._nx_drawn: tuple[int, bool] = (-1, False)  # the run and whether it was finished
        self.nav_note: Any = None  # the estimator against the truth (measured mode)
        self.nav_motion: Any = None
        self.nav_wind: Any = None
        self._nav_drawn: tuple[int, bool, System] | None = None
        self._tick = 0
        self._gen = -1
        self._system_drawn: System | None = None
        self._geom_drawn: Geometry | None = None
        self._last_key: tuple[Any, ...] = ()
        self._overview_shown = False
        self._camera_set_up = False

    def add_charts(self) -> None:
        """Add the height and airspeed charts to the panel here (in the present tab or folder)."""
        g = self.client.gui
        self.h_chart = _chart(g, "Height", "height", "#1b5e20")
        self.v_chart = _chart(g, "Airspeed", "CAS", "#0d47a1")
        self.nx_chart = _nx_chart(g)
        self.nav_note, self.nav_motion, self.nav_wind = _nav_charts(g)

    def draw_display(self, snap: Snapshot, draft: Scenario | None, system: System) -> None:
        """Feed the cockpit display one publish tick: its fixed parts when they changed, the
        frame every tick, the flown path every CHART_EVERY ticks and at the run's end."""
        self._display_tick += 1
        run, f = snap.run, snap.frame
        speeds = None
        if run is not None:
            sp = run.sim.speeds
            speeds = {"v1": sp.v1_mps, "vr": sp.vr_mps, "v2": sp.v2_mps}
        geom = geometry_of(run, draft)
        self.feed.push_static(static_payload(geom, system, speeds, self.follow, not self.show_3d))
        if run is None or f is None:
            live = live_payload(_parked_frame(), None, 0, snap.generation, system, None, None)
            live["markers"] = []
            live["ann"] = {
                "head": IDLE_TEXT,
                "sym": "",
                "bg": "#3a414b",
                "second": "",
                "outcome": "",
            }
            self.feed.push_live(live)
            return
        final = snap.summary is not None
        end = run.end if final else None
        self.feed.push_live(
            live_payload(f, run, snap.n_frames, snap.generation, system, snap.summary, end)
        )
        key = (snap.generation, snap.n_frames)
        due = final or self._display_tick % CHART_EVERY == 0 or key[0] != self._trail_key[0]
        if due and key != self._trail_key:
            self._trail_key = key
            self.feed.push_trail(trail_payload(run.frames[: snap.n_frames], snap.generation))

    def draw(
        self, snap: Snapshot, draft: Scenario | None, system: System, full_speed: bool
    ) -> None:
        """Draw one publish tick's 3D view, trajectory and charts when they are due.

        Rebuilt when the run, the units or the runway changed; otherwise the 3D view every
        SCENE_EVERY ticks (SCENE_EVERY_FULL_SPEED at full speed), the charts every CHART_EVERY.
        """
        self._tick += 1
        f = snap.frame
        geom = geometry_of(snap.run, draft)
        rebuild = (
            snap.generation != self._gen or system != self._system_drawn or geom != self._geom_drawn
        )
        key = (
            snap.generation,
            snap.n_frames,
            f.t_s if f is not None else -1.0,
            snap.summary is None,
        )
        every = SCENE_EVERY_FULL_SPEED if full_speed else SCENE_EVERY
        if not rebuild and (key == self._last_key or self._tick % every):
            return
        self._last_key = key
        scene = self.show_3d
        with self.client.atomic():
            if rebuild:
                self._gen, self._system_drawn, self._geom_drawn = snap.generation, system, geom
                if scene:
                    self.scene.build(geom, system)
            if f is None or snap.run is None:
                if scene:
                    self.scene.update(_parked_frame(), system, None)
                    self.scene.set_trail(None)
                return
            end = snap.run.end if snap.summary is not None else None
            if scene:
                self.scene.update(f, system, snap.summary, end)
            final = snap.summary is not None
            if rebuild or final or self._tick % CHART_EVERY == 0:
                frames = snap.run.frames[: snap.n_frames]
                idx = _decimate(len(frames), CHART_POINTS)
                if scene:
                    self.scene.set_trail(
                        np.array(
                            [[frames[i].x_m, z_of(max(frames[i].h_m, 0.0)) + 2.0] for i in idx]
                        )
                    )
                self._charts(snap.run, frames, idx, system)
            if (snap.generation, final) != self._nx_drawn:
                self._nx_drawn = (snap.generation, final)
                self._nx_chart(snap.run if final else None)
            if (snap.generation, final, system) != self._nav_drawn:
                self._nav_drawn = (snap.generation, final, system)
                self._nav_charts(snap.run if final else None, system)
            if not scene:
                return
            if self.follow and not final:
                self._camera_to(f.x_m + 300.0, z_of(max(f.h_m, 0.0)) * 0.6 + 40.0)
            elif self.follow and not self._overview_shown:
                self.init_camera(snap.run, draft)  # the run is over: the whole takeoff, true points
                self._overview_shown = True
            if not final:
                self._overview_shown = False

    def set_3d(self, on: bool) -> None:
        """Show the 3D view (on) or the cockpit display; the 3D view is rebuilt when shown."""
        self.show_3d = on
        self._gen = -1  # rebuild at the next tick
        if not on:
            self.scene.clear()

    def init_camera(self, run: LiveRun | None, draft: Scenario | None) -> None:
        """Show the whole takeoff: the run's runway, else the draft scenario's."""
        g = geometry_of(run, draft)
        x_end = g.x_obstacle_m + 600.0
        self._camera_to(x_end * 0.5 - 100.0, 220.0, width_m=x_end + 200.0)

    def _camera_to(self, x_m: float, z: float, width_m: float = FOLLOW_WIDTH_M) -> None:
        cam = self.client.camera
        d = width_m / (2.0 * math.tan(math.radians(20.0)) * 1.6)
        if not self._camera_set_up:  # once: each property set re-derives the orientation
            with contextlib.suppress(Exception):
                cam.far = 1.0e6
                cam.near = 1.0
            cam.up_direction = (0.0, 0.0, 1.0)
            self._camera_set_up = True
        cam.position = (x_m, -d, z + 0.15 * d)
        cam.look_at = (x_m, 0.0, z)

    def _charts(self, run: LiveRun, frames: list[Frame], idx: np.ndarray, s: System) -> None:
        t = np.array([frames[i].t_s for i in idx])
        h = np.array([length_value(max(frames[i].h_m, 0.0), s) for i in idx])
        hc = np.array([length_value(run.h_cmd_m[i], s) for i in idx])
        v = np.array([speed_value(frames[i].cas_mps, s) for i in idx])
        vc = np.array([speed_value(run.v_cmd_mps[i], s) for i in idx])
        self.h_chart.data = (t, h, hc)
        self.v_chart.data = (t, v, vc)
        self.h_chart.title = f"Height, {length_unit(s)} (actual, commanded)"
        self.v_chart.title = f"Airspeed CAS, {speed_unit(s)} (actual, commanded)"

    def _nx_chart(self, run: LiveRun | None) -> None:
        """After a run, its n_x as the inertial unit measured it against the truth (g), with
        the error's mean and spread in the title; before, the chart waits."""
        res = None if run is None else run.result
        if run is None or res is None:
            self.nx_chart.data = (np.zeros(1), np.zeros(1), np.zeros(1), np.zeros(1))
            self.nx_chart.title = NX_WAITING
            return
        ser = res.series
        idx = _decimate(len(ser["t_s"]), CHART_POINTS)
        meas, true = ser["nx_measured"], ser["nx"]
        err_mg = (meas - true) * 1e3
        self.nx_chart.data = (ser["t_s"][idx], meas[idx], true[idx], err_mg[idx])
        self.nx_chart.title = (
            f"n_x, g: {run.sc.prediction.sensor} unit against the truth "
            f"(error {float(np.mean(err_mg)):+.2f} mg mean, {float(np.std(err_mg)):.2f} mg sd)"
        )

    def _nav_charts(self, run: LiveRun | None, s: System) -> None:
        """After a measured-mode run, the estimator against the truth in the panel's units,
        the coasting stretch shaded; after an ideal-mode run only the note; before, waiting."""
        res = None if run is None else run.result
        ser = res.series if res is not None else {}
        measured = run is not None and run.sc.prediction.navigation.measured and "x_est_m" in ser
        self.nav_note.content = nav_note_html(res.summary if res else None, measured, s)
        self.nav_motion.visible = self.nav_wind.visible = measured
        if res is None or not measured:
            return
        t = ser["t_s"]
        coast = ser["nav_coasting"]
        k_len, k_sp = length_value(1.0, s), speed_value(1.0, s)  # display units per m, per m/s
        self.nav_motion.axes, self.nav_wind.axes = _motion_axes(s), _wind_axes(s)
        x_err = (ser["x_est_m"] - ser["x_m"]) * k_len
        i = _decimate(len(t), CHART_POINTS)
        self.nav_motion.data = (
            t[i],
            x_err[i],
            *(ser[c][i] * k_sp for c in ("gs_est_mps", "gs_mps", "tas_est_mps", "tas_mps")),
            coast[i],
        )
        coast_s = float(res.summary.get("coasting_s") or 0.0)
        where = ", ".join(f"{a:.1f}-{b:.1f} s" for a, b in coasting_stretches(t, coast))
        lu, su = length_unit(s), speed_unit(s)
        self.nav_motion.title = (
            f"{NAV_TITLE}: X error, {lu} (right); ground speed and TAS, {su}, estimated and "
            f"true (X error {float(np.min(x_err)):+.1f} to {float(np.max(x_err)):+.1f} {lu}; "
            + (f"coasting {coast_s:.1f} s shaded, {where})" if where else "no coasting)")
        )
        # the true mean wind in runway axes: the scenario's (none given: still air)
        ta, tc = res.constants.reported_wind_mps or (0.0, 0.0)
        ma, mc = ser["mean_wind_along_est_mps"] * k_sp, ser["mean_wind_across_est_mps"] * k_sp
        valid = np.flatnonzero(np.isfinite(ma + mc))  # NaN until the air data are valid
        if len(valid) == 0:
            valid = np.arange(1)
            ma, mc = np.zeros(len(t)), np.zeros(len(t))
        j = valid[_decimate(len(valid), CHART_POINTS)]
        ones = np.ones(len(j))
        self.nav_wind.data = (t[j], ma[j], ones * ta * k_sp, mc[j], ones * tc * k_sp, coast[j])
        self.nav_wind.title = (
            f"{NAV_TITLE}: mean wind, {su}, along and across the runway, estimated and true "
            f"(true {fmt_speed(ta, s, 1)} along, {fmt_speed(tc, s, 1)} across)"
        )
