"""The inertial unit on board: the scenario's grade of accelerometers and gyros (`sensors/`),
fed the recorded truth, giving the monitor its measured n_x and specific force in runway axes.

What a run gives the unit, per recorded sample: the specific force at the CG in body axes
(`f_x_g`, `f_y_g`, `f_z_g`), the body's rotation since the last sample (the exact rotation
between the recorded attitudes, taken as a constant rate over the interval: the integrating
output of a gyro), and the unit's temperature. The runway's frame is taken as not turning (the
physics records attitudes relative to it; the Earth's rate is neither fed nor removed).

1. Power-up, before the first sample: the aircraft stands `standing_s` at its first recorded
   attitude (known to the crew: the aircraft on its gear, lined up). The calibrated unit reads
   gravity's reaction there; the mean less the perfect reading is the zero correction
   (`power_up_compensation`), and the mean specific force levels the attitude.
2. Each slice of samples: the calibrated unit's outputs (the zero correction off), the gyros
   through the in-flight drift compensation (`drift_compensation`), the attitude integrated
   from them, the specific force rotated into runway axes by it; n_x is the measured specific
   force along the air velocity's direction in the body (the angles of attack and sideslip as
   recorded, the same definition as `State.nx`), taken as the model's n_x plus the unit's
   error along that direction.

Slices of any length give the same numbers as the whole recording at once (every stage keeps
its state between slices): the live session and the batch assessment agree. The `ideal` grade
passes the recorded truth through, bit for bit.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass
from functools import lru_cache
from typing import Any

import numpy as np
from numpy.typing import NDArray

import sensors.quaternion as quat
from dynamics.model import State
from dynamics.recording import DEG_PER_RAD
from dynamics.scenario import Scenario
from dynamics.units import FT_M, G0_MPS2
from sensors import (
    AttitudeIntegrator,
    CalibratedUnit,
    CalibrationTable,
    DriftCompensator,
    PowerUpEstimator,
    PowerUpZeros,
    StrapdownUnit,
    UnitErrors,
    draw_unit_errors,
    drift_settings,
    grade,
    gravity_body,
    levelled_quaternion,
    run_calibration,
    specific_force_runway,
)
from sensors.calibrated_unit import inverse_columns
from sensors.interpolation import Method

Arr = NDArray[np.float64]

TRUTH_COLUMNS = ("nx", "f_along_g", "f_across_g", "f_up_g")
"""The recorded truth the unit's measurements stand in for, in `Measured`'s order."""
MEASURED_COLUMNS = ("nx_measured", "f_along_measured_g", "f_across_measured_g", "f_up_measured_g")
"""The measured columns a run's series carries, in `Measured`'s order."""
UNIT_INPUTS = (
    "t_s",
    "phi_deg",
    "theta_deg",
    "psi_err_deg",
    "f_x_g",
    "f_y_g",
    "f_z_g",
    "alpha_deg",
    "beta_deg",
    "tas_mps",
    *TRUTH_COLUMNS,
)
"""The recorded columns the unit reads (the truth ones for the ideal grade)."""
SLOW_AIR_MPS = 0.5 * FT_M
"""Below this true airspeed the air velocity has no direction: n_x is the body-forward
specific force, as in `dynamics.model` (its 0.5 ft/s), m/s."""
POWER_UP_UNIT = 1
"""The unit's power-up number on a run (0 is the factory calibration)."""


@dataclass(frozen=True)
class Measured:
    """The unit's measurements of a slice: n_x along the air velocity and the specific force in
    runway axes (along, across, up), g."""

    nx: Arr
    f_along_g: Arr
    f_across_g: Arr
    f_up_g: Arr
    attitude: Arr | None = None  # the gyros' attitude, body to runway (N x 4); None: the truth

    def columns(self) -> dict[str, Arr]:
        """The measurements as series columns (MEASURED_COLUMNS)."""
        vals = (self.nx, self.f_along_g, self.f_across_g, self.f_up_g)
        return dict(zip(MEASURED_COLUMNS, vals, strict=True))

    @staticmethod
    def concat(parts: list[Measured]) -> Measured:
        """Slices joined in order."""
        if not parts:
            e = np.zeros(0)
            return Measured(e, e, e, e)
        nx, fa, fc, fu = (np.concatenate([getattr(p, k) for p in parts]) for k in TRUTH_COLUMNS)
        q = [p.attitude for p in parts if p.attitude is not None]
        return Measured(nx, fa, fc, fu, np.concatenate(q) if len(q) == len(parts) else None)


@lru_cache(maxsize=320)
def factory_unit(grade_name: str, seed: int) -> tuple[UnitErrors, CalibrationTable | None]:
    """A unit of this grade drawn from seed and its factory calibration (cached, with its
    inverse about 0.75 MB a unit, 320 units: the held-out figures judge 100 units of three
    grades per case; a campaign's trials, each its own seed, do not reuse it)."""
    g = grade(grade_name)
    errors = draw_unit_errors(g, seed)
    return errors, (None if g.ideal else run_calibration(errors))


@lru_cache(maxsize=320)
def factory_inverse(grade_name: str, seed: int, method: Method) -> Arr | None:
    """The inverse model of a unit's factory calibration on the temperature grid, interpolated
    by method (cached with the unit); None for an uncalibrated one."""
    _, table = factory_unit(grade_name, seed)
    return None if table is None else inverse_columns(table, method)


def air_direction_body(alpha_rad: Arr, beta_rad: Arr) -> Arr:
    """The air velocity's direction in body axes (forward, right, down), N × 3."""
    cb = np.cos(beta_rad)
    return np.stack([np.cos(alpha_rad) * cb, np.sin(beta_rad), np.sin(alpha_rad) * cb], axis=-1)


def nx_along_air(f_body_g: Arr, alpha_rad: Arr, beta_rad: Arr, tas_mps: Arr) -> Arr:
    """n_x: the specific force (N × 3, g, body axes) along the air velocity; body-forward below
    SLOW_AIR_MPS of true airspeed, g."""
    along = np.sum(f_body_g * air_direction_body(alpha_rad, beta_rad), axis=-1)
    return np.where(np.asarray(tas_mps) > SLOW_AIR_MPS, along, f_body_g[:, 0])


def attitude_quaternions(cols: Mapping[str, Arr]) -> Arr:
    """The recorded attitudes relative to the runway as quaternions, body to runway (N × 4)."""
    d = math.pi / 180.0
    return quat.from_euler(cols["phi_deg"] * d, cols["theta_deg"] * d, cols["psi_err_deg"] * d)


def attitude_of_state(st: State) -> Arr:
    """A state's attitude relative to the runway as a quaternion, body to runway (4), exactly
    as `attitude_quaternions` reads it back from the state's recorded row."""
    return attitude_quaternions(
        {
            "phi_deg": np.array([st.phi_rad * DEG_PER_RAD]),
            "theta_deg": np.array([st.theta_rad * DEG_PER_RAD]),
            "psi_err_deg": np.array([st.psi_err_rad * DEG_PER_RAD]),
        }
    )[0]


class InertialUnit:
    """The scenario's unit on one run: power-up at rest on the first sample, then the measured
    n_x and specific force slice by slice (`measure`), the same numbers in any slicing."""

    def __init__(self, sc: Scenario) -> None:
        p = sc.prediction
        self.grade = grade(p.sensor)
        self.ideal = self.grade.ideal
        self.dt_s = sc.sim.record_interval_s
        self.standing_s = p.standing_s
        self.t0_c = sc.unit_power_up_c
        self.rate_c_per_s = p.sensor_temperature_rate_c_per_min / 60.0
        self.seed = sc.sim.seed
        self.power_up_compensation = p.power_up_compensation
        self.drift = DriftCompensator(self.dt_s, drift_settings(self.grade))
        self.drifting = p.drift_compensation
        self.method = p.sensor_interpolation
        self.unit: CalibratedUnit | None = None
        self.attitude: AttitudeIntegrator | None = None
        self.last_q: Arr | None = None
        self.zeros: PowerUpZeros | None = None  # what the power-up found

    def temperature_c(self, t_s: NDArray[np.floating[Any]]) -> Arr:
        """The unit's temperature at run times t_s (power-up at -standing_s), degC."""
        return self.t0_c + self.rate_c_per_s * (np.asarray(t_s, dtype=np.float64) + self.standing_s)

    def power_up(self, q0: Arr, t0_s: float) -> None:
        """Stand still at attitude q0 (body to runway, 4) for standing_s before run time t0_s
        (s), the first sample's: the zero correction and the levelled attitude. Done by the
        first `measure` from its first sample unless done before (the live session does it
        before the roll, from the state its first sample records)."""
        if self.ideal or self.unit is not None:
            return
        errors, table = factory_unit(self.grade.name, self.seed)
        inverse = factory_inverse(self.grade.name, self.seed, self.method)
        unit = CalibratedUnit(
            StrapdownUnit(errors, self.dt_s, POWER_UP_UNIT), table, self.method, inverse
        )
        roll, pitch, heading = (float(a) for a in quat.to_euler(q0))
        n = max(1, round(self.standing_s / self.dt_s))
        t = t0_s - self.dt_s * np.arange(n, 0, -1)
        f_rest = np.tile(gravity_body(roll, pitch, G0_MPS2), (n, 1))
        f_meas, w_meas = unit.measure(f_rest, np.zeros((n, 3)), self.temperature_c(t))
        est = PowerUpEstimator(roll, pitch, g_mps2=G0_MPS2)
        est.add(f_meas, w_meas)
        self.zeros = est.zeros()
        f_level = f_meas.mean(axis=0)
        if self.power_up_compensation:
            unit.correct_zeros(self.zeros.accel_mps2, self.zeros.gyro_rps)
            f_level = f_level - self.zeros.accel_mps2
        self.unit = unit
        self.attitude = AttitudeIntegrator(levelled_quaternion(f_level, heading), self.dt_s)
        self.last_q = q0

    def measure(self, cols: Mapping[str, Arr]) -> Measured:
        """The measurements of the next slice of recorded samples (columns of SERIES_COLUMNS)."""
        if self.ideal:
            return Measured(*(np.array(cols[k], dtype=float) for k in TRUTH_COLUMNS))
        n = len(cols["t_s"])
        if n == 0:
            e = np.zeros(0)
            return Measured(e, e, e, e)
        q = attitude_quaternions(cols)
        if self.unit is None:
            self.power_up(q[0], float(cols["t_s"][0]))
        assert self.unit is not None and self.attitude is not None and self.last_q is not None
        prev = np.concatenate([self.last_q[None, :], q[:-1]])
        w_true = quat.to_rotation_vector(quat.multiply(quat.conjugate(prev), q)) / self.dt_s
        self.last_q = q[-1]
        f_true = np.stack([cols["f_x_g"], cols["f_y_g"], cols["f_z_g"]], axis=-1) * G0_MPS2
        f_m, w_m = self.unit.measure(f_true, w_true, self.temperature_c(cols["t_s"]))
        if self.drifting:
            w_m = self.drift(w_m)
        q_est = self.attitude.step(w_m)
        f_rw = specific_force_runway(f_m, q_est) / G0_MPS2
        d = math.pi / 180.0
        # the model's n_x plus the unit's error along the same direction: f_meas along the
        # air velocity where the model takes it so (above SLOW_AIR_MPS, the same to rounding),
        # and no jump where near a standstill the model's own speed and the recorded one fall
        # either side of the threshold (in a tailwind the airspeed passes through zero)
        nx = np.asarray(cols["nx"], dtype=float) + nx_along_air(
            (f_m - f_true) / G0_MPS2, cols["alpha_deg"] * d, cols["beta_deg"] * d, cols["tas_mps"]
        )
        return Measured(nx, f_rw[:, 0], f_rw[:, 1], f_rw[:, 2], q_est)


def measure_series(sc: Scenario, series: Mapping[str, Arr]) -> Measured:
    """The scenario's unit over a whole recorded run at once."""
    return InertialUnit(sc).measure(series)


def as_measured(series: Mapping[str, Arr]) -> dict[str, Arr]:
    """A run's series as the monitor reads it: the specific force in runway axes the measured
    one where the series carries it (MEASURED_COLUMNS), the truth otherwise."""
    out = dict(series)
    for truth, meas in zip(TRUTH_COLUMNS[1:], MEASURED_COLUMNS[1:], strict=True):
        if meas in series:
            out[truth] = series[meas]
    return out
