"""The monitor's n_x filter, and the card's roll seen through it.

`NxFilter`: a first-order causal low-pass of the measured n_x with a fast companion that
catches a sudden loss of thrust on the ground (METHOD.md section 5). `expected_nx`: the
card's roll (dynamics.takeoff_data.ClimbOut) as the monitor's filter sees it, for the
comparison of this run's thrust with the card's (predictors.correction.card_deviation).
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray

Arr = NDArray[np.float64]

FAST_TAU_S = 0.25
"""The n_x filter's fast companion, s (NxFilter)."""
DROP_G = 0.02
"""A fall of the fast companion this much below the slow filter, while watched (on the wheels,
once the speed along the track in the mean air is valid, below VR), is a loss of thrust, g."""
TRACK_S = 3.0
"""After a loss of thrust the filtered n_x is the measured one itself this long, s: a failed
engine's thrust runs down over 2-3 s, and the energy call waits on any filter otherwise.
(Samples.lag_s stays the slow filter's: meanwhile the thrust-level solve and the deficit
detector assume 1 s of lag where there is none.)"""


class NxFilter:
    """First-order causal low-pass of the measured n_x (exact for a piecewise-constant input),
    with a fast companion that catches a sudden loss of thrust on the ground.

    The slow filter (tau_s) smooths gusts and runway bumps; a fast one (FAST_TAU_S) runs beside
    it, and when the fast one has fallen DROP_G below the slow one while watched, the output is
    the measured n_x itself for TRACK_S, then the slow filter again from there: an engine
    failure shows at once, while gusts (which move n_x by a few mg; at most 15 mg between the two in
    moderate turbulence) never trigger it.
    """

    def __init__(self, tau_s: float) -> None:
        self.tau_s = tau_s
        self._y: float | None = None
        self._fast: float | None = None
        self._t: float | None = None
        self._track_until_s = -math.inf
        self.tracking = False  # the last sample's output was the measured n_x

    def restart(self) -> None:
        """Start again from the next sample's value (both filters; no loss of thrust seen)."""
        self._y = None
        self._track_until_s = -math.inf

    def update(self, t_s: float, nx: float, watch: bool = False) -> float:
        """One sample in (time s, n_x in g), the filtered n_x out; watch: look for a loss of
        thrust (on the wheels, at a valid speed). `tracking`: after it, the output is the
        measured n_x (a loss of thrust seen within TRACK_S)."""
        self.tracking = False
        if self._y is None or self._t is None or self._fast is None:
            self._y = self._fast = nx
        else:
            dt = t_s - self._t
            tau = self.tau_s
            a = 1.0 - math.exp(-dt / tau) if tau > 0 else 1.0
            self._y = self._y + a * (nx - self._y)
            b = 1.0 - math.exp(-dt / FAST_TAU_S)
            self._fast = self._fast + b * (nx - self._fast)
            if watch and self._y - self._fast > DROP_G:
                self._track_until_s = t_s + TRACK_S
            self.tracking = t_s <= self._track_until_s
            if self.tracking:
                self._y = nx
        self._t = t_s
        return self._y


def _by_speed(v: Arr, y: Arr, points: int) -> tuple[tuple[float, float], ...]:
    """y against the running maximum of v (a dither would fold it), on evenly spread speeds."""
    vm = np.maximum.accumulate(v)
    keep = np.concatenate(([True], np.diff(vm) > 0.0))
    if keep.sum() < 5:
        return ()
    grid = np.linspace(float(vm[0]), float(vm[-1]), points)
    return tuple(
        (float(g), float(q)) for g, q in zip(grid, np.interp(grid, vm[keep], y[keep]), strict=True)
    )


def expected_nx(
    roll: tuple[tuple[float, float, float, float], ...], tau_s: float, points: int = 24
) -> tuple[tuple[tuple[float, float], ...], tuple[tuple[float, float], ...]]:
    """The n_x the card's roll ((t s, V m/s, Vg m/s, n_x) samples) shows: as it is against
    the speed V, and as this monitor's filter (tau_s, restarted at the roll's start) sees it
    against the ground speed Vg (smooth in gusts, where the speed through the air is not)."""
    if len(roll) < 5:
        return (), ()
    t, v, vg, n = (np.array(col, dtype=float) for col in zip(*roll, strict=True))
    filt = NxFilter(tau_s)
    nf = np.array([filt.update(float(a), float(b)) for a, b in zip(t, n, strict=True)])
    return _by_speed(v, n, points), _by_speed(vg, nf, points)
