"""The browser stand: the viser server, the browsers connecting, the draft scenario, the runs.

One `StandSession` (services/session.py) runs the takeoff; this module only shows it and passes
the operator's actions on: the draft scenario the panel edits, starting runs and coefficient
searches, the replay of the last run, and the publish loop that sends every browser the same
`Snapshot` 30 times a second. Every browser gets its own panel and view (units, camera;
ui/client_view.py); one of them is the operator (ui/operator_role.py), the others see the same run
with a read-only panel.
"""

from __future__ import annotations

import errno
import queue
import threading
import time
import warnings
from bisect import bisect_left
from pathlib import Path
from typing import Any

import viser

from dynamics.catalog import known_aircraft
from dynamics.prediction_settings import NEUTRAL_COEFFICIENTS
from dynamics.scenario import Scenario
from dynamics.scenario_input import set_dotted
from services.auth import AccessPolicy, OriginPolicy, load_operator_token
from services.coefficient_search import fit_correction, search_energy_gains
from services.debrief import debrief_lines
from services.library import DEFAULT_DB, ScenarioLibrary
from services.net import PortBusyError, check_port_free
from services.session import LiveRun, StandSession
from services.throttle import FailureThrottle
from ui.client_view import ClientView
from ui.fields import Draft, FieldSpec, panel_fields
from ui.guard import install as install_guard
from ui.guard import is_live, peer_address, register, unregister
from ui.operator_role import OperatorRole
from ui.snapshot import Snapshot, extrapolated
from ui.stats_panel import StatsController, StatsView
from ui.units import System, fmt_length, fmt_speed

# a panel built for a browser that left meanwhile: viser drops its messages, and so do we
warnings.filterwarnings(
    "ignore", message=r"Queued a \w+ on a closed connection", category=UserWarning
)

PUBLISH_HZ = 30.0
"""How often the browsers are updated, per second (viser delivers up to ~56/s)."""
REPLAY_MAX_ACCELERATION = 32.0
BUILD_DELAY_S = 0.3
"""A browser's panel is built this long after it connected, s, and only if it still is (a
connection that aborts at once costs no panel)."""
SWEEP_S = 1.0
"""How often connections viser reported but already closed are dropped, s."""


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
        origins: OriginPolicy | None = None,
        throttle: FailureThrottle | None = None,
    ) -> None:
        check_port_free(host, port)
        install_guard()  # a foreign Origin or Host refused with 403 (ui/guard.py)
        # beyond loopback only the operator token grants control (services/auth.py)
        policy = access if access is not None else AccessPolicy(host, load_operator_token())
        self.server = viser.ViserServer(host=host, port=port, verbose=False)
        if port != 0 and self.server.get_port() != port:  # viser moved on: refuse, do not move
            self.server.stop()
            raise PortBusyError(errno.EADDRINUSE, f"port {port} on {host} is busy")
        self.host, self.port = host, self.server.get_port()
        # the Host and Origin a request must carry: the API's policy (services/auth.py)
        self.origins = origins if origins is not None else OriginPolicy(host)
        register(self.port, self.origins)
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
        self.views: dict[int, ClientView] = {}
        # which browser operates; its own small lock, never held while a panel is built
        self.role = OperatorRole(
            policy,
            threading.Lock(),
            self.views,
            address_of=lambda client_id: peer_address(self.server, client_id),
            throttle=throttle,
        )
        self._builds: queue.Queue[tuple[float, viser.ClientHandle | None]] = queue.Queue()
        self.replay_t: float | None = None  # None: live; else the replayed run's time, s
        self.replay_playing = False
        self.job: str = ""  # the running coefficient search, if any
        self.job_text = ""
        self.search_evals = 30  # flights the Kh, Kv search may spend
        self.publish_hz = publish_hz
        self.published = 0  # publish ticks so far (for the benchmark)
        aircraft = known_aircraft()
        names = list(NEUTRAL_COEFFICIENTS["energy"])
        self.fields: list[FieldSpec] = panel_fields(aircraft, names)
        self.stats = StatsController(self, db_path or DEFAULT_DB)  # the Statistics tab's campaigns
        self.server.on_client_connect(self._connect)
        self.server.on_client_disconnect(self._disconnect)
        self._stop = threading.Event()
        self._pub = threading.Thread(target=self._publish_loop, name="stand-publish", daemon=True)
        self._pub.start()
        self._builder = threading.Thread(target=self._build_loop, name="stand-panels", daemon=True)
        self._builder.start()

    @property
    def url(self) -> str:
        """Where a browser opens the stand."""
        host = self.host if self.host not in ("0.0.0.0", "::") else "127.0.0.1"
        return f"http://{host}:{self.port}/"

    def close(self) -> None:
        """Stop publishing, the simulation and the web server."""
        self._stop.set()
        self._builds.put((0.0, None))
        self._pub.join(timeout=5.0)
        self._builder.join(timeout=5.0)
        unregister(self.port)
        self.stats.close()
        self.session.close()
        self.server.stop()

    # --- browsers --------------------------------------------------------------------------------
    # viser awaits these two on its event loop, in the order the connection saw them: they only
    # note the event (no lock held for long, nothing built); the panel is built by one thread of
    # ours (`_build_loop`), never on viser's thread pool, where the operator's clicks run.
    async def _connect(self, client: viser.ClientHandle) -> None:
        if not is_live(self.server, client.client_id):
            return  # reported after its connection closed: no panel, no role
        if self.role.arrive(client.client_id):  # on loopback the first browser in operates
            self._builds.put((0.0, None))  # the other panels say who operates now
        self._builds.put((time.monotonic() + BUILD_DELAY_S, client))

    async def _disconnect(self, client: viser.ClientHandle) -> None:
        was_operator = self.role.is_operator(client.client_id)
        self.role.leave(client.client_id)  # gone: another browser may take control
        self.views.pop(client.client_id, None)
        if was_operator:
            self._builds.put((0.0, None))

    def _build_loop(self) -> None:
        """Build the panels of browsers still connected after BUILD_DELAY_S, one at a time;
        a (0, None) entry refreshes who operates; every SWEEP_S drop closed connections."""
        next_sweep = time.monotonic() + SWEEP_S
        while not self._stop.is_set():
            if time.monotonic() >= next_sweep:
                next_sweep = time.monotonic() + SWEEP_S
                self._sweep()
            try:
                due, client = self._builds.get(timeout=SWEEP_S)
            except queue.Empty:
                continue
            if self._stop.is_set():
                return
            if client is None:
                self.role.refresh()
                continue
            if self._stop.wait(max(0.0, due - time.monotonic())):
                return
            try:
                self._build(client)
            except Exception as exc:  # a browser that left mid-build, or a drawing problem
                if is_live(self.server, client.client_id):
                    print(f"stand: panel error: {type(exc).__name__}: {exc}")

    def _build(self, client: viser.ClientHandle) -> None:
        cid = client.client_id
        if cid not in self.role.connected() or not is_live(self.server, cid):
            return  # gone before its turn: nothing to build
        view = ClientView(self, client)  # outside the stand's lock: clicks are not held up
        with self.lock:
            if cid not in self.role.connected():
                return
            self.views[cid] = view
            view.sync_values()  # edits made while it was built
        view.set_editable(self.role.is_operator(cid))

    def _sweep(self) -> None:
        """Forget browsers whose connection closed without viser reporting it to us."""
        for cid in self.role.connected():
            if not is_live(self.server, cid):
                self._builds.put((0.0, None))
                self.role.leave(cid)
                self.views.pop(cid, None)

    @property
    def operator(self) -> int | None:
        """The operating browser's client id, if any (the role's holder)."""
        return self.role.holder

    @operator.setter
    def operator(self, client_id: int | None) -> None:
        self.role.holder = client_id

    def take_control(self, client_id: int, token: str | None = None) -> str:
        """Give the operator's role to a browser if the access policy allows it; a message on
        refusal ("" when granted)."""
        return self.role.take(client_id, token)

    def stats_views(self) -> list[StatsView]:
        """Every connected browser's Statistics tab."""
        return [v.stats for v in list(self.views.values()) if getattr(v, "stats", None)]

    def notify_all_values(self) -> None:
        """Push the draft's values and messages to every panel."""
        for v in list(self.views.values()):
            v.sync_values()

    # --- operator actions (called from the panel callbacks) ---------------------------------
    def edit(self, spec: FieldSpec, value: Any) -> None:
        """Apply one control's value to the draft and validate it."""
        with self.lock:
            self.draft.edit(spec, value)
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

    def debrief_lines(self, system: System) -> list[str]:
        """The last pilot-mode run's debrief, as sentences for the trainee in a browser's units."""
        r = self.session.run if self.session.run is not None else self.session.last
        if r is None or not r.manual:
            return []
        if r.debrief is None:
            return [f"the run ended without a result: {r.error}"] if r.error else []
        return debrief_lines(
            r.debrief, lambda v: fmt_speed(v, system), lambda x: fmt_length(x, system)
        )

    def replay_run(self) -> LiveRun | None:
        """The run a replay shows: the finished present run, else the previous one."""
        r = self.session.run
        if r is not None and r.done:
            return r
        return self.session.last

    def refresh_file_lists(self) -> None:
        """Show the library's present files in every panel."""
        for v in list(self.views.values()):
            v.show_file_list()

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
                    changes, text = search_energy_gains(sc, self.search_evals)
                else:
                    changes, text = fit_correction(sc, self.library)
                # into the draft as it is now: edits made while the search ran are kept
                with self.lock:
                    for k, v in changes.items():
                        set_dotted(self.draft.data, k, v, remove_none=True)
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


def serve(
    scenario: Scenario,
    host: str,
    port: int,
    library: ScenarioLibrary | None,
    path_note: str = "",
    db_path: Path | None = None,
    access: AccessPolicy | None = None,
    origins: OriginPolicy | None = None,
) -> None:
    """Run the stand until interrupted (Ctrl-C)."""
    app = StandServer(
        scenario,
        host,
        port,
        library,
        db_path=db_path,
        access=access,
        origins=origins,
    )
    print(
        f"takeoff stand: {app.url}  (scenario {scenario.name}{path_note}; Ctrl-C stops)", flush=True
    )
    print(
        f"takeoff stand: {app.role.access.describe()}; results in {app.stats.db_path}", flush=True
    )
    try:
        while True:
            time.sleep(1.0)
    except KeyboardInterrupt:
        pass
    finally:
        app.close()
