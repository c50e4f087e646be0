"""The calibrated unit: a unit's raw outputs through the inverse of its output model, with the
coefficients its factory calibration found, interpolated in temperature, and the zero
corrections of its power-up.

The inverse model, per temperature T: f = (K_a N_a)⁻¹ (U_a − U0_a); ω = (K_g N_g)⁻¹ (U_g − U0_g
− G f), in the block's axes (taken as body axes: the mounting misalignment stays an error). The
interpolated coefficients and the inverse are tabulated on the 0.1 °C grid at construction and
read linearly between grid points at run time.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from sensors.calibration import CalibrationSettings, CalibrationTable, run_calibration
from sensors.grades import Grade
from sensors.interpolation import Method, interpolate
from sensors.temperature_grid import GRID_DEGC, N_POINTS, TemperatureTable
from sensors.unit import MODEL_COLUMNS, StrapdownUnit
from sensors.unit_errors import UnitErrors, draw_unit_errors, triad_matrix

Array = NDArray[np.float64]


def inverse_columns(table: CalibrationTable, method: Method) -> Array:
    """The inverse model on the grid: per row the 6 zero signals, then the 6×6 matrix from the
    raw outputs less their zeros to [f, ω], row-major (grid × 42)."""
    nodes = table.temperatures_degc

    def at(values: Array) -> Array:
        return interpolate(nodes, values, GRID_DEGC, method)

    a = triad_matrix(at(table.accel_scale), at(table.accel_nonorth_rad))
    g = triad_matrix(at(table.gyro_scale), at(table.gyro_nonorth_rad))
    a_inv, g_inv = np.linalg.inv(a), np.linalg.inv(g)
    m = np.zeros((N_POINTS, 6, 6))
    m[:, :3, :3] = a_inv
    m[:, 3:, :3] = -g_inv @ at(table.gyro_g_sensitivity) @ a_inv
    m[:, 3:, 3:] = g_inv
    zero = np.concatenate([at(table.accel_zero_mps2), at(table.gyro_zero_rps)], axis=1)
    return np.concatenate([zero, m.reshape(N_POINTS, 36)], axis=1)


def _identity_columns() -> Array:
    """The inverse model of an uncalibrated unit: zero signals 0, unit matrix (grid × 42)."""
    cols = np.zeros((N_POINTS, 42))
    cols[:, 6:] = np.eye(6).reshape(36)
    return cols


class CalibratedUnit:
    """A unit at one power-up read through its calibration: measured specific force (m/s²) and
    angular rate (rad/s) in body axes, block by block. An ideal unit passes its inputs through."""

    def __init__(
        self,
        unit: StrapdownUnit,
        calibration: CalibrationTable | None,
        method: Method = "linear",
        inverse: Array | None = None,
    ) -> None:
        """inverse: `inverse_columns(calibration, method)` when the caller has it already."""
        self.unit = unit
        self.ideal = unit.errors.grade.ideal
        self.calibration = calibration
        if inverse is None:
            inverse = (
                _identity_columns() if calibration is None else inverse_columns(calibration, method)
            )
        self.table = TemperatureTable(np.concatenate([unit.columns, inverse], axis=1))
        self.zero_correction = np.zeros(6)

    def correct_zeros(self, accel_mps2: Array, gyro_rps: Array) -> None:
        """Take these zero corrections (3 accelerometer, m/s²; 3 gyro, rad/s) off every later
        output (the power-up compensation, eq. 10); they replace any earlier ones."""
        self.zero_correction = np.concatenate([accel_mps2, gyro_rps]).astype(np.float64)

    def measure(self, f_body_mps2: Array, w_body_rps: Array, t_degc: Array) -> tuple[Array, Array]:
        """The measured specific force (N × 3, m/s²) and angular rate (N × 3, rad/s) from the true
        ones in body axes and the temperature (N, °C)."""
        if self.ideal:
            return np.array(f_body_mps2, dtype=np.float64), np.array(w_body_rps, dtype=np.float64)
        rows = self.table.at(np.asarray(t_degc, dtype=np.float64))
        u = self.unit.raw_at(f_body_mps2, w_body_rps, rows)
        u -= rows[:, MODEL_COLUMNS : MODEL_COLUMNS + 6]
        m = rows[:, MODEL_COLUMNS + 6 :].reshape(len(rows), 6, 6)
        est = np.matmul(m, u[:, :, None])[:, :, 0]
        est -= self.zero_correction
        return est[:, :3], est[:, 3:]


def calibrated_unit(
    g: Grade,
    seed: int,
    dt_s: float,
    method: Method = "linear",
    power_up: int = 1,
    settings: CalibrationSettings | None = None,
) -> CalibratedUnit:
    """A unit of grade g drawn from seed, calibrated at the factory (its power-up 0), at its
    power-up `power_up` with sample interval dt_s (s)."""
    errors: UnitErrors = draw_unit_errors(g, seed)
    table = None if g.ideal else run_calibration(errors, settings)
    return CalibratedUnit(StrapdownUnit(errors, dt_s, power_up), table, method)
