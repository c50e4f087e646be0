"""Satellite navigation: position and velocity fixes in runway axes, with noise, a fix rate, a
latency and a dropout.

The receiver's fixes are taken at whole multiples of its period from the run's start, each
valid at that time (the sample there) and delivered `latency_s` later. Its position is given
relative to the runway threshold (surveyed; the runway's axes along, across to the right and
up), so X is the distance from the threshold. Noise is white per fix (horizontal sigma per
axis; vertical 1.5 times it; the Doppler velocity its own sigma), drawn from the run's seed by
fix number, so that any slicing of a run gives the same fixes. Real receivers' errors are
partly correlated over tens of seconds (multipath, the ionosphere): a constant part passes
straight into X and no fusion removes it; it is not modelled here.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

Arr = NDArray[np.float64]

VERTICAL_FACTOR = 1.5
"""The vertical position noise over the horizontal."""
BLOCK = 512
"""Fixes drawn per block of noise."""


@dataclass(frozen=True)
class SatelliteFigures:
    """The receiver as set up: noise, rate, latency and an optional dropout."""

    noise_m: float = 2.0
    """Horizontal position noise per axis, 1 sigma, m."""
    velocity_noise_mps: float = 0.1
    """Doppler velocity noise per axis, 1 sigma, m/s."""
    rate_hz: float = 5.0
    """Fixes per second."""
    latency_s: float = 0.2
    """From a fix's time of validity to its delivery, s."""
    dropout_start_s: float | None = None
    """Run time the fixes stop at, s (None: no dropout)."""
    dropout_s: float = 0.0
    """How long they stay away, s."""

    def in_dropout(self, t_s: float) -> bool:
        """True when a fix valid at t_s is not delivered (inside the dropout)."""
        if self.dropout_start_s is None or self.dropout_s <= 0.0:
            return False
        return self.dropout_start_s <= t_s < self.dropout_start_s + self.dropout_s


@dataclass(frozen=True)
class Fix:
    """One delivered fix: its number, the sample it is valid at, the sample it arrives at,
    and what it measured (position along, across, up, m; velocity the same, m/s), or None in
    a dropout."""

    number: int
    valid_index: int
    arrival_index: int
    t_valid_s: float
    position_m: tuple[float, float, float] | None
    velocity_mps: tuple[float, float, float] | None


class Receiver:
    """One run's receiver: which samples carry a fix, and the fixes' noise by number."""

    def __init__(self, fig: SatelliteFigures, seed: int, dt_s: float) -> None:
        self.fig = fig
        self.dt_s = dt_s
        self.seed = seed
        self.rng = np.random.default_rng([seed, 0x6E55])
        self.noise = np.zeros((0, 6))
        self.delay_samples = max(0, math.ceil(fig.latency_s / dt_s - 1e-9))
        sig = fig.noise_m
        sv = fig.velocity_noise_mps
        self.sigma = np.array([sig, sig, VERTICAL_FACTOR * sig, sv, sv, VERTICAL_FACTOR * sv])
        self._last_number: int | None = None

    def _noise(self, k: int) -> Arr:
        while len(self.noise) <= k:
            self.noise = np.vstack([self.noise, self.rng.standard_normal((BLOCK, 6))])
        return self.noise[k] * self.sigma

    def standing_fix_noise_m(self, count: int) -> Arr:
        """The mean position noise of count fixes at rest before the run (their own stream,
        not the run's), m (3)."""
        if count <= 0:
            return np.zeros(3)
        rng = np.random.default_rng([self.seed, 0x57A])
        return rng.standard_normal((count, 3)).mean(axis=0) * self.sigma[:3]

    def fixes(self, t_s: Arr, i0: int, position_m: Arr, velocity_mps: Arr) -> list[Fix]:
        """The fixes valid at samples of a slice (t_s, the slice's first sample numbered i0;
        the true position and velocity N × 3), in order; the first sample of each period."""
        out: list[Fix] = []
        if len(t_s) == 0:
            return out
        numbers = np.floor(np.asarray(t_s) * self.fig.rate_hz + 1e-6).astype(int)
        last = numbers[0] - 1 if self._last_number is None else self._last_number
        starts = np.flatnonzero(np.diff(numbers, prepend=last) > 0)
        if len(starts):
            ks = numbers[starts]
            self._noise(int(ks[-1]))
            e = self.noise[ks] * self.sigma
            pos = (position_m[starts] + e[:, :3]).tolist()
            vel = (velocity_mps[starts] + e[:, 3:]).tolist()
            t = np.asarray(t_s)[starts].tolist()
            d = self.delay_samples
            for i, k, tv, p, v in zip(starts.tolist(), ks.tolist(), t, pos, vel, strict=True):
                lost = self.fig.in_dropout(tv)
                out.append(
                    Fix(
                        k,
                        i0 + i,
                        i0 + i + d,
                        tv,
                        None if lost else (p[0], p[1], p[2]),
                        None if lost else (v[0], v[1], v[2]),
                    )
                )
        self._last_number = int(numbers[-1])
        return out
