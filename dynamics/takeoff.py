"""One takeoff: scenario and takeoff data in, time series and summary out. The one simulation
loop of the stand.

The same object runs headless (`python -m app run`), in tests, in campaign workers and behind
the browser, which calls `advance()` in slices and reads `series`/`state` as it goes. Its
takeoff data (speeds, thrust, the data card) are given to it (`dynamics.preflight`).
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable
from typing import Any

import numpy as np

from dynamics.air_data import mean_air_speed_mps
from dynamics.atmosphere import tas_from_cas_mps
from dynamics.catalog import aircraft_type
from dynamics.energy_control import ClimbProfile, EnergyController, EnergyGains
from dynamics.energy_height import energy_height_m, required_energy_m
from dynamics.environment import Environment
from dynamics.gusts import GustProcess
from dynamics.model import FlightModel, State
from dynamics.pilot import Phase, Pilot, PilotSettings, climb_speed_mps
from dynamics.recording import SERIES_COLUMNS, Event, EventLog, TakeoffResult, state_row
from dynamics.scenario import Scenario
from dynamics.speeds import clmax
from dynamics.takeoff_data import TakeoffData, flaps_deg
from dynamics.thrust import lever_for_thrust_fraction
from dynamics.trainee import TraineeControls
from dynamics.units import FT_M, KMH_MPS, KT_MPS
from dynamics.wet_braking import WetBrakes

ENERGY_GAIN_NAMES = ("kh", "kv", "k_tp", "k_ti", "k_ep_deg", "k_ei_deg", "capture_lead_s")
"""The energy control gains a scenario (or the defaults file) may set."""
SCREEN_HEIGHT_M = 35.0 * FT_M
"""CS 25.111 screen height, dry runway, m."""
RUNWAY_HALF_WIDTH_M = 22.5
"""Half width of a 45 m runway, m."""
SETTLE_TIME_S = 2.0
"""Time on the brakes at idle before the takeoff starts (gear settles), s."""


class TakeoffSim:
    """A takeoff in progress. Build it, call advance() until done, then summary()."""

    def __init__(self, sc: Scenario, data: TakeoffData) -> None:
        self.sc = sc
        self.data = data
        self.stop_at: str | None = None  # data-card runs: "35ft", or "energy" (and 35 ft)
        self.at = aircraft_type(sc.aircraft)
        at = self.at
        self.env = Environment.from_scenario(sc)
        self.dt_s = sc.sim.dt_s
        self.model = FlightModel(at, self.dt_s)
        self.flaps_deg = flaps_deg(sc, at)
        self.model.set_mass_cg(sc.mass.gross_kg, sc.mass.cg_mac)
        e = self.env
        # ambient first (the IC is computed in it), again after run_ic, which resets the wind
        elev = sc.airfield.elevation_m
        self.model.set_ambient(e.isa_dev_c, e.p_pa, elev, 0.0, 0.0)
        self.model.place_on_runway(
            sc.airfield.elevation_m,
            sc.airfield.runway_heading_deg,
            at.flap_cmd_norm(self.flaps_deg),
            e.wind_north_mps,
            e.wind_east_mps,
        )
        self.model.set_ambient(e.isa_dev_c, e.p_pa, elev, e.wind_north_mps, e.wind_east_mps)
        self.model.set_turbulence(
            sc.weather.turbulence, sc.weather.wind_speed_mps, sc.weather.turbulence_seed
        )
        self.wet = WetBrakes(self.model, e) if e.wet_braking is not None else None
        if self.wet is None:
            self.model.set_surface(e.rolling_mu, e.braking_mu)
        self.model.set_thrust_factor(sc.engines.thrust_factor)
        w = sc.weather
        self.gust = (
            GustProcess(w.gust_mps, w.wind_from_deg, w.turbulence_seed, w.gust_dist)
            if w.gust_mps > 0.0
            else None
        )
        self.speeds = data.speeds
        self.card = data.card
        self.thrust_fraction = data.thrust_fraction
        contacts = self.model.contacts
        noses = [contacts[i] for i in self.model.i_nose]
        mains = [contacts[i] for i in self.model.i_main]
        wheelbase = (
            abs(np.mean([c.x_m for c in mains]) - np.mean([c.x_m for c in noses]))
            if noses and mains
            else 15.0
        )
        style = sc.procedure.style
        self.pilot = Pilot(
            PilotSettings(
                n_engines=at.engines,
                v1_mps=self.speeds.v1_mps,
                vr_mps=self.speeds.vr_mps,
                v2_mps=self.speeds.v2_mps,
                takeoff_throttle=lever_for_thrust_fraction(self.thrust_fraction),
                advance_time_s=2.0 if style == "energetic" else 8.0,
                static_takeoff=style == "energetic",
                rotation_rate_dps=sc.procedure.rotation_rate_dps,
                takeoff_pitch_deg=min(12.5, at.tail_strike_pitch_deg - 2.0),
                tail_strike_pitch_deg=at.tail_strike_pitch_deg,
                climb_speed_mps=climb_speed_mps(
                    self.speeds.v2_mps, sc.procedure.climb_speed_increment_kt
                ),
                gear_up_delay_s=sc.procedure.gear_up_delay_s,
                wheelbase_m=float(wheelbase),
                max_steer_deg=max((c.max_steer_deg for c in contacts), default=0.0) or 10.0,
                takeoff_trim=at.takeoff_trim_for(sc.mass.cg_mac),
            ),
            dt_s=self.dt_s * sc.sim.control_every,
        )
        self._setup_energy_control()
        # geometry of the test
        self.x_end_m = sc.airfield.tora_eff_m
        self.x_asda_m = sc.airfield.asda_eff_m
        self.x_obs_m = self.x_end_m + sc.obstacle.distance_m
        self.h_obs_m = sc.obstacle.height_m
        # the truth judges against the V2 of the mass flown (data.v2_true_mps)
        self.v2_true_mps = data.v2_true_mps
        self.v2_tas_mps = tas_from_cas_mps(data.v2_true_mps, e.p_pa, e.t_k)
        self._vr_kts = self.speeds.vr_mps / KT_MPS
        self.e_req_m = required_energy_m(self.h_obs_m, self.v2_tas_mps)
        # bookkeeping
        self._rows: list[tuple[float, ...]] = []
        self._series_cache: tuple[int, dict[str, np.ndarray]] | None = None
        self.log = EventLog()
        self.events: list[Event] = self.log.events
        self.steps = 0
        self.outcome: str | None = None
        self.outcome_reason = ""
        self.done = False
        self.state: State | None = None
        self._k = 0
        self._failed = False
        self._t_fail_s: float | None = None
        self._spooldown: int | None = None
        self._airborne_once = False
        self.obstacle_clearance_m: float | None = None
        self.x_energy_m: float | None = None  # the scored truth: relative to the mean air
        self.x_energy_tas_m: float | None = None  # with the true airspeed (gusts in it)
        self.min_speed_after_liftoff_mps: float | None = None
        self.min_speed_after_35ft_mps: float | None = None
        self.max_abs_y_ground_m = 0.0
        self.tail_strike = False
        self.wall_time_s = 0.0
        self.trainee = TraineeControls(self.pilot)
        self._settle()

    # --- set-up helpers -----------------------------------------------------------------------
    def _setup_energy_control(self) -> None:
        """The airborne energy control system, with its gains (scenario values over defaults)."""
        ecs = self.sc.energy_control
        if not ecs.enabled:
            return
        given = {k: getattr(ecs, k) for k in ENERGY_GAIN_NAMES if getattr(ecs, k) is not None}
        gains = EnergyGains(**given)
        if self.sc.procedure.style == "energetic":
            gains = gains.scaled(1.3)
        _, alpha_max = clmax(self.at.name, self.flaps_deg, round(self.sc.mass.cg_mac, 3))
        self.pilot.energy = EnergyController(
            gains,
            lever_top=self.pilot.s.takeoff_throttle,
            alpha_max_deg=alpha_max,
            thrust_hold_floor_m=self.sc.obstacle.height_m,
        )
        self.pilot.profile = ClimbProfile(
            h_final_m=self.sc.obstacle.height_m + ecs.altitude_margin_m,
            v_climb_mps=self.pilot.s.climb_speed_mps,
            v_oei_mps=self.speeds.v2_mps,
        )
        self.pilot.energy_every = ecs.rate_every
        self.pilot.nan_every_s = ecs.nan_every_s

    def _settle(self) -> None:
        m = self.model
        n = int(SETTLE_TIME_S / self.dt_s)
        for _ in range(n):
            m.command((0.0,) * self.at.engines, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, True, 0.0)
            m.step()
        m.mark_datum()
        st = m.state()
        self.t0_s = st.t_s
        self.log.t0_s = st.t_s
        self.idle_n2_pct = st.n2_pct

    def _mean_air_speed_mps(self, st: State) -> float:
        """The speed relative to the mean air mass (the scenario's mean wind, no gusts), m/s."""
        e = self.env
        return mean_air_speed_mps(
            st.gs_mps, st.vy_mps, st.climb_mps, -e.headwind_mps, -e.crosswind_mps
        )

    def _energy_point_m(
        self, name: str, st: State, pv: State, speed_mps: Callable[[State], float]
    ) -> float | None:
        """Where E = h + V^2/2g, V the given speed, reached E_req (logged as the event `name`),
        ground coordinate m; None while it has not."""
        e = energy_height_m(st.h_cg_m, speed_mps(st))
        if e < self.e_req_m:
            return None
        self.log.crossing(name, st, e, energy_height_m(pv.h_cg_m, speed_mps(pv)), self.e_req_m)
        return self.log.events[-1].x_m

    # --- running ------------------------------------------------------------------------------
    def _record(
        self, st: State, lever: float, cmd_el: float, cmd_rud: float, cmd_steer: float, brake: float
    ) -> None:
        p = self.pilot
        trim = p.trim if p.trim is not None else 0.0
        self._rows.append(
            state_row(
                st,
                st.t_s - self.t0_s,
                lever,
                cmd_el,
                cmd_rud,
                cmd_steer,
                brake,
                trim,
                p.phase,
                self._mean_air_speed_mps(st),
            )
        )

    @property
    def engine_failed(self) -> bool:
        """True once an engine has failed in this run (the stand models one failure per run)."""
        return self._failed

    @property
    def n_rows(self) -> int:
        """How many time-series samples have been recorded so far."""
        return len(self._rows)

    def row(self, i: int) -> tuple[float, ...]:
        """Recorded sample i, one value per column of SERIES_COLUMNS (SI)."""
        return self._rows[i]

    @property
    def series(self) -> dict[str, np.ndarray]:
        """The recorded time series so far, one array per column of SERIES_COLUMNS (SI)."""
        if self._series_cache is None or self._series_cache[0] != len(self._rows):
            arr = np.asarray(self._rows, dtype=float).reshape(-1, len(SERIES_COLUMNS))
            self._series_cache = (
                len(self._rows),
                {k: arr[:, i] for i, k in enumerate(SERIES_COLUMNS)},
            )
        return self._series_cache[1]

    def _failure_due(self, st: State) -> bool:
        f = self.sc.failure
        if f.engine == 0 or self._failed or self.pilot.phase in (Phase.HOLD,):
            return False
        t = st.t_s - self.t0_s
        if f.at_time_s is not None:
            return t >= f.at_time_s
        if f.at_speed_kmh is not None:
            return st.cas_mps >= f.at_speed_kmh * KMH_MPS
        if f.at_position_m is not None:
            return st.x_m >= f.at_position_m
        if f.at_v1:
            return st.cas_mps >= self.speeds.v1_mps
        return False

    def fail_engine_now(self, engine: int) -> None:
        """Fail an engine (1 = left ... as pilots count) at the present moment."""
        if self._failed or self.state is None:
            return
        self._failed = True
        idx = engine - 1
        # A turbofan failure: fuel control lost, the spool runs down at the engine's own
        # deceleration rate (JSBSim turbine dynamics, lever to idle), then flames out and
        # windmills. JSBSim's cutoff alone would drop the thrust to zero in one step.
        self.pilot.fail_engine(idx)
        if self.at.engine_rundown_in_model:
            self.model.set_engine_running(idx, False)  # the file models the run-down
        else:
            self._spooldown = idx
        self._t_fail_s = self.state.t_s
        self.log.log("engine_failure", self.state)
        r = self.sc.reject
        if (
            r.enabled
            and r.trigger == "failure"
            and (self.state.cas_mps < self.speeds.v1_mps or r.above_v1)
        ):
            self.pilot.order_reject(self.state.t_s + r.recognition_delay_s)

    # --- the trainee (pilot mode) ---------------------------------------------------------------
    @property
    def manual(self) -> bool:
        """True when a trainee flies the ground run (set_manual)."""
        return self.pilot.manual

    def set_manual(self, on: bool) -> None:
        """Manual (trainee) or automatic ground run; only before the first advance()."""
        if self.state is not None:
            raise ValueError(
                "set_manual: the run has already started "
                f"(t = {self.state.t_s - self.t0_s:.2f} s); choose manual or automatic "
                "before the first advance()"
            )
        self.pilot.manual = bool(on)

    def _need_manual(self, what: str) -> None:
        if not self.pilot.manual:
            raise ValueError(
                f"{what}: the automation flies this run; call set_manual(True) before it starts"
            )

    def trainee_throttle(self, fraction: float) -> None:
        """The trainee's throttle lever, fraction 0..1 of takeoff thrust (clipped); manual mode."""
        self._need_manual("trainee_throttle")
        self.trainee.throttle(fraction)

    def trainee_rotate(self) -> bool:
        """The trainee rotates, at the next control step; manual mode. True if taken (on the
        roll, no reject ordered, not yet rotating); otherwise ignored."""
        self._need_manual("trainee_rotate")
        return self.trainee.rotate(not self.done)

    def trainee_reject(self) -> bool:
        """The trainee rejects the takeoff, at the next control step. True if taken (run
        started, still on the ground, no reject ordered); otherwise ignored."""
        return self.trainee.reject(not self.done and self.state is not None, self._airborne_once)

    def _check(self, st: State) -> None:
        sc = self.sc
        p = self.pilot
        t_rel = st.t_s - self.t0_s
        if not st.ok or abs(st.phi_rad) > math.radians(60) or not (-0.5 < st.theta_rad < 0.8):
            self._finish("diverged", f"state out of bounds at t={t_rel:.2f} s (phi/theta/NaN)")
            return
        if self._failure_due(st):
            self.fail_engine_now(sc.failure.engine)
        if self._spooldown is not None and self._t_fail_s is not None:
            i = self._spooldown
            if st.n2_pct[i] <= self.idle_n2_pct[i] + 1.0 or st.t_s - self._t_fail_s > 6.0:
                self.model.set_engine_running(i, False)
                self._spooldown = None
        r = sc.reject
        if (
            r.enabled
            and r.trigger == "speed"
            and r.at_speed_kmh is not None
            and st.cas_mps >= r.at_speed_kmh * KMH_MPS
        ):
            p.order_reject(st.t_s)
        on_ground = st.wow_main or st.wow_nose
        if p.phase != Phase.HOLD:
            self.log.log("brake_release", st)
        pv = self.log.prev if self.log.prev is not None else st
        if p.phase != Phase.HOLD:
            self.log.crossing("v1", st, st.cas_mps, pv.cas_mps, self.speeds.v1_mps)
            self.log.crossing("vr", st, st.cas_mps, pv.cas_mps, self.speeds.vr_mps)
        if p.thrust_set:
            self.log.log("thrust_set", st)
        if p.phase == Phase.REJECT:
            self.log.log("reject", st)
        if not p.gear_down:
            self.log.log("gear_up", st)
        if st.wow_tail:
            self.tail_strike = True
            self.log.log("tail_strike", st)
        if on_ground and not self._airborne_once:
            self.max_abs_y_ground_m = max(self.max_abs_y_ground_m, abs(st.y_m))
            if abs(st.y_m) > RUNWAY_HALF_WIDTH_M:
                self._finish("runway_excursion", f"left the runway side at x={st.x_m:.0f} m")
                return
        if not on_ground and p.phase in (Phase.ROTATE, Phase.AIRBORNE) and not self._airborne_once:
            self._airborne_once = True
            self.log.log("liftoff", st)
        if self._airborne_once:
            v = st.cas_mps
            self.min_speed_after_liftoff_mps = min(self.min_speed_after_liftoff_mps or v, v)
            self.log.crossing("35ft", st, st.h_low_m, pv.h_low_m, SCREEN_HEIGHT_M)
            if "35ft" in self.log.seen:
                self.min_speed_after_35ft_mps = min(self.min_speed_after_35ft_mps or v, v)
                if self.stop_at == "35ft":
                    self._finish("cleared", "data-card run: stopped at 35 ft")
                    return
            if st.wow_main and "35ft" in self.log.seen:
                self._finish("diverged", "settled back onto the ground after 35 ft")
                return
        # energy point (truth): relative to the mean air mass (scored), and with the true
        # airspeed, gusts included (today's figure, beside it)
        if p.phase != Phase.HOLD:
            if self.x_energy_m is None:
                self.x_energy_m = self._energy_point_m(
                    "energy_reached", st, pv, self._mean_air_speed_mps
                )
            if self.x_energy_tas_m is None:
                self.x_energy_tas_m = self._energy_point_m(
                    "energy_reached_tas", st, pv, lambda s: s.tas_mps
                )
        reached = None not in (self.x_energy_m, self.x_energy_tas_m) and "35ft" in self.log.seen
        if self.stop_at == "energy" and reached:
            self._finish("cleared", "data-card run: stopped at the energy point and 35 ft")
            return
        # ground outcomes
        if p.phase == Phase.STOPPED:
            self.log.log("stopped", st)
            self._finish(
                "rejected_stopped" if st.x_m <= self.x_asda_m else "rejected_overrun",
                f"stopped at x={st.x_m:.0f} m (ASDA end {self.x_asda_m:.0f} m)",
            )
            return
        if p.phase == Phase.REJECT and st.x_m > self.x_asda_m + 300.0:
            self._finish(
                "rejected_overrun", f"still at {st.gs_mps:.1f} m/s 300 m past the ASDA end"
            )
            return
        if (
            on_ground
            and not self._airborne_once
            and st.x_m > self.x_end_m
            and p.phase != Phase.REJECT
        ):
            self._finish(
                "overrun", f"wheels on the ground at the runway end, {st.cas_mps:.1f} m/s CAS"
            )
            return
        # obstacle
        if st.x_m >= self.x_obs_m and self.obstacle_clearance_m is None:
            self.log.crossing("obstacle", st, st.x_m, pv.x_m, self.x_obs_m)
            self.obstacle_clearance_m = self.log.events[-1].h_low_m - self.h_obs_m
            if self.obstacle_clearance_m < 0.0:
                self._finish(
                    "obstacle_strike", f"{-self.obstacle_clearance_m:.1f} m below the obstacle top"
                )
                return
        if (
            self.obstacle_clearance_m is not None
            and (
                (self.x_energy_m is not None and self.x_energy_tas_m is not None)
                or st.x_m > self.x_obs_m + sc.sim.energy_cap_m
            )
            and st.x_m >= self.x_obs_m + sc.sim.fly_past_obstacle_m
        ):
            self._finish(
                "cleared",
                "obstacle passed"
                + ("" if self.x_energy_m is not None else "; energy never reached"),
            )
            return
        if t_rel > sc.sim.max_time_s:
            self._finish("timeout", f"no outcome after {sc.sim.max_time_s:.0f} s")

    def _finish(self, outcome: str, reason: str) -> None:
        if self.done:
            return
        self.outcome = outcome
        self.outcome_reason = reason
        self.done = True

    def advance(self, control_steps: int = 1_000_000_000) -> bool:
        """Run up to control_steps control periods; returns True while the run goes on."""
        m = self.model
        every = self.sc.sim.control_every
        rec_steps = self.sc.sim.record_control_steps
        t_wall = time.perf_counter()
        p = self.pilot
        run = m.fdm.run
        cas_kts = m.cas_kts_getter
        for _ in range(control_steps):
            if self.done:
                break
            st = m.state()
            self.state = st
            self._check(st)
            self.log.prev = st
            if self.done:
                break
            if p.manual or self.trainee.orders:
                self.trainee.hand_over(st, self.log)
            cmd = p.update(st)
            if self.wet is not None and (st.wow_main or st.wow_nose):
                self.wet.update(st.gs_mps)  # CS 25.109(c): the braking of this ground speed
            if self.gust is not None:
                gust = self.gust.step(self.dt_s * every, st.tas_mps, max(0.0, st.h_low_m))
                until = self.sc.weather.gust_until_m
                self.model.set_gust(*(gust if until is None or st.x_m < until else (0.0, 0.0)))
            if "rotate" not in self.log.seen and p.phase in (Phase.ROTATE, Phase.AIRBORNE):
                self.log.log("rotate", st)
            m.command(
                tuple(cmd.throttle),
                cmd.elevator,
                cmd.aileron,
                cmd.rudder,
                cmd.steer,
                cmd.brake,
                cmd.spoiler,
                cmd.gear_down,
                cmd.pitch_trim,
            )
            if self._k % rec_steps == 0:
                self._record(
                    st,
                    cmd.throttle[0] if cmd.throttle else 0.0,
                    cmd.elevator,
                    cmd.rudder,
                    cmd.steer,
                    cmd.brake,
                )
            self._k += 1
            # Between control steps the model runs alone; on the roll, the automation is
            # woken at the model step where VR is reached, so rotation does not wait for the
            # next control tick (rotation timing independent of the control rate). A trainee
            # (manual mode) rotates on order, not at VR: no wake.
            wake_kts = self._vr_kts if p.phase == Phase.ROLL and not p.manual else None
            for _ in range(every):
                if not run():
                    self._finish("diverged", "JSBSim stopped")
                    break
                self.steps += 1
                if wake_kts is not None and cas_kts() >= wake_kts:
                    break
        self.wall_time_s += time.perf_counter() - t_wall
        return not self.done

    def run(self) -> TakeoffResult:
        """Run to the end and return the result."""
        while self.advance():
            pass
        return self.result()

    # --- results ------------------------------------------------------------------------------
    def event_x_m(self, name: str) -> float | None:
        """Runway coordinate of the first event of that name, or None, m."""
        return self.log.x_m(name)

    def summary(self) -> dict[str, Any]:
        """The JSON summary of the run (SI; calibrated airspeeds)."""
        sc = self.sc
        r = lambda v, n=3: None if v is None else round(float(v), n)  # noqa: E731
        lo = self.log.first("liftoff")
        e = self.env
        return {
            "scenario": sc.name,
            "scenario_hash": sc.content_hash(),
            "aircraft": sc.aircraft,
            "outcome": self.outcome,
            "outcome_reason": self.outcome_reason,
            "pilot_mode": "manual" if self.pilot.manual else "automatic",
            "mass_kg": r(sc.mass.gross_kg, 1),
            "cg_mac": r(self.model_cg, 4),
            "over_mtow": sc.mass.gross_kg > self.at.mtow_kg,
            "flaps_deg": self.flaps_deg,
            "thrust_fraction": r(self.thrust_fraction, 4),
            "vsr_mps": r(self.speeds.vsr_mps),
            "v1_mps": r(self.speeds.v1_mps),
            "vr_mps": r(self.speeds.vr_mps),
            "v2_mps": r(self.speeds.v2_mps),
            "v2_true_mps": r(self.v2_true_mps),
            "vmcg_mps": r(self.speeds.vmcg_mps),
            "x_v1_m": r(self.event_x_m("v1")),
            "x_vr_m": r(self.event_x_m("vr")),
            "x_liftoff_m": r(lo.x_m if lo else None),
            "v_liftoff_mps": r(lo.cas_mps if lo else None),
            "x_35ft_m": r(self.event_x_m("35ft")),
            "x_obstacle_m": r(self.x_obs_m),
            "obstacle_clearance_m": r(self.obstacle_clearance_m),
            "e_req_m": r(self.e_req_m),
            "x_energy_m": r(self.x_energy_m),
            "x_energy_tas_m": r(self.x_energy_tas_m),
            "min_speed_after_liftoff_mps": r(self.min_speed_after_liftoff_mps),
            "min_speed_after_35ft_mps": r(self.min_speed_after_35ft_mps),
            "max_lateral_deviation_ground_m": r(self.max_abs_y_ground_m),
            "tail_strike": self.tail_strike,
            "headwind_mps": r(e.headwind_mps),
            "crosswind_mps": r(e.crosswind_mps),
            "isa_dev_c": r(e.isa_dev_c),
            "data_card": None if self.card is None else self.card.as_dict(),
            "events": [x.as_dict() for x in self.events],
            "sim_time_s": r(self.state.t_s - self.t0_s if self.state else 0.0, 4),
            "wall_time_s": round(self.wall_time_s, 4),
            "steps": self.steps,
        }

    @property
    def model_cg(self) -> float:
        """The CG the model flies, fraction of MAC."""
        return self.model.cg_mac()

    def result(self) -> TakeoffResult:
        """Summary and time series as arrays."""
        return TakeoffResult(summary=self.summary(), series=dict(self.series))
