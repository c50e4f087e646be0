"""The monitor fed only through what the aircraft measures: air data, satellite fixes and the
inertial unit fused into X, the ground speed, the true airspeed, the wind, the height and n_x
(`prediction.navigation.mode = "measured"`; in `ideal` mode nothing here runs).

Per recorded sample the run hands the sensors their truth, and the estimator sees only what
they give:

1. Air data (`sensors.pitot_static`): true and calibrated airspeed from the impact pressure,
   the static pressure and the temperature (the air at the aircraft: the field's, by the
   hydrostatic law for its height), with the grade's constant errors, noise and pitot lag;
   the angle-of-attack and sideslip vanes.
2. Satellite fixes (`sensors.satellite`): position and velocity relative to the runway
   threshold, at their rate, with noise and latency, and a dropout if set. Before the roll the
   aircraft stands `prediction.standing_s` lined up: the fixes of that time average its start
   position.
3. Three filter channels (`sensors.kalman_channel`), along, across and up, each position,
   velocity and accelerometer bias, driven by the inertial unit's accelerations in runway
   axes (the motion's, plus the unit's errors through its gyros' attitude) and corrected by
   the fixes at their time of validity; on the wheels, until the rotation, the height is held
   to the height at rest and the climb rate to zero (the gear's squat switch and the unit's
   pitch say when).
4. The wind (`sensors.air_wind`): the air velocity in runway axes (the airspeed along the vanes'
   angles, turned by the gyros' attitude) against the filtered ground velocity; the mean wind
   and the air data's scale error fitted online, no a-priori wind.
5. n_x along the air velocity: the unit's specific force in runway axes along the estimated
   air velocity (the ground velocity less the wind), the same direction the monitor projects on.

Slices of any length give the same numbers as a whole recording at once, to rounding.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, fields

import numpy as np
from numpy.typing import NDArray

import sensors.quaternion as quat
from dynamics.air_data import TRACK_MIN_MPS
from dynamics.environment import Environment
from dynamics.inertial import Measured, as_measured, attitude_quaternions
from dynamics.scenario import Scenario
from dynamics.units import G0_MPS2
from sensors import grade, specific_force_runway
from sensors.air_wind import VALID_ABOVE_MPS, AirWind
from sensors.kalman_channel import POSITION, VELOCITY, Channel, Epoch
from sensors.pitot_static import AIR_DATA_GRADES, R_AIR_JKGK, PitotStatic
from sensors.satellite import Fix, Receiver, SatelliteFigures

Arr = NDArray[np.float64]

NAV_INPUTS = (
    "t_s",
    "x_m",
    "y_m",
    "h_cg_m",
    "gs_mps",
    "vy_mps",
    "climb_mps",
    "tas_mps",
    "alpha_deg",
    "beta_deg",
    "wow_main",
    "phi_deg",
    "theta_deg",
    "psi_err_deg",
    "f_along_g",
    "f_across_g",
    "f_up_g",
)
"""The recorded truth the sensors are fed."""
ESTIMATED_FOR = {
    "x_m": "x_est_m",
    "h_cg_m": "h_est_m",
    "tas_mps": "tas_est_mps",
    "gs_mps": "gs_est_mps",
    "vy_mps": "vy_est_mps",
    "climb_mps": "climb_est_mps",
    "wind_along_mps": "wind_along_est_mps",
    "wind_across_mps": "wind_across_est_mps",
    "mean_wind_along_mps": "mean_wind_along_est_mps",
    "mean_wind_across_mps": "mean_wind_across_est_mps",
}
"""The monitor's inputs and the estimated columns that stand in for them in measured mode."""
MODEL_ACCEL_PSD = 0.005**2
"""What the filter allows beside the accelerometer's own noise for what its model leaves out
(the attitude's errors turning the unit's errors into runway axes, their changes with
temperature), (m/s^2)^2/Hz."""
GROUND_HEIGHT_SIGMA_M = 0.1
"""On the wheels the CG's height is its height at rest within this (the struts extend as the
wings lift), m."""
GROUND_CLIMB_SIGMA_MPS = 0.05
"""On the wheels the climb rate is zero within this, m/s."""
START_SPEED_SIGMA_MPS = 0.02
"""At rest before the roll the speed is known zero within this, m/s."""
VERTICAL_BIAS_SIGMA_MPS2 = 0.05
"""The vertical channel's bias at the start (the unit's zero and local gravity against the
standard one; about 5 mg), m/s^2."""
ROTATING_RAD = math.radians(0.5)
"""Pitch above its value at rest beyond which the aircraft is rotating: the CG's height is no
longer the height at rest, rad."""
COAST_PERIODS = 1.5
"""Fix periods without a fix after which the position is said to be coasting."""
HYDROSTATIC_LAPSE_K_PER_M = 0.0065
"""The ISA's temperature lapse, used for the air at the aircraft's height above the field, K/m."""


@dataclass(frozen=True)
class Estimated:
    """A slice of the estimator's outputs (SI, runway axes), column by column."""

    x_est_m: Arr
    h_est_m: Arr
    tas_est_mps: Arr
    cas_est_mps: Arr
    gs_est_mps: Arr
    vy_est_mps: Arr
    climb_est_mps: Arr
    wind_along_est_mps: Arr
    wind_across_est_mps: Arr
    mean_wind_along_est_mps: Arr
    mean_wind_across_est_mps: Arr
    nx_est: Arr
    x_sigma_m: Arr
    airspeed_scale: Arr
    nav_coasting: Arr

    def columns(self) -> dict[str, Arr]:
        """The estimates as series columns, by field name."""
        return {f.name: getattr(self, f.name) for f in fields(self)}

    @staticmethod
    def concat(parts: list[Estimated]) -> Estimated:
        """Slices joined in order."""
        names = [f.name for f in fields(Estimated)]
        if not parts:
            return Estimated(*(np.zeros(0) for _ in names))
        return Estimated(*(np.concatenate([getattr(p, k) for p in parts]) for k in names))


ESTIMATED_COLUMNS: tuple[str, ...] = tuple(f.name for f in fields(Estimated))
"""The columns a measured-mode run's series carries beside the truth."""


def _accel_psd(sensor: str) -> tuple[float, float, float]:
    """The inertial unit's acceleration noise PSD ((m/s^2)^2/Hz), bias random walk PSD
    ((m/s^2)^2/s) and starting bias sigma (m/s^2), from its grade's figures."""
    a = grade(sensor).accel
    noise = a.noise_mg_rthz * 1e-3 * G0_MPS2
    instability = a.bias_instability_mg * 1e-3 * G0_MPS2
    start = max(1e-3, 3.0 * instability)
    return noise * noise + MODEL_ACCEL_PSD, instability**2 / 100.0 + 1e-8, start


class Navigation:
    """The scenario's air data, satellite receiver and filter on one run, slice by slice."""

    def __init__(self, sc: Scenario) -> None:
        nav = sc.prediction.navigation
        self.on = nav.measured
        self.dt_s = sc.sim.record_interval_s
        seed = sc.sim.seed
        self.figures = AIR_DATA_GRADES[nav.air_data]
        self.air = PitotStatic(self.figures, seed, self.dt_s)
        self.sat_figures = SatelliteFigures(
            noise_m=nav.satellite_noise_m,
            velocity_noise_mps=nav.satellite_velocity_noise_mps,
            rate_hz=nav.satellite_rate_hz,
            latency_s=nav.satellite_latency_s,
            dropout_start_s=nav.dropout_start_s,
            dropout_s=nav.dropout_s,
        )
        self.receiver = Receiver(self.sat_figures, seed, self.dt_s)
        env = Environment.from_scenario(sc)
        self.wind = AirWind(
            self.dt_s,
            self.figures.lag_s,
            2.0 * self.figures.speed_scale_sigma,
            self.figures.zero_pa / math.sqrt(3.0) / env.rho_kgm3,
        )
        self.p_field_pa, self.t_field_k = env.p_pa, env.t_k
        self.q_accel, self.q_bias, self.bias0 = _accel_psd(sc.prediction.sensor)
        self.standing_fixes = int(sc.prediction.standing_s * nav.satellite_rate_hz)
        self.channels: tuple[Channel, Channel] | None = None
        self.h_rest_m = 0.0
        self.pitch_rest_rad = 0.0  # the attitude at rest, lined up (the unit's)
        self.n = 0
        self.last_fix_index = 0  # the sample the last delivered fix arrived at (the start)
        self._arrivals: list[int] = []  # delivered fixes still to arrive
        self._last_vel: Arr | None = None  # the last sample's true velocity and time
        self._last_t: float | None = None

    def _start(self, cols: Mapping[str, Arr]) -> None:
        x0 = np.array([cols["x_m"][0], cols["y_m"][0], cols["h_cg_m"][0]], dtype=float)
        n = self.standing_fixes
        x0 = x0 + self.receiver.standing_fix_noise_m(n)
        sig = self.receiver.sigma
        var = [max(float(s) ** 2 / max(n, 1), 1e-6) for s in sig[:3]]
        self.h_rest_m = float(cols["h_cg_m"][0])  # the CG at rest on its gear, known
        v0 = START_SPEED_SIGMA_MPS**2
        b0 = self.bias0**2
        # along and across share the satellite's noise and epochs: one covariance, two states
        self.channels = (
            Channel(
                ((x0[0], 0.0, 0.0), (x0[1], 0.0, 0.0)), (var[0], v0, b0), self.q_accel, self.q_bias
            ),
            Channel(
                ((self.h_rest_m, 0.0, 0.0),),
                (GROUND_HEIGHT_SIGMA_M**2, v0, VERTICAL_BIAS_SIGMA_MPS2**2),
                self.q_accel,
                self.q_bias,
            ),
        )

    def _epochs(
        self, fixes: list[Fix], wow: Arr, pitch_rad: Arr, i0: int
    ) -> tuple[list[Epoch], list[Epoch]]:
        """The horizontal and the vertical channel's epochs of a slice's fixes."""
        sig = self.receiver.sigma
        var = [max(float(s) ** 2, 1e-6) for s in sig]
        ground: tuple[tuple[int, tuple[float, ...], float], ...] = (
            (POSITION, (self.h_rest_m,), GROUND_HEIGHT_SIGMA_M**2),
            (VELOCITY, (0.0,), GROUND_CLIMB_SIGMA_MPS**2),
        )
        horizontal: list[Epoch] = []
        vertical: list[Epoch] = []
        for f in fixes:
            j = f.valid_index - i0
            # all wheels on the runway: on the main gear's and not rotating about it (rotation
            # lifts the CG, ahead of the mains, by tenths of a metre)
            on_wheels = wow[j] > 0.5 and abs(pitch_rad[j] - self.pitch_rest_rad) < ROTATING_RAD
            h: tuple[tuple[int, tuple[float, ...], float], ...] = ()
            v: tuple[tuple[int, tuple[float, ...], float], ...] = ground if on_wheels else ()
            if f.position_m is not None and f.velocity_mps is not None:
                pos, vel = f.position_m, f.velocity_mps
                h = ((POSITION, pos[:2], var[0]), (VELOCITY, vel[:2], var[3]))
                if not on_wheels:  # on them the runway says the height better than the fix
                    v = ((POSITION, pos[2:], var[2]), (VELOCITY, vel[2:], var[5]))
            horizontal.append(Epoch(f.valid_index, f.arrival_index, h))
            vertical.append(Epoch(f.valid_index, f.arrival_index, v))
        return horizontal, vertical

    def _coasting(self, fixes: list[Fix], i0: int, n: int) -> Arr:
        """1 where COAST_PERIODS fix periods and the latency have passed since the last
        delivered fix arrived."""
        self._arrivals.extend(f.arrival_index for f in fixes if f.position_m is not None)
        idx = i0 + np.arange(n)
        arr = np.array([self.last_fix_index, *self._arrivals])  # arrivals come in order
        last = arr[np.searchsorted(arr, idx, side="right") - 1]
        self.last_fix_index = int(last[-1])
        self._arrivals = [a for a in self._arrivals if a > i0 + n - 1]
        limit = COAST_PERIODS / self.sat_figures.rate_hz + self.sat_figures.latency_s
        return ((idx - last) * self.dt_s > limit + 1e-9).astype(float)

    def _accelerations(
        self, t: Arr, vel: Arr, cols: Mapping[str, Arr], meas: Measured
    ) -> tuple[Arr, Arr, Arr]:
        """What the unit's accelerometers give the filter over each interval, runway axes, m/s^2:
        the motion's acceleration (the true velocity's increment over the interval, as a
        strapdown unit's velocity increment) plus the unit's error (its measured specific force
        in runway axes less the recorded one, through its own attitude).

        Not the recorded specific force itself: JSBSim's total forces, while the brakes hold
        the aircraft against thrust, leave out the friction it resolves as a constraint
        (0.17 to 0.46 g along on the energetic starts), which no accelerometer would read;
        on the roll the two agree (a median difference of 0, a mean of 0.2 mg)."""
        prev = vel[0] if self._last_vel is None else self._last_vel
        t_prev = t[0] if self._last_t is None else self._last_t
        dv = np.diff(vel, axis=0, prepend=prev[None, :])
        dt = np.diff(t, prepend=t_prev)
        a = dv / np.where(dt > 0.0, dt, 1.0)[:, None]
        self._last_vel, self._last_t = vel[-1].copy(), float(t[-1])
        g = G0_MPS2
        err = (
            meas.f_along_g - np.asarray(cols["f_along_g"], dtype=float),
            meas.f_across_g - np.asarray(cols["f_across_g"], dtype=float),
            meas.f_up_g - np.asarray(cols["f_up_g"], dtype=float),
        )
        return a[:, 0] + g * err[0], a[:, 1] + g * err[1], a[:, 2] + g * err[2]

    def estimate(self, cols: Mapping[str, Arr], meas: Measured) -> Estimated:
        """The estimator's outputs over the next slice of recorded samples (NAV_INPUTS) and the
        inertial unit's measurements of the same samples."""
        n = len(cols["t_s"])
        if n == 0:
            return Estimated.concat([])
        if self.channels is None:
            self._start(cols)
        assert self.channels is not None
        i0 = self.n
        t = np.asarray(cols["t_s"], dtype=float)
        truth_pos = np.stack([cols["x_m"], cols["y_m"], cols["h_cg_m"]], axis=-1)
        truth_vel = np.stack([cols["gs_mps"], cols["vy_mps"], cols["climb_mps"]], axis=-1)
        fixes = self.receiver.fixes(t, i0, truth_pos, truth_vel)
        q = meas.attitude if meas.attitude is not None else attitude_quaternions(cols)
        pitch = quat.to_euler(q)[1]
        if i0 == 0:
            self.pitch_rest_rad = float(pitch[0])
        epochs = self._epochs(fixes, np.asarray(cols["wow_main"]), pitch, i0)
        accel = self._accelerations(t, truth_vel, cols, meas)
        ha, va = self.channels
        pos_h, vel_h, _, x_sig = ha.run(t, np.stack(accel[:2], axis=-1), epochs[0])
        pos_v, vel_v, _, _ = va.run(t, accel[2], epochs[1])
        x, gs, vy = pos_h[:, 0], vel_h[:, 0], vel_h[:, 1]
        h, climb = pos_v[:, 0], vel_v[:, 0]
        # the air at the aircraft and the air data it gives
        h_rel = np.asarray(cols["h_cg_m"], dtype=float)
        t_k = self.t_field_k - HYDROSTATIC_LAPSE_K_PER_M * h_rel
        p_pa = self.p_field_pa * np.exp(-G0_MPS2 * h_rel / (R_AIR_JKGK * self.t_field_k))
        d = math.pi / 180.0
        ad = self.air.measure(
            np.asarray(cols["tas_mps"], dtype=float),
            np.asarray(cols["alpha_deg"], dtype=float) * d,
            np.asarray(cols["beta_deg"], dtype=float) * d,
            p_pa,
            t_k,
        )
        # the air velocity in body axes from the pitot's axial speed u and the vanes' angles
        # (u, u tan(beta) / cos(alpha), u tan(alpha)); used where u is valid (AirWind)
        u = ad.tas_mps
        side = np.tan(ad.beta_rad) / np.maximum(np.cos(ad.alpha_rad), 1e-3)
        air_body = u[:, None] * np.stack([np.ones_like(u), side, np.tan(ad.alpha_rad)], axis=-1)
        air_rw = specific_force_runway(air_body, q)
        # the whole airspeed where the pitot's axial speed makes the vanes' angles worth
        # reading; below it the axial speed itself (side-on to a crosswind at a crawl,
        # tan(beta) / cos(alpha) carries nothing but the vanes' errors)
        tas = np.where(u >= VALID_ABOVE_MPS, np.linalg.norm(air_body, axis=-1), u)
        coasting = self._coasting(fixes, i0, n)
        w = self.wind.update(gs, vy, air_rw[:, 0], air_rw[:, 1], u)
        # n_x along the estimated air velocity (the monitor's own direction)
        air = np.stack([gs - w.wind_along_mps, vy - w.wind_across_mps, climb], axis=-1)
        speed = np.linalg.norm(air, axis=-1)
        f = np.stack([meas.f_along_g, meas.f_across_g, meas.f_up_g], axis=-1)
        along = np.sum(f * air, axis=-1) / np.maximum(speed, 1e-9)
        nx = np.where(speed > TRACK_MIN_MPS, along, meas.f_along_g)
        self.n += n
        return Estimated(
            x_est_m=x,
            h_est_m=h,
            tas_est_mps=tas * w.ratio,
            cas_est_mps=ad.cas_mps,
            gs_est_mps=gs,
            vy_est_mps=vy,
            climb_est_mps=climb,
            wind_along_est_mps=w.wind_along_mps,
            wind_across_est_mps=w.wind_across_mps,
            mean_wind_along_est_mps=w.mean_along_mps,
            mean_wind_across_est_mps=w.mean_across_mps,
            nx_est=nx,
            x_sigma_m=x_sig,
            airspeed_scale=w.scale,
            nav_coasting=coasting,
        )


def estimate_series(sc: Scenario, series: Mapping[str, Arr], meas: Measured) -> Estimated:
    """The scenario's estimator over a whole recorded run at once."""
    return Navigation(sc).estimate(series, meas)


def monitor_inputs(series: Mapping[str, Arr]) -> tuple[dict[str, Arr], Arr]:
    """A run's series as the monitor reads it, and the n_x it reads: the inertial unit's
    specific force where the series carries it (`as_measured`), and in measured mode (the
    series carries the estimator's columns) the estimates in place of the truth."""
    out = as_measured(series)
    if "x_est_m" not in series:
        return out, np.asarray(series["nx_measured"], dtype=float)
    for truth, est in ESTIMATED_FOR.items():
        out[truth] = series[est]
    return out, np.asarray(series["nx_est"], dtype=float)
