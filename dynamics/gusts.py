"""Gusts: a seeded along-wind and cross-wind gust process added to the mean wind.

A first-order Gauss-Markov process per axis (the Dryden spectrum's first-order form), frozen in
the air mass: its correlation decays over the distance the aircraft moves through the air,
with MIL-F-8785C's low-altitude longitudinal scale length L_u = h / (0.177 + 0.000823 h)^1.2
(h in ft, floored at 20 ft; 44 m at 20 ft, 160 m at 100 ft). The level is the gust's standard
deviation, m/s, the same on both axes (isotropic near the ground), held at every height. The
driving noise is normal, or uniform of the same standard deviation.
JSBSim adds the result to its wind through atmosphere/gust-north-fps and gust-east-fps.
"""

from __future__ import annotations

import math
from typing import Literal

import numpy as np

from dynamics.units import FT_M

MIN_AIR_SPEED_MPS = 2.0
"""The air moves past a standing aircraft too: a floor on the speed through the air, m/s."""


def scale_length_m(h_agl_m: float) -> float:
    """MIL-F-8785C low-altitude longitudinal scale length at a height, m (h floored at 20 ft)."""
    h_ft = min(1000.0, max(20.0, h_agl_m / FT_M))
    return h_ft / (0.177 + 0.000823 * h_ft) ** 1.2 * FT_M


def decay(distance_m: float, length_m: float) -> float:
    """The process's correlation left after moving distance_m through the air, 0..1."""
    return math.exp(-max(0.0, distance_m) / length_m)


class GustProcess:
    """The gust along and across the mean wind at the aircraft, seeded, one update per step."""

    def __init__(
        self,
        sigma_mps: float,
        from_deg: float,
        seed: int,
        kind: Literal["normal", "uniform"] = "normal",
    ) -> None:
        self.sigma_mps = sigma_mps
        to = math.radians(from_deg + 180.0)  # the direction the mean wind blows towards
        self.along_ne = (math.cos(to), math.sin(to))
        self.kind = kind
        self.rng = np.random.default_rng([seed, 0x6057])
        self.along_mps = self._unit() * sigma_mps  # started in its stationary distribution
        self.across_mps = self._unit() * sigma_mps

    def _unit(self) -> float:
        if self.kind == "uniform":
            return float(self.rng.uniform(-math.sqrt(3.0), math.sqrt(3.0)))
        return float(self.rng.normal())

    def step(self, dt_s: float, air_speed_mps: float, h_agl_m: float) -> tuple[float, float]:
        """Advance by dt_s at a speed through the air and height; the gust (north, east), m/s."""
        a = decay(max(air_speed_mps, MIN_AIR_SPEED_MPS) * dt_s, scale_length_m(h_agl_m))
        b = self.sigma_mps * math.sqrt(1.0 - a * a)
        self.along_mps = a * self.along_mps + b * self._unit()
        self.across_mps = a * self.across_mps + b * self._unit()
        n, e = self.along_ne
        return (n * self.along_mps - e * self.across_mps, e * self.along_mps + n * self.across_mps)
