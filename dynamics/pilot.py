"""Pilot automation: flies the takeoff the way a flight manual says.

Phases: hold (brakes on), roll (thrust per procedure, centreline keeping with pedals:
rudder and nosewheel steering), rotate at VR at a set pitch rate to the takeoff attitude,
airborne (pitch for the climb speed, wings level, gear up after positive rate), and a
rejected takeoff (idle, maximum braking, spoilers). The airborne energy control system is
a separate object that can take over the airborne pitch and throttle channels.

Manual mode (`manual`): a trainee flies the ground run. The trainee's lever (`manual_lever`,
a fraction of the takeoff thrust lever) releases the brakes and sets the thrust, rotation
waits for `order_rotate`, a reject for `order_reject`; centreline keeping stays automatic and
after lift-off the automation flies as in automatic mode.

Sign conventions (JSBSim): elevator -1 = nose up; rudder + = nose left; steer + = nose
right; aileron + = roll right. Pedal command u here: + = yaw right.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from enum import StrEnum

from dynamics.energy_control import ClimbProfile, EnergyController
from dynamics.model import State
from dynamics.units import KT_MPS

BRAKE_RELEASE_SETTLE_S = 0.3
"""After a brake release at takeoff thrust the wheels take a moment to roll free, s."""


def takeoff_roll_start_s(event_times_s: Mapping[str, float]) -> float | None:
    """When the roll at takeoff thrust begins, from a run's event times so far, s (None: not
    yet); the monitor judges from then on.

    Takeoff thrust set with the brakes released: for a rolling start the thrust-set moment;
    for a standing start (brakes held at takeoff thrust) the brake release plus
    BRAKE_RELEASE_SETTLE_S.
    """
    if "thrust_set" not in event_times_s:
        return None
    t_ts, t_br = event_times_s["thrust_set"], event_times_s.get("brake_release", 0.0)
    return t_ts if t_ts > t_br else t_br + BRAKE_RELEASE_SETTLE_S


class Phase(StrEnum):
    """Flight phase of the automation."""

    HOLD = "hold"
    ROLL = "roll"
    ROTATE = "rotate"
    AIRBORNE = "airborne"
    REJECT = "reject"
    STOPPED = "stopped"


@dataclass
class Commands:
    """Normalised pilot commands."""

    throttle: list[float]
    elevator: float = 0.0
    aileron: float = 0.0
    rudder: float = 0.0
    steer: float = 0.0
    brake: float = 0.0
    spoiler: float = 0.0
    gear_down: bool = True
    pitch_trim: float = 0.0


@dataclass
class PilotSettings:
    """The pilot's parameters for one run (speeds CAS, m/s)."""

    n_engines: int
    v1_mps: float
    vr_mps: float
    v2_mps: float
    takeoff_throttle: float  # throttle lever of takeoff thrust (derate included)
    advance_time_s: float  # idle to takeoff thrust lever travel time
    static_takeoff: bool  # brakes held until thrust is set, else rolling takeoff
    rotation_rate_dps: float
    takeoff_pitch_deg: float  # initial takeoff attitude target
    tail_strike_pitch_deg: float
    climb_speed_mps: float  # all-engine climb speed (V2 + increment)
    gear_up_delay_s: float
    wheelbase_m: float
    max_steer_deg: float
    takeoff_trim: float = 0.0  # stabilizer setting for the take-off (from the CG)


OEI_PITCH_REDUCTION_DEG = 2.0
"""With an engine out the crew rotates to an attitude this much lower than with all engines."""
PEDAL_STEER_DEG = 7.0
"""Nosewheel angle at full rudder pedal, deg (pedal steering of transport aircraft)."""
TILLER_MPS = 15.0
"""Below this ground speed the pilot steers with the tiller as well, m/s."""
MANUAL_RELEASE_LEVER = 0.1
"""Manual mode: a trainee lever (fraction of takeoff thrust) this high releases the brakes."""
MANUAL_THRUST_SET = 0.9
"""Manual mode: thrust counts as set once the lever rests at a target at least this fraction
of the takeoff thrust lever with the engines spooled."""


def _clip(v: float, lo: float, hi: float) -> float:
    return lo if v < lo else hi if v > hi else v


@dataclass
class Pilot:
    """The takeoff automation: call update() at the control rate with the latest state."""

    s: PilotSettings
    dt_s: float
    phase: Phase = Phase.HOLD
    t_release_s: float | None = None
    failed: set[int] = field(default_factory=set)
    reject_at_s: float | None = None
    lever: float = 0.0
    _yaw_i: float = 0.0
    _crab: float = 0.0
    _pitch_i: float = 0.0
    _theta_cmd_deg: float = 0.0
    _t_liftoff_s: float | None = None
    _t_positive_s: float | None = None
    gear_down: bool = True
    thrust_set: bool = False
    _n2_prev: tuple[float, ...] = ()
    events: list[tuple[str, float]] = field(default_factory=list)
    trim: float | None = None  # present stabilizer command
    _t_now: float = 0.0
    throttle_override: float | None = None  # external: commanded lever
    energy: EnergyController | None = None  # the airborne energy control system
    profile: ClimbProfile | None = None
    energy_every: int = 1
    _energy_k: int = 0
    nan_every_s: float | None = None  # fault injection into the energy law's inputs
    _nan_k: int = 0
    _t_nan: float = -1e9
    manual: bool = False  # a trainee flies the ground run (throttle, rotate, reject)
    manual_lever: float = 0.0  # the trainee's lever, 0..1 of the takeoff thrust lever
    rotate_at_s: float | None = None  # ordered rotation (manual mode), s
    _lifted: bool = False  # manual mode: lift-off seen, the trainee's lever no longer acts

    def _event(self, name: str, t_s: float) -> None:
        self.events.append((name, t_s))

    def fail_engine(self, idx: int) -> None:
        """Engine idx (0-based) has failed: its lever is retarded and, on a reduced-thrust
        (assumed temperature) takeoff, the live engines go to full rated thrust, as crews do."""
        self.failed.add(idx)
        self.s.takeoff_throttle = 1.0
        self._event("toga", self._t_now)

    def order_reject(self, t_s: float) -> bool:
        """Start a rejected takeoff at t_s, s (if still on the ground); True if taken."""
        if self.phase in (Phase.HOLD, Phase.ROLL, Phase.ROTATE) and self.reject_at_s is None:
            self.reject_at_s = t_s
            return True
        return False

    def order_rotate(self, t_s: float) -> bool:
        """Start the rotation at t_s, s (on the roll, no reject ordered); True if taken."""
        if self.phase == Phase.ROLL and self.reject_at_s is None and self.rotate_at_s is None:
            self.rotate_at_s = t_s
            return True
        return False

    # --- channels -----------------------------------------------------------------------------
    def _pedals(self, st: State, airborne: bool) -> tuple[float, float]:
        """Rudder and steering commands keeping the centreline (ground) or zero sideslip (air)."""
        v = max(st.gs_mps, 1.0)
        if airborne:
            # yaw damper + sideslip to zero, integrator trims the engine-out moment
            err = st.beta_rad * 4.0 - st.r_rps * 1.5
            self._yaw_i = _clip(self._yaw_i + st.beta_rad * 4.0 * self.dt_s * 0.8, -1.0, 1.0)
            u = _clip(err + self._yaw_i, -1.0, 1.0)
            return -u, 0.0
        # guidance: a track angle back to the centreline over a look-ahead distance;
        # track (not heading) so that a crosswind crab is allowed
        look_m = max(60.0, 3.0 * v)
        chi_cmd = -math.atan2(st.y_m, look_m)
        chi = math.atan2(st.vy_mps, v) if st.gs_mps > 3.0 else st.psi_err_rad
        # steady crab (heading minus track) learnt slowly: the heading loop may keep it
        self._crab = self._crab + (st.psi_err_rad - chi - self._crab) * min(1.0, self.dt_s / 5.0)
        e_chi = chi_cmd - chi
        e_psi = chi_cmd + self._crab - st.psi_err_rad
        r_cmd = _clip(0.8 * e_chi + 0.8 * e_psi, -0.08, 0.08)
        err = r_cmd - st.r_rps
        q_scale = max(_clip((v / 40.0) ** 2, 0.05, 4.0), 0.3)
        self._yaw_i = _clip(self._yaw_i + 20.0 * err * self.dt_s / q_scale, -1.0, 1.0)
        u = _clip(30.0 * err / q_scale + self._yaw_i, -1.0, 1.0)
        # nosewheel: the pedals steer it up to PEDAL_STEER_DEG; below TILLER_MPS the tiller
        # gives the geometric angle for the commanded yaw rate, up to the gear's limit
        pedal = u * PEDAL_STEER_DEG
        tiller = math.degrees(math.atan(r_cmd * self.s.wheelbase_m / v)) + pedal
        steer_deg = tiller if v < TILLER_MPS else pedal
        steer = _clip(steer_deg / self.s.max_steer_deg, -1.0, 1.0)
        return -u, steer

    def _wings(self, st: State, airborne: bool = False) -> float:
        """Wings level on the ground; in the air a shallow bank (<= 5 deg) holds the runway heading."""
        phi_c = _clip(-1.5 * st.psi_err_rad, -0.087, 0.087) if airborne else 0.0
        return _clip(-2.0 * (st.phi_rad - phi_c) - 0.8 * st.p_rps, -1.0, 1.0)

    def _elevator_for_pitch(self, st: State, theta_cmd_deg: float, q_cmd_dps: float) -> float:
        qbar_ratio = _clip((st.cas_mps / max(self.s.vr_mps, 1.0)) ** 2, 0.3, 3.0)
        e_deg = theta_cmd_deg - math.degrees(st.theta_rad)
        eq = q_cmd_dps - math.degrees(st.q_rps)
        self._pitch_i = _clip(self._pitch_i + 0.25 * e_deg * self.dt_s, -0.8, 0.8)
        pull = (0.25 * e_deg + 0.35 * eq) / qbar_ratio + self._pitch_i
        return _clip(-pull, -1.0, 1.0)

    # --- the step -----------------------------------------------------------------------------
    def update(self, st: State) -> Commands:
        """One control step: phase logic and the channel laws."""
        s = self.s
        t = st.t_s
        self._t_now = t
        n = s.n_engines
        cmd = Commands(throttle=[0.0] * n)
        on_ground = st.wow_main or st.wow_nose

        if (
            self.reject_at_s is not None
            and t >= self.reject_at_s
            and self.phase
            in (
                Phase.HOLD,
                Phase.ROLL,
                Phase.ROTATE,
            )
        ):
            self.phase = Phase.REJECT
            self._event("reject", t)

        if self.manual and not on_ground and self.phase in (Phase.ROTATE, Phase.AIRBORNE):
            self._lifted = True
        manual_ground = self.manual and not self._lifted

        if self.phase == Phase.HOLD:
            cmd.brake = 1.0
            if self.manual:
                if self.manual_lever >= MANUAL_RELEASE_LEVER:
                    self._release(t)  # rolling start: the ROLL block moves the lever
                else:
                    self._manual_throttle(st)
            elif s.static_takeoff:
                self.lever = min(
                    s.takeoff_throttle,
                    self.lever + self.dt_s * s.takeoff_throttle / s.advance_time_s,
                )
                if self.lever >= s.takeoff_throttle and self._spooled(st):
                    self._release(t)
                    self.thrust_set = True
                    self._event("thrust_set", t)
            else:
                self._release(t)

        if self.phase in (Phase.ROLL, Phase.ROTATE, Phase.AIRBORNE):
            if manual_ground:
                self._manual_throttle(st)
            elif self.lever < s.takeoff_throttle:
                self.lever = min(
                    s.takeoff_throttle,
                    self.lever + self.dt_s / s.advance_time_s,
                )
            elif not self.thrust_set and self._spooled(st):
                self.thrust_set = True
                self._event("thrust_set", t)

        if self.phase == Phase.ROLL:
            cmd.rudder, cmd.steer = self._pedals(st, airborne=False)
            cmd.aileron = self._wings(st)
            cmd.elevator = 0.0
            self._pitch_i = 0.0
            if (not self.manual and st.cas_mps >= s.vr_mps) or (
                self.rotate_at_s is not None and t >= self.rotate_at_s
            ):
                self.phase = Phase.ROTATE
                self._theta_cmd_deg = math.degrees(st.theta_rad)
                self._event("rotate", t)

        if self.phase == Phase.ROTATE:
            target = min(s.takeoff_pitch_deg, s.tail_strike_pitch_deg - 1.5)
            if self.failed:  # one engine out: a lower initial attitude, to reach V2 by 35 ft
                target -= OEI_PITCH_REDUCTION_DEG
            self._theta_cmd_deg = min(target, self._theta_cmd_deg + s.rotation_rate_dps * self.dt_s)
            q_cmd = s.rotation_rate_dps if self._theta_cmd_deg < target else 0.0
            cmd.elevator = self._elevator_for_pitch(st, self._theta_cmd_deg, q_cmd)
            cmd.rudder, cmd.steer = self._pedals(st, airborne=False)
            cmd.aileron = self._wings(st)
            if not on_ground:
                if self._t_liftoff_s is None:
                    self._t_liftoff_s = t
                if t - self._t_liftoff_s > 0.5:
                    self.phase = Phase.AIRBORNE
                    self._yaw_i = -cmd.rudder  # bumpless pedal hand-over
            else:
                self._t_liftoff_s = None

        if self.phase == Phase.AIRBORNE:
            oei = bool(self.failed)
            v_target = s.v2_mps if oei else s.climb_speed_mps
            ec = self.energy
            if ec is not None and self.profile is not None:
                if not ec.engaged:
                    ec.engage(math.degrees(st.theta_rad), self.lever)
                ec.lever_top = s.takeoff_throttle
                self._energy_k += 1
                if self._energy_k % self.energy_every == 0:
                    inputs = [st.h_cg_m, st.cas_mps, st.climb_mps, st.nx]
                    if self.nan_every_s and (t - self._t_nan) >= self.nan_every_s:
                        # fault injection: one input a second is not a number, in turn
                        inputs[self._nan_k % 4] = math.nan
                        self._nan_k += 1
                        self._t_nan = t
                    ec.update(
                        self.dt_s * self.energy_every,
                        inputs[0],
                        self.profile.h_final_m,
                        inputs[1],
                        self.profile.v_oei_mps if oei else self.profile.v_climb_mps,
                        inputs[2],
                        inputs[3],
                    )
                theta_c = ec.theta_cmd_deg
                self.throttle_override = ec.lever
            else:
                # pitch for speed: too fast or accelerating -> more pitch; rate-limited, bounded.
                # dV/dt from the specific force: g (n_x - sin(gamma)), free of airspeed noise.
                dv = st.cas_mps - v_target
                gamma = math.asin(_clip(st.climb_mps / max(st.tas_mps, 1.0), -1.0, 1.0))
                vdot = 9.80665 * (st.nx - math.sin(gamma))
                rate = _clip(0.15 * dv + 1.5 * vdot, -2.0, 2.0)
                self._theta_cmd_deg = _clip(self._theta_cmd_deg + rate * self.dt_s, 0.0, 20.0)
                theta_c = self._theta_cmd_deg
            cmd.elevator = self._elevator_for_pitch(st, theta_c, 0.0)
            cmd.rudder, cmd.steer = self._pedals(st, airborne=True)
            cmd.aileron = self._wings(st, airborne=True)
            if st.climb_mps > 1.0 and st.h_cg_m > 3.0:
                if self._t_positive_s is None:
                    self._t_positive_s = t
                    self._event("positive_rate", t)
                if self.gear_down and t - self._t_positive_s >= s.gear_up_delay_s:
                    self.gear_down = False
                    self._event("gear_up", t)

        if self.phase == Phase.REJECT:
            self.lever = 0.0
            cmd.brake = 1.0
            cmd.spoiler = 1.0
            cmd.rudder, cmd.steer = self._pedals(st, airborne=False)
            cmd.aileron = self._wings(st)
            cmd.elevator = 0.3
            if st.gs_mps < 0.3:
                self.phase = Phase.STOPPED
                self._event("stopped", t)

        if self.phase == Phase.STOPPED:
            self.lever = 0.0
            cmd.brake = 1.0

        # stabilizer: the take-off setting; in the air an auto-trim offloads the elevator
        if self.trim is None:
            self.trim = s.takeoff_trim
        if self.phase == Phase.AIRBORNE:
            self.trim = _clip(self.trim + 0.3 * cmd.elevator * self.dt_s, -1.0, 1.0)
        cmd.pitch_trim = self.trim
        lever = self.lever if self.throttle_override is None else self.throttle_override
        cmd.throttle = [0.0 if i in self.failed else lever for i in range(n)]
        cmd.gear_down = self.gear_down
        return cmd

    def _manual_throttle(self, st: State) -> None:
        """Manual mode: slew the lever to the trainee's target at the procedure's advance rate
        (both ways); thrust is set once it rests at >= MANUAL_THRUST_SET of takeoff, spooled."""
        s = self.s
        target = _clip(self.manual_lever, 0.0, 1.0) * s.takeoff_throttle
        step = self.dt_s / s.advance_time_s
        if self.lever < target:
            self.lever = min(target, self.lever + step)
        elif self.lever > target:
            self.lever = max(target, self.lever - step)
        if not self.thrust_set:
            spooled = self._spooled(st)  # every step: the N2 rate from consecutive samples
            if (
                self.lever == target
                and target >= MANUAL_THRUST_SET * s.takeoff_throttle
                and spooled
            ):
                self.thrust_set = True
                self._event("thrust_set", st.t_s)

    def _release(self, t: float) -> None:
        self.phase = Phase.ROLL
        self.t_release_s = t
        self._event("brake_release", t)

    def _spooled(self, st: State) -> bool:
        live = [v for i, v in enumerate(st.n2_pct) if i not in self.failed]
        prev = self._n2_prev
        self._n2_prev = st.n2_pct
        if not prev or not live:
            return False
        rate = max(abs(a - b) for a, b in zip(st.n2_pct, prev, strict=False)) / self.dt_s
        return rate < 0.3  # %/s: N2 settled


def climb_speed_mps(v2_mps: float, increment_kt: float) -> float:
    """All-engine initial climb speed, CAS m/s: V2 plus an increment in knots."""
    return v2_mps + increment_kt * KT_MPS
