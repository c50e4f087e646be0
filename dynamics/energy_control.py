"""The energy control system of the airborne segment (after Lambregts' TECS).

The paper flies the airborne segment with an energy control system tuned by its Kh and Kv;
its own law is not in public sources, so this is the law built here, and why:

- Commands from the errors: flight path gamma_c = Kh dh / V (rad), acceleration
  (dV/dt / g)_c = Kv dV / g: Kh, Kv weight the height and the speed errors as the paper's do.
- Measured: gamma = asin(climb / V); dV/dt / g = n_x - sin(gamma) from the accelerometer.
  Their sum gamma + (dV/dt)/g is the specific total-energy rate, which is n_x itself.
- Throttle channel (total energy): the energy-rate error e_T = (gamma_c + a_c) - n_x drives
  the lever through a PI with anti-windup (the integrator stops while the lever is
  saturated in the error's direction). Comfortable: the lever's top is the take-off thrust
  set (reduced); energetic: full thrust, and the throttle gains x 1.3 ("forces the throttle").
- Trajectory channel (energy distribution): e_D = (gamma_c - a_c) - (gamma - dV/dt / g) drives
  a pitch-attitude command through a PI; an inner pitch-attitude loop on the elevator (the
  pilot's) flies it. When the throttle is saturated high, as at take-off thrust, speed is
  protected over height: the pitch channel then answers the speed error alone
  (e_D -> -2 (a_c - dV/dt / g)), and the height comes with whatever energy is left.
- Thrust reduction height: as airlines fly, take-off thrust is held (the lever's bottom is
  raised to its top) until the aircraft is within `thrust_reduction_band_m` of the altitude
  setpoint; the climb over the obstacle is flown at take-off thrust, speed on pitch, and
  the throttle channel takes over for the level-off. The band grows with the climb rate
  (capture_lead_s seconds of climb), so that the pitch can come down in time, but thrust is
  never reduced below the obstacle top (the thrust-reduction height of the procedure).
- Limits: lever [idle, top]; pitch [pitch_min, pitch_max]; pitch-command rate; angle of
  attack: pitch <= gamma + (alpha at CLmax - alpha_margin). Bumpless engagement: the
  integrators start from the present pitch and lever. A non-finite input sample holds the
  last commands and freezes the integrators.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

from dynamics.units import G0_MPS2


@dataclass(frozen=True)
class EnergyGains:
    """Gains and limits of the law (SI; angles in degrees where named so)."""

    kh: float = 0.08  # 1/s: gamma_c = kh dh / V
    kv: float = 0.12  # 1/s: (dV/dt)_c = kv dV
    k_tp: float = 1.5  # lever per unit energy-rate error
    k_ti: float = 0.4  # lever per unit error and second
    k_ep_deg: float = 40.0  # pitch deg per unit distribution error
    k_ei_deg: float = 8.0  # pitch deg per unit error and second
    gamma_max_deg: float = 15.0
    accel_max_g: float = 0.08
    pitch_min_deg: float = -2.0
    pitch_max_deg: float = 20.0
    pitch_rate_dps: float = 3.0
    alpha_margin_deg: float = 3.0
    thrust_reduction_band_m: float = 30.0
    capture_lead_s: float = 7.0

    def scaled(self, throttle_factor: float) -> EnergyGains:
        """The same law with the throttle-channel gains multiplied."""
        from dataclasses import replace

        return replace(self, k_tp=self.k_tp * throttle_factor, k_ti=self.k_ti * throttle_factor)


@dataclass
class EnergyController:
    """The law's state; update() at the control rate returns (pitch command deg, lever)."""

    gains: EnergyGains
    lever_top: float
    lever_idle: float = 0.0
    alpha_max_deg: float = 14.0
    thrust_hold_floor_m: float = (
        0.0  # take-off thrust is held at least to this height (obstacle top)
    )
    engaged: bool = False
    theta_cmd_deg: float = 0.0
    lever: float = 0.0
    _i_t: float = 0.0
    _i_d_deg: float = 0.0
    _theta0_deg: float = 0.0
    _lever0: float = 0.0
    saturated: bool = False

    def engage(self, theta_deg: float, lever: float) -> None:
        """Bumpless engagement: start from the present pitch and lever."""
        self.engaged = True
        self._theta0_deg = theta_deg
        self.theta_cmd_deg = theta_deg
        self._lever0 = lever
        self.lever = lever
        self._i_t = 0.0
        self._i_d_deg = 0.0

    def update(
        self,
        dt_s: float,
        h_m: float,
        h_cmd_m: float,
        v_mps: float,
        v_cmd_mps: float,
        climb_mps: float,
        nx: float,
    ) -> tuple[float, float]:
        """One step of the law; speeds as the same kind (CAS or TAS) for command and measure."""
        g = self.gains
        vals = (dt_s, h_m, h_cmd_m, v_mps, v_cmd_mps, climb_mps, nx)
        if not all(math.isfinite(x) for x in vals) or v_mps < 1.0:
            return self.theta_cmd_deg, self.lever  # hold: a bad sample changes nothing
        gamma = math.asin(max(-1.0, min(1.0, climb_mps / v_mps)))
        vdot_g = nx - math.sin(gamma)
        gmax = math.radians(g.gamma_max_deg)
        gamma_c = max(-gmax, min(gmax, g.kh * (h_cmd_m - h_m) / v_mps))
        a_c = max(-g.accel_max_g, min(g.accel_max_g, g.kv * (v_cmd_mps - v_mps) / G0_MPS2))
        e_t = (gamma_c + a_c) - nx
        # throttle channel, PI with anti-windup; take-off thrust held below the reduction height
        # the capture starts early enough for the pitch to come down at its rate limit
        band = max(g.thrust_reduction_band_m, g.capture_lead_s * max(climb_mps, 0.0))
        hold = h_m < max(h_cmd_m - band, self.thrust_hold_floor_m)
        bottom = self.lever_top if hold else self.lever_idle
        if hold:
            self._i_t = self.lever_top - self._lever0  # the level-off starts from take-off thrust
        raw = self._lever0 + g.k_tp * e_t + self._i_t
        lever = max(bottom, min(self.lever_top, raw))
        sat_hi = (raw >= self.lever_top and e_t > 0.0) or hold
        sat_lo = raw <= bottom and e_t < 0.0
        if not (sat_hi or sat_lo):
            self._i_t += g.k_ti * e_t * dt_s
        self.saturated = sat_hi
        # trajectory channel: distribution, or speed alone when thrust is saturated high
        e_d = -2.0 * (a_c - vdot_g) if sat_hi else (gamma_c - a_c) - (gamma - vdot_g)
        theta_raw = self._theta0_deg + g.k_ep_deg * e_d + self._i_d_deg
        theta_hi = min(
            g.pitch_max_deg, math.degrees(gamma) + self.alpha_max_deg - g.alpha_margin_deg
        )
        theta_lim = max(g.pitch_min_deg, min(theta_hi, theta_raw))
        if (
            theta_lim == theta_raw
            or (theta_raw > theta_hi and e_d < 0)
            or (theta_raw < g.pitch_min_deg and e_d > 0)
        ):
            self._i_d_deg += g.k_ei_deg * e_d * dt_s
        step = g.pitch_rate_dps * dt_s
        self.theta_cmd_deg = max(
            self.theta_cmd_deg - step, min(self.theta_cmd_deg + step, theta_lim)
        )
        self.lever = lever
        return self.theta_cmd_deg, self.lever


@dataclass(frozen=True)
class ClimbProfile:
    """The airborne setpoints: one altitude transition over the obstacle and the speed schedule."""

    h_final_m: float  # altitude setpoint after lift-off (obstacle height + margin)
    v_climb_mps: float  # all engines: V2 + increment (CAS)
    v_oei_mps: float  # an engine out: V2 (CAS)


def _crossings(e: list[float], band: float) -> int:
    """Overshoots of an error sequence: sign changes counted with a dead band (hysteresis)."""
    n, side = 0, 0
    for x in e:
        s = 1 if x > band else -1 if x < -band else 0
        if s != 0 and side != 0 and s != side:
            n += 1
        if s != 0:
            side = s
    return n


def transient_metrics(
    t_s: list[float] | Any,
    h_m: Any,
    cas_mps: Any,
    lever: Any,
    theta_deg: Any,
    airborne: Any,
    h_final_m: float,
    v_cmd_mps: float,
    band_frac: float = 0.05,
) -> dict[str, float | int | None]:
    """Figures of merit of the airborne transients (Fig. 4): overshoots, settling, activity.

    Altitude: the setpoint change is h_final from the runway; overshoot = max(h) - h_final
    (m and % of the change), overshoots = the times h crosses h_final after first reaching
    it (2 % dead band), settling = time from lift-off until h stays within band_frac of the
    change. Speed: overshoot above the commanded speed after first reaching it, and its
    crossings (0.5 m/s dead band).
    Activity: mean |d lever/dt| (1/s) and |d theta/dt| (deg/s) in the air.
    """
    import numpy as np

    t = np.asarray(t_s, dtype=float)
    air = np.asarray(airborne, dtype=bool)
    if air.sum() < 3:
        return {"altitude_overshoot_m": None}
    ta, ha, va = t[air], np.asarray(h_m)[air], np.asarray(cas_mps)[air]
    la, tha = np.asarray(lever)[air], np.asarray(theta_deg)[air]
    out: dict[str, float | int | None] = {}
    reached = np.nonzero(ha >= h_final_m)[0]
    out["altitude_overshoot_m"] = float(max(0.0, ha.max() - h_final_m))
    out["altitude_overshoot_pct"] = float(
        100.0 * max(0.0, ha.max() - h_final_m) / max(h_final_m, 1.0)
    )
    out["altitude_overshoots"] = (
        _crossings(list(ha[reached[0] :] - h_final_m), 0.02 * h_final_m) if len(reached) else 0
    )
    band = band_frac * h_final_m
    outside = np.nonzero(np.abs(ha - h_final_m) > band)[0]
    if len(reached) == 0:
        out["settling_time_s"] = None
    elif len(outside) == 0 or outside[-1] + 1 >= len(ta):
        out["settling_time_s"] = None if len(outside) else 0.0
    else:
        out["settling_time_s"] = float(ta[outside[-1] + 1] - ta[0])
    vr = np.nonzero(va >= v_cmd_mps)[0]
    out["speed_overshoot_mps"] = float(max(0.0, va[vr[0] :].max() - v_cmd_mps)) if len(vr) else 0.0
    out["speed_overshoots"] = _crossings(list(va[vr[0] :] - v_cmd_mps), 0.5) if len(vr) else 0
    dt = np.diff(ta)
    span = float(ta[-1] - ta[0]) or 1.0
    out["throttle_activity_per_s"] = float(np.sum(np.abs(np.diff(la))) / span)
    out["pitch_activity_dps"] = float(np.sum(np.abs(np.diff(tha))) / span)
    out["airborne_time_s"] = float(np.sum(dt))
    return out
