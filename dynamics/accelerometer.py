"""The accelerometer the monitor reads n_x through: ideal, or a MEMS unit with a per-run bias
and white noise, seeded by the run's seed."""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray

from dynamics.scenario import Scenario

MEMS_BIAS_MG = 1.0
"""A good MEMS accelerometer after calibration: bias sigma, mg (drawn once per run)."""
MEMS_NOISE_MG = 2.0
"""Per-sample noise at 15 Hz including runway vibration, mg."""


class Accelerometer:
    """The measured n_x: sample by sample (`measure`) or a whole run at once (`measure_all`),
    the same draws in the same order either way."""

    def __init__(self, sc: Scenario) -> None:
        p = sc.prediction
        self.active = not (
            p.sensor == "ideal" and p.sensor_bias_mg is None and p.sensor_noise_mg is None
        )
        bias_mg = (
            p.sensor_bias_mg
            if p.sensor_bias_mg is not None
            else (MEMS_BIAS_MG if p.sensor == "mems" else 0.0)
        )
        self.noise_g = (
            p.sensor_noise_mg
            if p.sensor_noise_mg is not None
            else (MEMS_NOISE_MG if p.sensor == "mems" else 0.0)
        ) * 1e-3
        self.rng = np.random.default_rng([sc.sim.seed, 0xACCE1])
        self.uniform = p.sensor_dist == "uniform"
        self.bias_g = float(self._draws(1, bias_mg * 1e-3)[0]) if self.active else 0.0

    def _draws(self, n: int, sigma: float) -> NDArray[np.float64]:
        """n zero-mean draws of standard deviation sigma, normal or uniform as the sensor says."""
        if self.uniform:
            half = math.sqrt(3.0) * sigma
            return self.rng.uniform(-half, half, size=n)
        return self.rng.normal(0.0, sigma, size=n)

    def measure(self, nx_true: float) -> float:
        """One measured sample of n_x from the true one, g."""
        if not self.active:
            return nx_true
        if self.uniform:  # scalar draws: the same numbers as the array draws, without an array
            half = math.sqrt(3.0) * self.noise_g
            return nx_true + self.bias_g + float(self.rng.uniform(-half, half))
        return nx_true + self.bias_g + float(self.rng.normal(0.0, self.noise_g))

    def measure_all(self, nx_true: NDArray[np.float64]) -> NDArray[np.float64]:
        """The measured n_x of a whole run from the true one, g (the next len(nx_true) draws)."""
        if not self.active:
            return nx_true
        return nx_true + self.bias_g + self._draws(len(nx_true), self.noise_g)
