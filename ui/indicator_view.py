"""One browser's indicator: the 3D view of the takeoff, the height and airspeed charts, the camera.

Each browser has its own (its units, its camera); the panel (ui/client_view.py) owns one and
hands it every publish tick's `Snapshot`. The 3D view is redrawn less often than the panel
(15 Hz, about 4 Hz at full speed) and the charts and trajectory less often still (5 Hz).
"""

from __future__ import annotations

import contextlib
import math
from typing import Any

import numpy as np
import viser
import viser.uplot as uplot

from dynamics.scenario import Scenario
from services.session import Frame, LiveRun
from ui.scene import Geometry, IndicatorScene, z_of
from ui.snapshot import Snapshot
from ui.units import System, length_unit, length_value, speed_unit, speed_value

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


NX_WAITING = "n_x, g: measured against the truth after the run"
"""The n_x chart's title before a run has finished."""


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
    """One browser's 3D indicator, its two charts and its camera."""

    def __init__(self, client: viser.ClientHandle) -> None:
        self.client = client
        self.follow = True  # the camera follows the aircraft
        self.scene = IndicatorScene(client.scene)
        self.h_chart: Any = None  # the charts: made by add_charts, in the panel's layout
        self.v_chart: Any = None
        self.nx_chart: Any = None
        self._nx_drawn: tuple[int, bool] = (-1, False)  # the run and whether it was finished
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
        with self.client.atomic():
            if rebuild:
                self._gen, self._system_drawn, self._geom_drawn = snap.generation, system, geom
                self.scene.build(geom, system)
            if f is None or snap.run is None:
                self.scene.update(_parked_frame(), system, None)
                self.scene.set_trail(None)
                return
            self.scene.update(f, system, snap.summary)
            final = snap.summary is not None
            if rebuild or final or self._tick % CHART_EVERY == 0:
                frames = snap.run.frames[: snap.n_frames]
                idx = _decimate(len(frames), CHART_POINTS)
                self.scene.set_trail(
                    np.array([[frames[i].x_m, z_of(max(frames[i].h_m, 0.0)) + 2.0] for i in idx])
                )
                self._charts(snap.run, frames, idx, system)
            if (snap.generation, final) != self._nx_drawn:
                self._nx_drawn = (snap.generation, final)
                self._nx_chart(snap.run if final else None)
            if self.follow and not final:
                self._camera_to(f.x_m + 300.0, z_of(max(f.h_m, 0.0)) * 0.6 + 40.0)
            elif self.follow and not self._overview_shown:
                self.init_camera(snap.run, draft)  # the run is over: the whole takeoff, true points
                self._overview_shown = True
            if not final:
                self._overview_shown = False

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
