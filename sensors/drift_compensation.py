"""The article's in-flight compensation of the gyros' zero-signal drift (section 2.2, eq. 11–17,
its Fig. 6), for three axes at once, block by block.

Each gyro's measured rate passes a first-order filter (eq. 11, time constant ≈ 6 s); the
filtered signal is averaged over windows of ≈ 0.1 s (eq. 12); a window whose mean is within the
threshold ω0 (eq. 13) counts as zero signal, a larger one as real rotation. Over an interval of
N0 windows (≈ 20 s) the accepted means are averaged (eq. 14); when every window of the interval
was accepted, the zero signal is predicted linearly from the last two interval averages
(eq. 15), checked against the permitted drift for the first four corrections and against the
mean of the last three corrections afterwards (eq. 16); otherwise it is predicted from the last
four interval averages (eq. 17), once, and that prediction held while intervals keep failing.
The correction is subtracted from the gyro's output from the end of its interval on.

Where it applies: only to the gyros (an accelerometer on a rolling aircraft never reads its
zero), and only where the aircraft's rates stay within ω0 for whole intervals: standing still,
lining up, the roll on the centre line. In a takeoff's 30–60 s it acts once or twice.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from sensors.grades import Grade
from sensors.noise import FirstOrderLag
from sensors.unit_errors import DEG, DPH_RPS

Array = NDArray[np.float64]


@dataclass(frozen=True)
class DriftSettings:
    """The algorithm's constants: filter time constant T_f (s), window (s), windows per
    interval N0, zero-signal threshold ω0 (rad/s, eq. 13), permitted drift δω_dr (rad/s,
    block 11), permitted jump Δω0 (rad/s, block 15)."""

    filter_time_s: float = 6.0
    window_s: float = 0.1
    interval_windows: int = 200
    zero_threshold_rps: float = 0.01 * DEG
    drift_threshold_rps: float = 0.5 * DPH_RPS
    jump_threshold_rps: float = 20.0 * DPH_RPS


def drift_settings(g: Grade) -> DriftSettings:
    """The settings for a grade: ω0 above the filtered noise and the power-up residual (the
    part's sensitivity limit, as the article has it, is below the filtered noise of these
    parts, so no window would pass: chosen), δω_dr its bias instability, Δω0 four sigma of
    a prediction from two 20-s averages."""
    w = g.gyro
    noise = w.noise_dps_rthz * DEG  # rad/s/√Hz: the mean over dt has sigma noise/√dt
    filtered = noise / math.sqrt(2.0 * 6.0)
    threshold = (
        w.sensitivity_limit_dph * DPH_RPS + 4.0 * filtered + 3.0 * w.zero_turn_on_dph * DPH_RPS
    )
    interval_sigma = noise / math.sqrt(20.0)
    return DriftSettings(
        zero_threshold_rps=threshold,
        drift_threshold_rps=w.bias_instability_dph * DPH_RPS,
        jump_threshold_rps=4.0 * math.sqrt(5.0) * interval_sigma,
    )


class _Axis:
    """One gyro's state between intervals: its interval averages ω(r), its corrections ω̂(p),
    whether its last interval failed (R ≠ 0) and its last eq. 17 prediction."""

    def __init__(self) -> None:
        self.averages: list[float] = []
        self.corrections: list[float] = []
        self.failed_before = False
        self.aux: float | None = None
        self.correction = 0.0

    def interval_end(self, complete: bool, average: float, s: DriftSettings) -> None:
        """Eq. 14–17 at the end of an interval: complete when every window passed eq. 13."""
        if complete:
            prev = self.averages[-1] if self.averages else average
            self.averages.append(average)
            predicted = 2.0 * average - prev  # eq. 15
            if len(self.corrections) < 4:  # blocks 10–13
                new = 0.0 if abs(predicted) < s.drift_threshold_rps else predicted
            else:  # blocks 14–17
                recent = sum(self.corrections[-3:]) / 3.0  # eq. 16
                new = (
                    predicted
                    if abs(predicted - recent) < s.jump_threshold_rps
                    else self.corrections[-1]
                )
            self.failed_before = False
        else:  # blocks 18–20
            a = self.averages
            if not self.failed_before and len(a) >= 4:
                self.aux = (
                    2.0 * (a[-1] + a[-2] + a[-3]) / 3.0 - (a[-2] + a[-3] + a[-4]) / 3.0
                )  # eq. 17
            elif not self.failed_before:
                self.aux = None  # fewer than four averages: the correction stays (chosen)
            new = self.correction if self.aux is None else self.aux
            self.failed_before = True
        self.corrections.append(new)
        self.correction = new


class DriftCompensator:
    """The in-flight drift compensation of three gyros at sample interval dt (s)."""

    def __init__(self, dt_s: float, settings: DriftSettings | None = None) -> None:
        s = settings or DriftSettings()
        self.s = s
        beta = s.filter_time_s / dt_s  # eq. 11: β = T_f · f
        self.filter = FirstOrderLag(beta / (beta + 1.0))
        self.window = max(1, round(s.window_s / dt_s))
        self.pending = np.zeros((0, 3))  # filtered samples of the unfinished window
        self.interval: list[Array] = []  # the window means of the unfinished interval
        self.windows = 0
        self.axes = (_Axis(), _Axis(), _Axis())

    @property
    def correction_rps(self) -> Array:
        """The correction in force now, rad/s (3)."""
        return np.array([a.correction for a in self.axes])

    def __call__(self, w_meas_rps: Array) -> Array:
        """The block's rates with the drift correction in force at each sample taken off
        (N × 3, rad/s)."""
        w = np.asarray(w_meas_rps, dtype=np.float64)
        filtered = np.concatenate([self.pending, self.filter(w)])
        first = len(self.pending)  # filtered row k is the block's sample k − first
        full = len(filtered) // self.window
        out = w.copy()
        start, corr = 0, self.correction_rps
        if full:
            means = filtered[: full * self.window].reshape(full, self.window, 3).mean(axis=1)
            k, n0 = 0, self.s.interval_windows
            while k < full:  # the windows up to the next interval's end at a time
                take = min(full - k, n0 - self.windows)
                self.interval.append(means[k : k + take])
                self.windows += take
                k += take
                if self.windows == n0:
                    self._interval_end()
                    end = k * self.window - first  # the correction acts after this sample
                    out[start:end] -= corr
                    start, corr = end, self.correction_rps
        out[start:] -= corr
        self.pending = filtered[full * self.window :]
        return out

    def _interval_end(self) -> None:
        """Eq. 12-14 over the interval's window means (each window a zero signal when within
        the threshold, eq. 13), then each axis's correction (eq. 15-17). The means are summed
        at once at the end, so that any slicing of the input gives the same sums."""
        means = np.concatenate(self.interval)
        ok = np.abs(means) <= self.s.zero_threshold_rps
        n = ok.sum(axis=0)
        total = np.where(ok, means, 0.0).sum(axis=0)
        n0 = self.s.interval_windows
        for i, axis in enumerate(self.axes):
            axis.interval_end(int(n[i]) == n0, float(total[i]) / max(int(n[i]), 1), self.s)
        self.interval = []
        self.windows = 0
