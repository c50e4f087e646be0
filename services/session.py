"""The live stand: one takeoff run in its own thread, paced in accelerated time, with the monitor
fed sample by sample. No UI here: the browser (ui/), the benchmark and the tests drive it alike.

The run is the same `TakeoffSim` that `python -m app run` executes; when it ends, the official
summary comes from the same `assess()`, so the browser and the command line agree.
"""

from __future__ import annotations

import math
import queue
import threading
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from dynamics.inertial import UNIT_INPUTS, InertialUnit, Measured, attitude_of_state
from dynamics.navigation import NAV_INPUTS, Estimated, Navigation, monitor_inputs
from dynamics.pilot import takeoff_roll_start_s
from dynamics.recording import COLUMN, PHASE_NAMES
from dynamics.scenario import Scenario
from dynamics.takeoff import TakeoffSim
from predictors.advisory import ADVISORY_TEXT, NOT_JUDGING
from predictors.monitor import AirMotion, Monitor, not_judging_reason
from services.debrief import debrief
from services.end_state import EndState, end_state, rejected_by
from services.takeoff_run import (
    RunResult,
    assess,
    event_times_s,
    monitor_config,
    monitor_constants,
    prepare,
)

MAX_ACCELERATION = math.inf
"""Time acceleration meaning "as fast as the machine goes"."""
CHUNK_CONTROL_STEPS = 15
"""Most control steps per slice of the simulation thread when paced (1 s of flight)."""
FULL_SPEED_CHUNK = 60
"""Control steps per slice at full speed (4 s of flight, a few ms): fewer thread hand-overs."""


@dataclass
class Frame:
    """What the indicator shows at one moment of a run (SI; runway coordinates, m)."""

    t_s: float
    x_m: float
    h_m: float  # height of the lowest point of the aircraft above the runway
    cas_mps: float
    gs_mps: float
    climb_mps: float
    theta_deg: float
    phase: str
    x_tvv_m: float | None  # the takeoff-possible point, once reached
    tvv_reached: bool
    x_dp_pred_m: float  # where it is predicted now (moves until reached), inf if never
    xg_v1_m: float
    xg_vr_m: float
    l_res_m: float  # runway reserve, m (-inf when the energy is never reached)
    advisory: str
    callouts: tuple[str, ...]  # V1, ROTATE, POSITIVE RATE ... seen so far
    outcome: str | None = None
    coasting: bool = False  # measured mode: no satellite fix for a while, the position coasts
    judging_note: str = ""  # why the advisory is not judging (SI sentence), "" while it judges
    rejected_by: str = ""  # on a reject: who (services.end_state.rejected_by), else ""


CALLOUTS = {
    "v1": "V1",
    "vr": "ROTATE",
    "positive_rate": "POSITIVE RATE",
    "engine_failure": "ENGINE FAILURE",
    "reject": "REJECT",
    "gear_up": "GEAR UP",
}


@dataclass
class LiveRun:
    """One takeoff in progress with its live monitor (no threads, no UI)."""

    scenario: Scenario
    manual: bool = False
    sim: TakeoffSim = field(init=False)
    frames: list[Frame] = field(default_factory=list)
    h_cmd_m: list[float] = field(default_factory=list)
    v_cmd_mps: list[float] = field(default_factory=list)
    result: RunResult | None = None
    debrief: dict[str, Any] | None = None  # pilot mode: the trainee's debrief
    end: EndState | None = None  # how the run ended, once it has
    error: str | None = None

    def __post_init__(self) -> None:
        self.sim = prepare(self.scenario)
        self.sc = self.sim.sc  # the scenario as flown (the defaults file's values in it)
        if self.manual:
            self.sim.set_manual(True)
        self.constants = monitor_constants(self.sc, self.sim.data)
        self.config = monitor_config(self.sc)
        self.predictor = Monitor(self.constants, self.config)
        self.sensor = InertialUnit(self.sc)
        st0 = self.sim.model.state()  # what the first sample will record: standing, lined up
        self.sensor.power_up(attitude_of_state(st0), st0.t_s - self.sim.t0_s)
        self._measured: list[Measured] = []  # the unit's measurements, slice by slice
        self.navigation = Navigation(self.sc)
        self._estimated: list[Estimated] = []  # measured mode: the estimator's, slice by slice
        self._fed = 0
        self._t_active: float | None = None
        self._events_seen = 0
        self._pilot_events_seen = 0
        self._callouts: list[str] = []

    @property
    def done(self) -> bool:
        """True once the run has an outcome and its assessment."""
        return self.result is not None or self.error is not None

    @property
    def t_s(self) -> float:
        """Simulated time since the start of the run, s."""
        return self.frames[-1].t_s if self.frames else 0.0

    @property
    def control_dt_s(self) -> float:
        """Simulated time of one control step, s."""
        return self.sc.sim.dt_s * self.sc.sim.control_every

    def advance(self, control_steps: int) -> bool:
        """Run up to control_steps control periods and feed the monitor; True while going."""
        if self.done:
            return False
        try:
            going = self.sim.advance(control_steps)
            self._feed()
            if not going:
                self.result = assess(
                    self.sim,
                    Measured.concat(self._measured),
                    Estimated.concat(self._estimated) if self.navigation.on else None,
                )
                st = self.sim.state
                self.end = end_state(
                    self.result.summary,
                    self.sim.x_end_m,
                    self.sim.x_asda_m,
                    st.x_m if st is not None else 0.0,
                    st.cas_mps if st is not None else 0.0,
                )
                if self.manual:
                    self.debrief = debrief(self.result.summary, self.result.series, self.end)
                if self.frames:
                    self.frames[-1].outcome = self.sim.outcome
        except Exception as exc:  # a failed run is an outcome to show, not a crash
            self.error = f"{type(exc).__name__}: {exc}"
            return False
        return going

    def _feed(self) -> None:
        sim = self.sim
        p = self.predictor
        while self._events_seen < len(sim.events):
            e = sim.events[self._events_seen]
            self._events_seen += 1
            if e.name in CALLOUTS:
                self._callouts.append(CALLOUTS[e.name])
        pev = sim.pilot.events  # the automation's own calls (positive rate)
        while self._pilot_events_seen < len(pev):
            name, _t = pev[self._pilot_events_seen]
            self._pilot_events_seen += 1
            if name == "positive_rate":
                self._callouts.append(CALLOUTS[name])
        if self._t_active is None:
            self._t_active = takeoff_roll_start_s(event_times_s([e.as_dict() for e in sim.events]))
        prof = sim.pilot.profile
        oei = bool(sim.pilot.failed)
        i0, i1 = self._fed, sim.n_rows
        if i1 <= i0:
            return
        rows = np.asarray([sim.row(i) for i in range(i0, i1)], dtype=float)
        c = lambda k: rows[:, COLUMN[k]]  # noqa: E731
        cols = {k: c(k) for k in (*UNIT_INPUTS, *NAV_INPUTS, *AirMotion.COLUMNS, "gear_pos")}
        m = self.sensor.measure(cols)
        self._measured.append(m)
        est: dict[str, np.ndarray] = {}
        if self.navigation.on:
            part = self.navigation.estimate(cols, m)
            self._estimated.append(part)
            est = part.columns()
        inp, nx = monitor_inputs({**cols, **m.columns(), **est})
        out = p.update_many(
            inp["t_s"],
            inp["x_m"],
            inp["h_cg_m"],
            inp["tas_mps"],
            inp["gs_mps"],
            nx,
            inp["wow_main"],
            (inp["gear_pos"] < 0.02).astype(float),
            t_active_s=self._t_active,
            air=AirMotion.of(inp),
        )
        coast = est.get("nav_coasting")
        ev = p.events()
        callouts = tuple(self._callouts)
        by = rejected_by(e.name for e in sim.events)
        first: dict[str, float] = {}  # each event's first time: why the monitor is not judging
        for e in sim.events:
            first.setdefault(e.name, e.t_s)
        for k in range(i1 - i0):
            r = rows[k]
            phase = int(r[COLUMN["phase"]])
            airborne = phase == 3
            # on the ground the command is the runway and the rotation speed; in the air the
            # energy control's setpoints (or the climb speed of the simple law)
            # (a reject commands a stop); never NaN, which blanks a uPlot chart
            self.h_cmd_m.append(prof.h_final_m if (prof is not None and airborne) else 0.0)
            v_cmd = sim.speeds.vr_mps if phase < 3 else 0.0
            if airborne:
                v_cmd = (
                    (prof.v_oei_mps if oei else prof.v_climb_mps)
                    if prof is not None
                    else sim.pilot.s.climb_speed_mps
                )
            self.v_cmd_mps.append(v_cmd)
            reached = bool(out["possible"][k] > 0.5)
            code = int(out["advisory"][k])
            t_k = float(r[COLUMN["t_s"]])
            note = (
                not_judging_reason(
                    bool(out["monitor_active"][k] > 0.5),
                    first.get("thrust_set", math.inf) <= t_k + 1e-6,
                    first.get("brake_release", math.inf) <= t_k + 1e-6,
                )
                if code == NOT_JUDGING
                else ""
            )
            self.frames.append(
                Frame(
                    t_s=t_k,
                    x_m=float(inp["x_m"][k]),  # where the monitor places it (its markers' frame)
                    h_m=float(r[COLUMN["h_low_m"]]),
                    cas_mps=float(r[COLUMN["cas_mps"]]),
                    gs_mps=float(r[COLUMN["gs_mps"]]),
                    climb_mps=float(r[COLUMN["climb_mps"]]),
                    theta_deg=float(r[COLUMN["theta_deg"]]),
                    phase=PHASE_NAMES[phase],
                    x_tvv_m=ev["x_tvv_m"] if reached else None,
                    tvv_reached=reached,
                    x_dp_pred_m=float(out["x_dp_corr_m"][k]),
                    xg_v1_m=float(out["xg_v1_m"][k]),
                    xg_vr_m=float(out["xg_vr_m"][k]),
                    l_res_m=float(out["l_res_corr_m"][k]),
                    advisory=ADVISORY_TEXT[code],
                    callouts=callouts,
                    coasting=bool(coast is not None and coast[k] > 0.5),
                    judging_note=note,
                    rejected_by=by if PHASE_NAMES[phase] in ("reject", "stopped") else "",
                )
            )
        self._fed = sim.n_rows

    def live_summary(self) -> dict[str, Any]:
        """The live monitor's own figures (what the indicator showed), for checks against assess()."""
        ev = self.predictor.events()
        return {"x_tvv_m": ev["x_tvv_m"], "possible_from_start": ev["possible_from_start"]}


class StandSession:
    """The stand's one run at a time: start, pause, step, reset, time acceleration, commands.

    The simulation runs in its own thread, paced so that simulated time advances at
    `acceleration` times the wall clock (inf: as fast as the machine goes). Commands from the
    browser (fail an engine now, the trainee's controls) are queued and applied between steps.
    """

    def __init__(self, scenario: Scenario) -> None:
        self.scenario = scenario
        self.run: LiveRun | None = None
        self.last: LiveRun | None = None  # the previous finished run, for replay
        self.acceleration = 8.0
        self.state = "ready"  # ready, preparing, running, paused, finished
        self.lock = threading.RLock()
        self._cmds: queue.Queue[Callable[[LiveRun], None]] = queue.Queue()
        self._wake = threading.Event()
        self._stop = threading.Event()
        self._anchor: tuple[float, float] | None = None  # (wall s, sim s)
        self._pending_steps = 0
        self.busy_s = 0.0  # wall time spent in the simulation slices of the present run
        self.generation = 0  # bumps on every start/reset: the UI redraws static parts
        self._thread = threading.Thread(target=self._loop, name="stand-sim", daemon=True)
        self._thread.start()

    # --- operator commands (any thread) ---------------------------------------------------------
    def start(self, scenario: Scenario | None = None, manual: bool = False) -> None:
        """Start a new run of the scenario (or the present one); a running run is replaced."""
        with self.lock:
            if scenario is not None:
                self.scenario = scenario
            sc = self.scenario
            self.state = "preparing"
            self.generation += 1
        try:
            run = LiveRun(sc, manual=manual)  # the data card takes a moment: outside the lock
        except Exception as exc:
            with self.lock:
                self.state = "ready"
            raise RuntimeError(f"the run could not start: {exc}") from exc
        with self.lock:
            if self.run is not None and self.run.done:
                self.last = self.run
            self.run = run
            self.state = "running"
            self.busy_s = 0.0
            self._anchor = None
            self._drain()
        self._wake.set()

    def pause(self) -> None:
        """Hold the simulated time."""
        with self.lock:
            if self.state == "running":
                self.state = "paused"

    def resume(self) -> None:
        """Let simulated time run again."""
        with self.lock:
            if self.state == "paused":
                self.state = "running"
                self._anchor = None
        self._wake.set()

    def step(self, control_steps: int = 1) -> None:
        """While paused: advance by control_steps control periods."""
        with self.lock:
            if self.state == "paused":
                self._pending_steps += control_steps
        self._wake.set()

    def reset(self) -> None:
        """Drop the present run; the stand is ready for the next start."""
        with self.lock:
            if self.run is not None and self.run.done:
                self.last = self.run
            self.run = None
            self.state = "ready"
            self.generation += 1
            self._drain()

    def set_acceleration(self, factor: float) -> None:
        """Time acceleration: 1 = real time, inf = as fast as the machine goes."""
        if not (factor >= 1.0):
            raise ValueError(f"time acceleration: must be at least 1 (real time); given {factor}")
        with self.lock:
            self.acceleration = factor
            self._anchor = None
        self._wake.set()

    def command(self, fn: Callable[[LiveRun], None]) -> None:
        """Queue an action on the running simulation (applied between two steps)."""
        self._cmds.put(fn)
        self._wake.set()

    def fail_engine_now(self, engine: int) -> None:
        """Fail an engine (1 = left) at the present moment of the run."""
        self.command(lambda r: r.sim.fail_engine_now(engine))

    def close(self) -> None:
        """Stop the simulation thread."""
        self._stop.set()
        self._wake.set()
        self._thread.join(timeout=5.0)

    def wait_finished(self, timeout_s: float = 120.0) -> bool:
        """Block until the present run has finished (for tests and the benchmark)."""
        t_end = time.monotonic() + timeout_s
        while time.monotonic() < t_end:
            with self.lock:
                if self.run is not None and self.run.done:
                    return True
            time.sleep(0.01)
        return False

    # --- the simulation thread ------------------------------------------------------------------
    def _drain(self) -> None:
        while True:
            try:
                self._cmds.get_nowait()
            except queue.Empty:
                return

    def _apply_commands(self, run: LiveRun) -> None:
        while True:
            try:
                fn = self._cmds.get_nowait()
            except queue.Empty:
                return
            fn(run)

    def _loop(self) -> None:
        while not self._stop.is_set():
            with self.lock:
                run, state = self.run, self.state
                n = 0
                if run is not None and not run.done and state in ("running", "paused"):
                    self._apply_commands(run)
                    if state == "running":
                        n = self._steps_due(run)
                    elif self._pending_steps:
                        n, self._pending_steps = self._pending_steps, 0
                if n:
                    t0 = time.perf_counter()
                    run.advance(n)  # type: ignore[union-attr]
                    self.busy_s += time.perf_counter() - t0
                    if run is not None and run.done:
                        self.state = "finished"
            if n and self.acceleration == MAX_ACCELERATION:
                time.sleep(0)  # let the server's threads have the interpreter
            elif not n:
                self._wake.wait(timeout=0.004)
                self._wake.clear()

    def paced_time_s(self) -> float | None:
        """The simulated time the pacing aims at now, s (None at full speed or when not running).

        The model advances in control steps (15 Hz of simulated time); at low acceleration the
        display extrapolates the last sample to this time so that it still moves smoothly.
        """
        with self.lock:
            if self.state != "running" or self._anchor is None or math.isinf(self.acceleration):
                return None
            wall0, sim0 = self._anchor
            return sim0 + (time.perf_counter() - wall0) * self.acceleration

    def _steps_due(self, run: LiveRun) -> int:
        if self.acceleration == MAX_ACCELERATION:
            return FULL_SPEED_CHUNK
        now = time.perf_counter()
        if self._anchor is None:
            self._anchor = (now, run.t_s)
        wall0, sim0 = self._anchor
        target = sim0 + (now - wall0) * self.acceleration
        due = int((target - run.t_s) / run.control_dt_s)
        if due > 4 * CHUNK_CONTROL_STEPS:  # the machine cannot keep up: re-anchor, no burst
            self._anchor = (now, run.t_s)
            due = CHUNK_CONTROL_STEPS
        return max(0, min(due, CHUNK_CONTROL_STEPS))
