"""The browser stand: the viser server, the operator panel, the indicator, several browsers.

One `StandSession` (app/session.py) runs the takeoff; this module only shows it and passes the
operator's actions on. Every browser gets its own panel and view (units, camera); one of them
is the operator, the others see the same run with a read-only panel.
"""

from __future__ import annotations

import contextlib
import errno
import math
import socket
import threading
import time
from bisect import bisect_left
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any

import numpy as np
import viser
import viser.uplot as uplot

from app.auth import AccessPolicy, load_operator_token
from app.library import ScenarioLibrary
from app.session import Frame, LiveRun, StandSession
from dynamics.catalog import known_aircraft
from dynamics.scenario import Scenario, ScenarioError
from predictors.correction import full_coefficients
from ui.fields import Draft, FieldSpec, panel_fields, set_dotted
from ui.readout import pilot_html, readout_html, static_html
from ui.scene import Geometry, IndicatorScene, z_of
from ui.stats_panel import StatsController, StatsView
from ui.units import SYSTEM_LABELS, System, length_unit, length_value, speed_unit, speed_value

PUBLISH_HZ = 30.0
"""How often the browsers are updated, per second (viser delivers up to ~56/s)."""
ACCELERATIONS = ("1", "2", "4", "8", "16", "32", "64", "128", "max")
REPLAY_MAX_ACCELERATION = 32.0
TOKEN_RETRY_S = 1.0
"""A browser that gave a wrong operator token waits this long before another try, s."""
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


class PortBusyError(OSError):
    """The requested port is taken: the stand does not move to another one."""


def check_port_free(host: str, port: int) -> None:
    """Raise PortBusyError when host:port cannot be bound (port 0: the OS chooses, always free)."""
    if port == 0:
        return
    with socket.socket(socket.AF_INET6 if ":" in host else socket.AF_INET) as s:
        try:
            s.bind((host, port))
        except OSError as exc:
            if exc.errno in (errno.EADDRINUSE, errno.EACCES):
                raise PortBusyError(
                    exc.errno,
                    f"port {port} on {host} is busy (another program is listening there); "
                    "stop it or choose another with --port",
                ) from None
            raise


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


def _decimate(n: int, most: int) -> np.ndarray:
    if n <= most:
        return np.arange(n)
    idx = np.linspace(0, n - 1, most).round().astype(int)
    return np.unique(idx)


class StandServer:
    """The stand's web server: one session, one draft scenario, one operator, many browsers."""

    def __init__(
        self,
        scenario: Scenario,
        host: str = "127.0.0.1",
        port: int = 8080,
        library: ScenarioLibrary | None = None,
        publish_hz: float = PUBLISH_HZ,
        db_path: Path | None = None,
        access: AccessPolicy | None = None,
    ) -> None:
        check_port_free(host, port)
        # beyond loopback only the operator token grants control (app/auth.py)
        self.access = access if access is not None else AccessPolicy(host, load_operator_token())
        self._token_refused: dict[int, float] = {}  # browser -> time of its last wrong token
        self.server = viser.ViserServer(host=host, port=port, verbose=False)
        if port != 0 and self.server.get_port() != port:  # viser moved on: refuse, do not move
            self.server.stop()
            raise PortBusyError(errno.EADDRINUSE, f"port {port} on {host} is busy")
        self.host, self.port = host, self.server.get_port()
        self.server.gui.configure_theme(
            control_width="large", show_logo=False, show_share_button=False
        )
        self.server.gui.main_panel.dock_right()
        self.server.scene.configure_environment_map(hdri=None)
        self.server.scene.set_up_direction("+z")
        self.server.scene.add_light_ambient("/light/ambient", intensity=1.6)
        self.server.scene.add_light_directional(
            "/light/sun", intensity=1.2, wxyz=(0.92, -0.38, 0.0, 0.0), position=(0.0, -1.0, 1.0)
        )
        self.library = library
        self.session = StandSession(scenario)
        self.lock = threading.RLock()
        self.draft = Draft.of(scenario)
        self.loaded_name = scenario.name
        self.operator: int | None = None
        self.views: dict[int, ClientView] = {}
        self.replay_t: float | None = None  # None: live; else the replayed run's time, s
        self.replay_playing = False
        self.job: str = ""  # the running coefficient search, if any
        self.job_text = ""
        self.search_evals = 30  # flights the Kh, Kv search may spend
        self.publish_hz = publish_hz
        self.published = 0  # publish ticks so far (for the benchmark)
        aircraft = known_aircraft()
        names = list(full_coefficients("energy", {}))
        self.fields: list[FieldSpec] = panel_fields(aircraft, names)
        if db_path is None:
            from app.cli import DEFAULT_DB

            db_path = DEFAULT_DB
        self.stats = StatsController(self, db_path)  # the Statistics tab's campaigns
        self.server.on_client_connect(self._connect)
        self.server.on_client_disconnect(self._disconnect)
        self._stop = threading.Event()
        self._pub = threading.Thread(target=self._publish_loop, name="stand-publish", daemon=True)
        self._pub.start()

    @property
    def url(self) -> str:
        """Where a browser opens the stand."""
        host = self.host if self.host not in ("0.0.0.0", "::") else "127.0.0.1"
        return f"http://{host}:{self.port}/"

    def close(self) -> None:
        """Stop publishing, the simulation and the web server."""
        self._stop.set()
        self._pub.join(timeout=5.0)
        self.stats.close()
        self.session.close()
        self.server.stop()

    # --- browsers --------------------------------------------------------------------------------
    def _connect(self, client: viser.ClientHandle) -> None:
        with self.lock:
            if self.access.open and (self.operator is None or self.operator not in self.views):
                self.operator = client.client_id  # on loopback the first browser in operates
            view = ClientView(self, client)
            self.views[client.client_id] = view
        self.refresh_control()

    def _disconnect(self, client: viser.ClientHandle) -> None:
        with self.lock:
            self.views.pop(client.client_id, None)
            if self.operator == client.client_id:
                self.operator = None  # gone: another browser may take control
        self.refresh_control()

    def take_control(self, client_id: int, token: str | None = None) -> str:
        """Give the operator's role to a browser if nobody holds it and the access policy
        allows it (beyond loopback: the operator token); a message on refusal."""
        if self.access.read_only:
            return f"read-only: {self.access.describe()}"
        if not self.access.open:
            now = time.monotonic()
            if now - self._token_refused.get(client_id, -math.inf) < TOKEN_RETRY_S:
                return f"wait {TOKEN_RETRY_S:g} s after a wrong token before trying again"
            if not token:
                return "enter the operator token to take control"
            if not self.access.allows(token):
                self._token_refused[client_id] = now
                return "wrong operator token: control not granted"
        with self.lock:
            if self.operator is not None and self.operator in self.views:
                if self.operator == client_id:
                    return ""
                return "another browser is the operator: it must release control first"
            self.operator = client_id
        self.refresh_control()
        return ""

    def release_control(self, client_id: int) -> None:
        """The operator gives up the role."""
        with self.lock:
            if self.operator == client_id:
                self.operator = None
        self.refresh_control()

    def is_operator(self, client_id: int | None) -> bool:
        """True when that browser holds the operator's role."""
        return client_id is not None and client_id == self.operator

    def refresh_control(self) -> None:
        """Enable the operator's panel, make the others read-only."""
        for v in list(self.views.values()):
            v.set_editable(self.is_operator(v.client.client_id))

    def notify_all_values(self) -> None:
        """Push the draft's values and messages to every panel."""
        for v in list(self.views.values()):
            v.sync_values()

    # --- operator actions (called from the panel callbacks) ---------------------------------
    def edit(self, spec: FieldSpec, value: Any) -> None:
        """Apply one control's value to the draft and validate it."""
        with self.lock:
            spec.apply(self.draft.data, value)
            self.draft.validate()
        self.notify_all_values()

    def set_draft(self, sc: Scenario, name: str | None = None) -> None:
        """Replace the draft by a scenario (loaded, or filled by a search)."""
        with self.lock:
            self.draft = Draft.of(sc)
            self.loaded_name = name or sc.name
        self.notify_all_values()

    def start(self, manual: bool = False) -> str:
        """Start a run of the draft; an error message when it cannot start ("" when started)."""
        with self.lock:
            if not self.draft.valid or self.draft.scenario is None:
                return "the scenario has problems (see the messages beside the controls); no run started"
            sc = self.draft.scenario
            self.replay_t = None
            self.replay_playing = False
        if manual:
            self.session.set_acceleration(1.0)
        try:
            self.session.start(sc, manual=manual)
        except RuntimeError as exc:
            return str(exc)
        return ""

    @property
    def debrief_lines(self) -> list[str]:
        """The last pilot-mode run's debrief, as sentences for the trainee."""
        r = self.session.run if self.session.run is not None else self.session.last
        if r is None or not r.manual:
            return []
        if r.debrief is None:
            return [f"the run ended without a result: {r.error}"] if r.error else []
        return [str(x) for x in r.debrief.get("lines", [])]

    def replay_run(self) -> LiveRun | None:
        """The run a replay shows: the finished present run, else the previous one."""
        r = self.session.run
        if r is not None and r.done:
            return r
        return self.session.last

    def refresh_file_lists(self) -> None:
        """Show the library's present files in every panel."""
        for v in list(self.views.values()):
            labels = v._library_labels()
            if labels:
                v.file_dd.options = labels

    def start_search(self, kind: str) -> None:
        """Start a coefficient search on the draft in the background; its result fills the panel."""
        with self.lock:
            if self.job:
                self.job_text = f"a {self.job} search is running; wait for it"
                return
            if not self.draft.valid or self.draft.scenario is None:
                self.job_text = "the scenario has problems; fix them before searching"
                return
            sc = self.draft.scenario
            self.job = kind
            self.job_text = f"{kind} search running (a minute or more)..."

        def work() -> None:
            try:
                if kind == "energy":
                    from app.energy import tune

                    res = tune([sc], [], max_evals=self.search_evals)
                    opt = res["optimum"]
                    changes: dict[str, Any] = {f"energy_control.{k}": v for k, v in opt.items()}
                    text = (
                        f"tune-energy: cost {res['cost_tuning_defaults']} -> {res['cost_tuning_optimum']} "
                        f"in {res['evaluations']} flights; gains {opt} set in the panel"
                    )
                else:
                    from app.calibrate import calibrate
                    from app.cli import SCENARIOS_DIR
                    from dynamics.scenario import load_scenario

                    cal = [
                        s
                        for s in (
                            load_scenario(p)
                            for p in sorted((SCENARIOS_DIR / "calibration").glob("*.toml"))
                        )
                        if (s.aircraft, s.procedure.style) == (sc.aircraft, sc.procedure.style)
                    ]
                    if len(cal) < 2:
                        raise ValueError(
                            f"no calibration runs for {sc.aircraft}/{sc.procedure.style} in scenarios/calibration"
                        )
                    kind_c = sc.prediction.correction or "energy"
                    # as the project calibrates: fit on scenarios/calibration, score on Table 1
                    hold = [
                        s
                        for s in (
                            load_scenario(p) for p in sorted(SCENARIOS_DIR.glob("table1_*.toml"))
                        )
                        if (s.aircraft, s.procedure.style) == (sc.aircraft, sc.procedure.style)
                    ]
                    fit_on = cal
                    out = calibrate(fit_on, hold, [kind_c])[0]
                    coef = {k: float(v) for k, v in out["best_coefficients"].items()}
                    changes = {"prediction.correction": kind_c, "prediction.coefficients": coef}
                    row = out["corrections"][0]
                    text = (
                        f"calibrate ({kind_c}) on {len(fit_on)} runs, held out {len(hold)}: "
                        f"held-out rms {row['held_out'].get('rms_m')} m; coefficients set in the panel"
                    )
                # into the draft as it is now: edits made while the search ran are kept
                with self.lock:
                    for k, v in changes.items():
                        set_dotted(self.draft.data, k, v)
                    self.draft.validate()
                self.job_text = text + " (your other edits are kept)"
            except Exception as exc:
                self.job_text = f"search failed: {type(exc).__name__}: {exc}"
            finally:
                self.job = ""
                self.notify_all_values()

        threading.Thread(target=work, name="stand-search", daemon=True).start()

    # --- publishing ---------------------------------------------------------------------------
    def snapshot(self) -> Snapshot:
        """The present frame of the live run or of the replay."""
        s = self.session
        with s.lock:
            replay = self.replay_t is not None
            run = self.replay_run() if replay else s.run
            frame = None
            n = 0
            if run is not None and run.frames:
                if replay:
                    t = (self.replay_t or 0.0) + 1e-9
                    n = max(
                        1, min(bisect_left(run.frames, t, key=lambda f: f.t_s), len(run.frames))
                    )
                else:
                    n = len(run.frames)
                frame = run.frames[n - 1]
            if frame is not None and not replay:
                frame = extrapolated(frame, s.paced_time_s(), run.control_dt_s if run else 0.0)
            summary = run.result.summary if run is not None and run.result is not None else None
            if replay and summary is not None and n < len(run.frames if run else []):
                summary = None  # the truth shows at the end of the replay
            return Snapshot(run, frame, n, s.state, s.generation, replay, summary)

    def _publish_loop(self) -> None:
        period = 1.0 / self.publish_hz
        t_next = time.perf_counter()
        while not self._stop.is_set():
            t_next += period
            try:
                self._tick(period)
            except Exception as exc:  # a drawing problem must not stop the stand
                print(f"stand: publish error: {type(exc).__name__}: {exc}")
            delay = t_next - time.perf_counter()
            if delay > 0:
                time.sleep(delay)
            else:
                t_next = time.perf_counter()

    def _tick(self, period: float) -> None:
        if self.replay_playing and self.replay_t is not None:
            run = self.replay_run()
            acc = min(self.session.acceleration, REPLAY_MAX_ACCELERATION)
            self.replay_t += period * acc
            if run is None or not run.frames or self.replay_t >= run.frames[-1].t_s:
                self.replay_playing = False
        snap = self.snapshot()
        for v in list(self.views.values()):
            v.render(snap)
        self.published += 1


class ClientView:
    """One browser's panel and indicator."""

    def __init__(self, app: StandServer, client: viser.ClientHandle) -> None:
        self.app = app
        self.client = client
        self.system: System = "si"
        self.follow = True
        self._gen = -1
        self._system_drawn: System | None = None
        self._last_html = ""
        self._last_summary_id = 0
        self._editable: list[Any] = []
        self._tick = 0
        self._last_static = ""
        self._last_pilot_html = ""
        self._geom_drawn: Geometry | None = None
        self._acc_seen = 8.0
        self._last_key: tuple[Any, ...] = ()
        self._overview_shown = False
        self._camera_set_up = False
        self._operator_only: list[Any] = []
        self.scene = IndicatorScene(client.scene)
        self._build_gui()
        self._init_camera()

    # --- layout -----------------------------------------------------------------------------
    def _build_gui(self) -> None:
        g = self.client.gui
        self.control_md = g.add_markdown("")
        self.take_btn = g.add_button("Take control", icon=viser.Icon.HAND_STOP)
        self.release_btn = g.add_button("Release control", visible=False)
        self.take_btn.on_click(self._on_take)
        self.release_btn.on_click(self._on_release)
        # beyond loopback "Take control" asks for the operator token: this browser's own
        # field, masked in the page, emptied as soon as it is read
        self.token_box = g.add_text("Operator token", "", visible=False)
        self.token_btn = g.add_button("Submit token", icon=viser.Icon.KEY, visible=False)
        self.token_btn.on_click(self._on_token)
        uid = self.token_box._impl.uuid  # its label's `for` in viser's page: mask the row's input
        self.token_mask = g.add_html(
            f'<style>*:has(> * > * > label[for="{uid}"]) input '
            "{-webkit-text-security: disc; text-security: disc}</style>"
        )
        self.units = g.add_dropdown(
            "Units", [SYSTEM_LABELS[k] for k in ("si", "pilot")], initial_value=SYSTEM_LABELS["si"]
        )
        self.units.on_update(self._on_units)
        self.follow_cb = g.add_checkbox("Camera follows the aircraft", True)
        self.follow_cb.on_update(self._on_follow)
        tabs = g.add_tab_group()
        run_tab = tabs.add_tab("Run", viser.Icon.PLAYER_PLAY)
        sc_tab = tabs.add_tab("Scenario", viser.Icon.ADJUSTMENTS)
        pilot_tab = tabs.add_tab("Pilot", viser.Icon.PLANE)
        files_tab = tabs.add_tab("Files", viser.Icon.FILE)
        stats_tab = tabs.add_tab("Statistics", viser.Icon.CHART_HISTOGRAM)
        with run_tab:
            self.start_btn = g.add_button(
                "Start takeoff", icon=viser.Icon.PLAYER_PLAY, color="green"
            )
            self.start_btn.on_click(lambda e: self._guard(e, self._on_start))
            self.start_msg = g.add_markdown("")
            self.problems_md = g.add_markdown("", visible=False)
            self.accel = g.add_dropdown("Time acceleration", ACCELERATIONS, initial_value="8")
            self.accel.on_update(lambda e: self._guard(e, self._on_accel))
            self.readout = g.add_html(readout_html(None, self.system, "ready", "8"))
            self.readout_static = g.add_html(static_html(None, self.system))
            with g.add_folder("Run control", expand_by_default=True):
                self._row("Time", ("Pause", "Resume", "Step", "Reset"), self._on_run_control)
                self._row("Fail now", ("Engine 1", "Engine 2"), self._on_fail_now)
            self.h_chart = _chart(g, "Height", "height", "#1b5e20")
            self.v_chart = _chart(g, "Airspeed", "CAS", "#0d47a1")
            with g.add_folder("Replay the last run", expand_by_default=False):
                self.replay_slider = g.add_slider("Replay at, s", 0.0, 1.0, 0.1, 0.0)
                self.replay_slider.on_update(lambda e: self._guard(e, self._on_scrub))
                self._row("Replay", ("Play", "Hold", "Live"), self._on_replay)
        with sc_tab:
            g.add_markdown(
                "Changes apply to the next start. Each value is checked as in a scenario file."
            )
            self.field_handles: list[tuple[FieldSpec, Any, Any]] = []
            group = None
            folder: Any = None
            for spec in self.app.fields:
                if spec.group != group:
                    group = spec.group
                    folder = g.add_folder(
                        group, expand_by_default=group in ("Aircraft", "Obstacle")
                    )
                with folder:
                    h = self._add_field(spec)
                    msg = g.add_markdown("", visible=False)
                self.field_handles.append((spec, h, msg))
                self._editable.append(h)
            with g.add_folder("Coefficient searches", expand_by_default=False):
                self._buttons(
                    ("Search Kh, Kv (tune-energy)", "Fit the correction (calibrate)"),
                    self._on_search,
                )
                self.job_md = g.add_markdown("")
        with pilot_tab:
            g.add_markdown(
                "Fly the takeoff yourself at x1: set the throttle to release the brakes, "
                "rotate at VR, or reject. The indicator guides you; a debrief follows."
            )
            self.pilot_start = g.add_button("Start pilot mode (x1)", icon=viser.Icon.STEERING_WHEEL)
            self.pilot_start.on_click(lambda e: self._guard(e, self._on_pilot_start))
            self.throttle = g.add_slider("Throttle, % of takeoff thrust", 0.0, 100.0, 5.0, 0.0)
            self.throttle.on_update(lambda e: self._guard(e, self._on_throttle))
            self._row("Trainee", ("Rotate", "Reject"), self._on_pilot_action)
            self.pilot_readout = g.add_html(pilot_html(None, self.system, None))
            self.debrief_md = g.add_markdown("")
        with files_tab:
            labels = self._library_labels()
            self.file_dd = g.add_dropdown("Scenario", labels or ["(none)"])
            self._row("File", ("Load", "Duplicate"), self._on_file)
            self.save_name = g.add_text("Save as", self.app.loaded_name)
            self.overwrite = g.add_checkbox("Overwrite my file of that name", False)
            self.save_btn = g.add_button("Save to my scenarios", icon=viser.Icon.DEVICE_FLOPPY)
            self.save_btn.on_click(lambda e: self._guard(e, self._on_save))
            self.file_md = g.add_markdown("")
        with stats_tab:
            self.stats = StatsView(self.app.stats, self)
        self._editable += self.stats.operator_controls
        self._editable += [
            self.start_btn,
            self.accel,
            self.replay_slider,
            self.pilot_start,
            self.throttle,
            self.file_dd,
            self.save_name,
            self.overwrite,
            self.save_btn,
        ]
        self.sync_values()

    def _buttons(self, labels: tuple[str, ...], handler: Any) -> list[Any]:
        """One operator button per label; a click calls handler(label) for the operator only."""
        out = []
        for label in labels:
            b = self.client.gui.add_button(label)

            def click(e: Any, label: str = label) -> None:
                self._guard(e, lambda _e: handler(label))

            b.on_click(click)
            out.append(b)
        self._editable.extend(out)
        return out

    def _row(self, label: str, options: tuple[str, ...], handler: Any) -> Any:
        """A row of operator buttons (hidden in a read-only panel: button groups cannot be disabled)."""
        row = self.client.gui.add_button_group(label, options)

        def click(e: Any) -> None:
            self._guard(e, lambda _e: handler(row.value))

        row.on_click(click)
        self._operator_only.append(row)
        return row

    def _add_field(self, spec: FieldSpec) -> Any:
        g = self.client.gui
        d = self.app.draft
        v = spec.value(d.data, d.scenario)
        rng = spec.range_text()
        hint = (spec.hint + "; " if spec.hint else "") + (f"allowed {rng}" if rng else "")
        if spec.kind == "dropdown":
            opts = list(spec.options)
            if v is not None and str(v) not in opts:
                opts.append(str(v))
            h: Any = g.add_dropdown(spec.label, opts, initial_value=str(v), hint=hint or None)
        elif spec.kind == "checkbox":
            h = g.add_checkbox(spec.label, bool(v), hint=hint or None)
        else:
            h = g.add_number(spec.label, float(v or 0.0), step=spec.step, hint=hint or None)

        def changed(e: Any, spec: FieldSpec = spec, h: Any = h) -> None:
            if e.client is None:
                return  # set by the server (another browser's edit, a load)
            if not self.app.is_operator(e.client_id):
                self.sync_values()
                return
            val = h.value
            if spec.kind == "number" and spec.key == "sim.seed":
                val = round(float(val))
            elif spec.kind == "number" and spec.key == "failure.engine":
                val = int(val)
            self.app.edit(spec, val)

        h.on_update(changed)
        return h

    def _init_camera(self, run: LiveRun | None = None) -> None:
        g = geometry_of(run, self.app.draft.scenario)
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

    # --- state pushed from the stand ---------------------------------------------------------
    def set_editable(self, on: bool) -> None:
        """Operator's panel (on) or a read-only one."""
        for h in self._editable:
            h.disabled = not on
        for h in self._operator_only:
            h.visible = on
        op = self.app.operator
        access = self.app.access
        self.take_btn.visible = not on
        self.take_btn.disabled = access.read_only
        self.release_btn.visible = on
        if on:
            self.control_md.content = "**You are the operator.**"
            self._hide_token()
        elif access.read_only:
            self.control_md.content = f"**Read-only:** {access.describe()}."
        elif op is None:
            how = "take control" if access.open else "take control with the operator token"
            self.control_md.content = f"**Read-only.** Nobody operates: {how} to operate."
        else:
            self.control_md.content = "**Read-only:** another browser is the operator."

    def sync_values(self) -> None:
        """Show the draft's values and its messages beside the controls."""
        d = self.app.draft
        for spec, h, msg in self.field_handles:
            v = spec.value(d.data, d.scenario)
            try:
                if spec.kind == "dropdown":
                    if v is not None and str(v) not in h.options:
                        h.options = [*h.options, str(v)]
                    if h.value != str(v):
                        h.value = str(v)
                elif spec.kind == "checkbox":
                    if h.value != bool(v):
                        h.value = bool(v)
                elif v is not None and h.value != float(v):
                    h.value = float(v)
            except Exception:  # a value the control cannot show: the message says why
                pass
            probs = d.problems_for(spec)
            msg.content = "\n\n".join(
                f"<span style='color:#b71c1c'>&#x26A0; {p}</span>" for p in probs
            )
            msg.visible = bool(probs)
        rest = d.unplaced([s for s, _, _ in self.field_handles])
        self.problems_md.content = "\n\n".join(f"&#x26A0; {p}" for p in rest)
        self.problems_md.visible = bool(rest)
        if not d.problems and self.start_msg.content.startswith("&#x26A0; the scenario"):
            self.start_msg.content = ""
        self.job_md.content = self.app.job_text
        self.debrief_md.content = "\n".join(f"- {line}" for line in self.app.debrief_lines)

    def render(self, snap: Snapshot) -> None:
        """Draw one publish tick: the panel every tick, the 3D view and charts less often.

        The panel goes in a batch of its own: viser applies a panel-only batch at once, while
        a batch with scene changes waits for the next 3D frame (software-rendered here).
        """
        app = self.app
        self._tick += 1
        f = snap.frame
        with self.client.atomic():
            acc = app.session.acceleration
            acc_text = "max" if math.isinf(acc) else f"{acc:g}"
            if acc != self._acc_seen:  # changed elsewhere too (pilot mode, another panel)
                self._acc_seen = acc
                if self.accel.value != acc_text and acc_text in ACCELERATIONS:
                    set_value(self.accel, acc_text)
            speeds = None
            if snap.run is not None:
                sp = snap.run.sim.speeds
                speeds = {"v1": sp.v1_mps, "vr": sp.vr_mps, "v2": sp.v2_mps}
            html_text = readout_html(f, self.system, snap.state, acc_text, speeds, snap.replay)
            if html_text != self._last_html:
                self.readout.content = html_text
                self._last_html = html_text
            static_text = static_html(snap.summary, self.system)
            if static_text != self._last_static:
                self.readout_static.content = static_text
                self._last_static = static_text
            manual = snap.run is not None and snap.run.manual
            pilot_text = pilot_html(f if manual else None, self.system, speeds)
            if pilot_text != self._last_pilot_html:
                self.pilot_readout.content = pilot_text
                self._last_pilot_html = pilot_text
            if snap.run is not None and snap.run.done and snap.run.frames:
                t_end = round(snap.run.frames[-1].t_s, 1)
                if abs(self.replay_slider.max - t_end) > 1e-6:
                    self.replay_slider.max = t_end
            if app.replay_playing and app.replay_t is not None:
                set_value(self.replay_slider, min(round(app.replay_t, 1), self.replay_slider.max))
            if self.job_md.content != app.job_text:
                self.job_md.content = app.job_text
            deb = "\n".join(f"- {line}" for line in app.debrief_lines)
            if self.debrief_md.content != deb:
                self.debrief_md.content = deb
        geom = geometry_of(snap.run, app.draft.scenario)
        rebuild = (
            snap.generation != self._gen
            or self.system != self._system_drawn
            or geom != self._geom_drawn
        )
        key = (
            snap.generation,
            snap.n_frames,
            f.t_s if f is not None else -1.0,
            snap.summary is None,
        )
        every = SCENE_EVERY_FULL_SPEED if math.isinf(app.session.acceleration) else SCENE_EVERY
        if not rebuild and (key == self._last_key or self._tick % every):
            return
        self._last_key = key
        with self.client.atomic():
            if rebuild:
                self._gen, self._system_drawn, self._geom_drawn = snap.generation, self.system, geom
                self.scene.build(geom, self.system)
            if f is None or snap.run is None:
                self.scene.update(_parked_frame(), self.system, None)
                self.scene.set_trail(None)
                return
            self.scene.update(f, self.system, snap.summary)
            final = snap.summary is not None
            if rebuild or final or self._tick % CHART_EVERY == 0:
                frames = snap.run.frames[: snap.n_frames]
                idx = _decimate(len(frames), CHART_POINTS)
                self.scene.set_trail(
                    np.array([[frames[i].x_m, z_of(max(frames[i].h_m, 0.0)) + 2.0] for i in idx])
                )
                self._charts(snap.run, frames, idx)
            if self.follow and not final:
                self._camera_to(f.x_m + 300.0, z_of(max(f.h_m, 0.0)) * 0.6 + 40.0)
            elif self.follow and not self._overview_shown:
                self._init_camera(snap.run)  # the run is over: the whole takeoff, true points
                self._overview_shown = True
            if not final:
                self._overview_shown = False

    def _charts(self, run: LiveRun, frames: list[Frame], idx: np.ndarray) -> None:
        s = self.system
        t = np.array([frames[i].t_s for i in idx])
        h = np.array([length_value(max(frames[i].h_m, 0.0), s) for i in idx])
        hc = np.array([length_value(run.h_cmd_m[i], s) for i in idx])
        v = np.array([speed_value(frames[i].cas_mps, s) for i in idx])
        vc = np.array([speed_value(run.v_cmd_mps[i], s) for i in idx])
        self.h_chart.data = (t, h, hc)
        self.v_chart.data = (t, v, vc)
        self.h_chart.title = f"Height, {length_unit(s)} (actual, commanded)"
        self.v_chart.title = f"Airspeed CAS, {speed_unit(s)} (actual, commanded)"

    # --- callbacks ----------------------------------------------------------------------------
    def _guard(self, e: Any, fn: Any) -> None:
        if e.client is None:
            return
        if not self.app.is_operator(e.client_id):
            if self.app.access.read_only:
                why = f"{self.app.access.describe()}."
            elif self.app.operator is None:
                why = "Nobody operates; take control first."
            else:
                why = "Another browser is the operator; take control first."
            self.client.add_notification("Read-only", why, auto_close_seconds=4.0)
            return
        fn(e)

    def _on_take(self, e: Any) -> None:
        access = self.app.access
        if not access.open and not access.read_only:  # the token first, in this page only
            self.token_box.visible = True
            self.token_btn.visible = True
            self.control_md.content = "Enter the operator token, then **Submit token**."
            return
        msg = self.app.take_control(self.client.client_id)
        if msg:
            self.client.add_notification("Control", msg, auto_close_seconds=5.0)
            if access.read_only:
                self.control_md.content = f"**Read-only:** {access.describe()}."

    def _on_token(self, e: Any) -> None:
        token = str(self.token_box.value or "")
        set_value(self.token_box, "")  # never kept in the field once read
        msg = self.app.take_control(self.client.client_id, token)
        del token
        if msg:
            self.control_md.content = f"&#x26A0; {msg}"
            self.client.add_notification("Control", msg, auto_close_seconds=5.0)
        else:
            self._hide_token()

    def _hide_token(self) -> None:
        if self.token_box.value:
            set_value(self.token_box, "")
        self.token_box.visible = False
        self.token_btn.visible = False

    def _on_release(self, e: Any) -> None:
        self.app.release_control(self.client.client_id)

    def _on_units(self, e: Any) -> None:
        self.system = "pilot" if self.units.value == SYSTEM_LABELS["pilot"] else "si"
        self._last_html = ""

    def _on_follow(self, e: Any) -> None:
        self.follow = bool(self.follow_cb.value)
        if not self.follow:
            self._init_camera()

    def _on_start(self, e: Any) -> None:
        self.start_msg.content = "starting..."
        msg = self.app.start()
        self.start_msg.content = f"&#x26A0; {msg}" if msg else ""

    def _on_accel(self, e: Any) -> None:
        v = self.accel.value
        self.app.session.set_acceleration(math.inf if v == "max" else float(v))

    def _on_run_control(self, v: str) -> None:
        s = self.app.session
        if v == "Pause":
            s.pause()
        elif v == "Resume":
            s.resume()
        elif v == "Step":
            s.pause()
            s.step(1)
        elif v == "Reset":
            s.reset()
            self.app.replay_t = None

    def _on_fail_now(self, v: str) -> None:
        engine = 1 if "1" in v else 2
        run = self.app.session.run
        if run is None or run.done:
            msg = "no run in progress"
        elif run.sim.engine_failed:
            msg = "an engine has already failed in this run: the stand models one failure per run"
        elif engine > run.sim.at.engines:
            msg = f"the {run.sim.at.name} has {run.sim.at.engines} engines"
        else:
            self.app.session.fail_engine_now(engine)
            if run.sim.sc.failure.engine:
                msg = f"engine {engine} failed now; the scenario's planned failure will not come"
            else:
                msg = ""
        if msg:
            self.client.add_notification("Fail now", msg, auto_close_seconds=5.0)

    def _on_scrub(self, e: Any) -> None:
        if self.app.replay_run() is None:
            return
        self.app.replay_playing = False
        self.app.replay_t = float(self.replay_slider.value)

    def _on_replay(self, v: str) -> None:
        app = self.app
        if v == "Live":
            app.replay_t, app.replay_playing = None, False
        elif v == "Hold":
            app.replay_playing = False
        elif app.replay_run() is not None:
            if app.replay_t is None or app.replay_t >= self.replay_slider.max - 0.05:
                app.replay_t = 0.0
            app.replay_playing = True

    def _on_pilot_start(self, e: Any) -> None:
        set_value(self.accel, "1")
        msg = self.app.start(manual=True)
        self.start_msg.content = f"&#x26A0; {msg}" if msg else "pilot mode: set the throttle"
        for v in self.app.views.values():
            set_value(v.throttle, 0.0)

    def _on_throttle(self, e: Any) -> None:
        frac = float(self.throttle.value) / 100.0
        for v in list(self.app.views.values()):
            if v is not self and v.throttle.value != self.throttle.value:
                set_value(v.throttle, self.throttle.value)
        self.app.session.command(lambda r: _trainee(r, "throttle", frac))

    def _on_pilot_action(self, v: str) -> None:
        what = "rotate" if v == "Rotate" else "reject"
        self.app.session.command(lambda r: _trainee(r, what, 0.0))

    def _library_labels(self) -> list[str]:
        lib = self.app.library
        return [x.label for x in lib.entries()] if lib is not None else []

    def _on_file(self, v: str) -> None:
        lib = self.app.library
        if lib is None:
            return
        try:
            if v == "Load":
                entry = lib.find(self.file_dd.value)
                self.app.set_draft(lib.load(entry.label), entry.name)
                set_value(
                    self.save_name,
                    (entry.name if not entry.shipped else lib.free_name(entry.name + "_my")),
                )
                self.file_md.content = f"loaded {entry.label}"
            else:
                d = self.app.draft
                if d.scenario is None or not d.valid:
                    raise ScenarioError(["the scenario has problems; fix them before duplicating"])
                name = lib.free_name(f"{self.app.loaded_name}_copy")
                path = lib.save(d.scenario, name)
                self.app.set_draft(lib.load(name), name)
                set_value(self.save_name, name)
                self.file_md.content = f"duplicated as {name} ({path})"
                self.app.refresh_file_lists()
        except ScenarioError as exc:
            self.file_md.content = "\n\n".join(f"&#x26A0; {p}" for p in exc.problems)

    def _on_save(self, e: Any) -> None:
        lib = self.app.library
        if lib is None:
            self.file_md.content = "&#x26A0; no user scenarios folder"
            return
        d = self.app.draft
        try:
            if d.scenario is None or not d.valid:
                raise ScenarioError(["the scenario has problems; fix them before saving"])
            path = lib.save(d.scenario, self.save_name.value, overwrite=bool(self.overwrite.value))
            self.app.loaded_name = path.stem
            self.file_md.content = f"saved {path}; run it with `python -m app run {path}`"
            set_value(self.overwrite, False)
            self.app.refresh_file_lists()
        except ScenarioError as exc:
            self.file_md.content = "\n\n".join(f"&#x26A0; {p}" for p in exc.problems)

    def _on_search(self, v: str) -> None:
        self.app.start_search("energy" if v.startswith("Search Kh") else "correction")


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


def _chart(g: Any, title: str, label: str, color: str) -> Any:
    """A uPlot chart of a quantity and its command against time (x: seconds, not a date)."""
    return g.add_uplot(
        (np.zeros(1), np.zeros(1), np.zeros(1)),
        (
            uplot.Series(label="t, s"),
            uplot.Series(label=label, stroke=color, width=2),
            uplot.Series(label="commanded", stroke=color, dash=(6.0, 4.0), width=1),
        ),
        title=title,
        scales={"x": uplot.Scale(time=False)},
        aspect=2.2,
    )


def set_value(handle: Any, value: Any) -> None:
    """Set a GUI input's value from the server (its callbacks see no client)."""
    handle.value = value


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


def _trainee(run: LiveRun, what: str, value: float) -> None:
    """Pass the trainee's control to the simulation (pilot mode only)."""
    sim: Any = run.sim
    if not run.manual:
        return
    if what == "throttle":
        sim.trainee_throttle(value)
    elif what == "rotate":
        sim.trainee_rotate()
    elif what == "reject":
        sim.trainee_reject()


def serve(
    scenario: Scenario,
    host: str,
    port: int,
    library: ScenarioLibrary | None,
    path_note: str = "",
    db_path: Path | None = None,
    access: AccessPolicy | None = None,
) -> None:
    """Run the stand until interrupted (Ctrl-C)."""
    app = StandServer(scenario, host, port, library, db_path=db_path, access=access)
    print(
        f"takeoff stand: {app.url}  (scenario {scenario.name}{path_note}; Ctrl-C stops)", flush=True
    )
    print(f"takeoff stand: {app.access.describe()}; results in {app.stats.db_path}", flush=True)
    try:
        while True:
            time.sleep(1.0)
    except KeyboardInterrupt:
        pass
    finally:
        app.close()
