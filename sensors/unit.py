"""A strapdown unit at one power-up: the raw outputs of its three accelerometers and three gyros
from the true specific force, angular rate and temperature, block by block.

Per sample: the true input passes the sensors' first-order low-pass, then the output model
(zero signal, scale factor, non-orthogonality, mounting, g-sensitivity; each read at the
sample's temperature); the random errors are added (white noise through the same
low-pass, its sigma that of the mean over the sample interval as an integrating output gives
it, and the bias instability, a first-order Gauss–Markov process); then the unit's own
output rate (a sample held until the next), saturation and quantisation. Each noise process has
its own generator stream and every filter carries its state across calls, so a run split into
any blocks gives the same bits as the run in one block.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray

from sensors.noise import FirstOrderLag, NoiseSource, low_pass_pole
from sensors.temperature_grid import TemperatureTable
from sensors.unit_errors import UnitErrors, model_columns

STREAM_TURN_ON = 1
STREAM_WHITE = 2
STREAM_BIAS = 3
MODEL_COLUMNS = 42
"""Columns of the output model's rows: 6 zero signals, then the 6 × 6 matrix row-major."""

Array = NDArray[np.float64]


def _stream(e: UnitErrors, power_up: int, stream: int) -> np.random.Generator:
    """The generator of one random process of one power-up of the unit."""
    return np.random.default_rng([e.seed, power_up, stream])


class StrapdownUnit:
    """One unit (its errors) at one power-up: raw outputs in SI, m/s² and rad/s, nominal scale 1.

    power_up numbers the unit's power-ups: each draws its own change of zero signal and scale
    factor and its own noise. The factory calibration uses power-up 0."""

    def __init__(self, errors: UnitErrors, dt_s: float, power_up: int = 1) -> None:
        if not dt_s > 0.0:
            raise ValueError(f"the sample interval must be positive, not {dt_s}")
        self.errors = errors
        self.dt_s = dt_s
        nf = errors.noise
        rng = _stream(errors, power_up, STREAM_TURN_ON)
        self.turn_on_zero = rng.standard_normal(6) * nf.turn_on_zero
        self.turn_on_scale = 1.0 + rng.standard_normal(6) * nf.turn_on_scale
        cols = model_columns(errors)
        cols[:, :6] += self.turn_on_zero
        cols[:, 6:] *= np.repeat(self.turn_on_scale, 6)
        self.columns = cols
        self._table: TemperatureTable | None = None  # made when `raw` first reads it

        poles = (low_pass_pole(nf.bandwidth_hz[0], dt_s), low_pass_pole(nf.bandwidth_hz[1], dt_s))
        self.lag_accel = FirstOrderLag(poles[0])
        self.lag_gyro = FirstOrderLag(poles[1])
        self.noise = NoiseSource(
            nf.white_density / math.sqrt(dt_s),
            poles,
            nf.bias_sigma,
            nf.bias_correlation_s,
            dt_s,
            _stream(errors, power_up, STREAM_WHITE),
            _stream(errors, power_up, STREAM_BIAS),
        )

        self.hold_ratio = dt_s * nf.sample_rate_hz  # unit samples per input sample
        self.n_done = 0
        self.held = np.zeros(6)
        lsb = nf.lsb
        self.quantised = bool(lsb.all())
        self.partly_quantised = bool(lsb.any()) and not self.quantised
        self.lsb = lsb
        self.lsb_safe = np.where(lsb > 0.0, lsb, 1.0)
        self.inv_lsb = 1.0 / self.lsb_safe
        self.full_scale = nf.full_scale
        self.full_scale_lsb = nf.full_scale * self.inv_lsb

    @property
    def table(self) -> TemperatureTable:
        """The output model's coefficients on the temperature grid (made on first use: a
        calibrated unit reads its own table of these and the inverse)."""
        if self._table is None:
            self._table = TemperatureTable(self.columns)
        return self._table

    def raw(self, f_body_mps2: Array, w_body_rps: Array, t_degc: Array) -> Array:
        """The raw outputs (N × 6: accelerometers, then gyros) from the true specific force
        (N × 3, m/s²), angular rate (N × 3, rad/s) and temperature (N, °C) in body axes."""
        rows = self.table.at(np.asarray(t_degc, dtype=np.float64))
        return self.raw_at(f_body_mps2, w_body_rps, rows)

    def raw_at(self, f_body_mps2: Array, w_body_rps: Array, rows: Array) -> Array:
        """The raw outputs (N × 6) as `raw`, given the output model's rows at the samples'
        temperatures (N × ≥ 42, the first 42 columns read: this unit's `table.at`)."""
        n = len(rows)
        x = np.concatenate([f_body_mps2, w_body_rps], axis=1)
        x[:, :3] = self.lag_accel(x[:, :3])
        x[:, 3:] = self.lag_gyro(x[:, 3:])
        m = rows[:, 6:MODEL_COLUMNS].reshape(n, 6, 6)
        u = np.matmul(m, x[:, :, None])[:, :, 0]
        u += rows[:, :6]
        if self.noise.active:
            u += self.noise.take(n)
        if self.hold_ratio < 1.0:
            u = self._hold(u)
        self.n_done += n
        if self.quantised:
            u *= self.inv_lsb
            np.rint(u, out=u)
            np.clip(u, -self.full_scale_lsb, self.full_scale_lsb, out=u)
            u *= self.lsb
            return u
        np.clip(u, -self.full_scale, self.full_scale, out=u)
        if self.partly_quantised:
            u = np.where(self.lsb > 0.0, np.rint(u * self.inv_lsb) * self.lsb_safe, u)
        return u

    def _hold(self, u: Array) -> Array:
        """The block as the unit delivers it at its own, slower rate: each input sample reads the
        unit's latest sample (taken at the first input sample of each unit period)."""
        n = len(u)
        k = np.floor((self.n_done - 1 + np.arange(n + 1)) * self.hold_ratio)
        new = k[1:] > k[:-1]
        if self.n_done == 0:
            new[0] = True
        last = np.maximum.accumulate(np.where(new, np.arange(n), -1))
        out = np.where((last >= 0)[:, None], u[np.maximum(last, 0)], self.held)
        if n:
            self.held = out[-1].copy()
        return out
