"""One axis of the navigation filter: position, velocity and the accelerometer's bias, driven by
the measured acceleration and corrected by delayed measurements (a Kalman filter).

The model, per recorded sample of interval dt (the samples' own times): v' = v + (a - b) dt and
p' = p + (v + v')/2 dt, with a the acceleration measured over the interval (a strapdown unit's
velocity increment over it, divided by dt), b constant but for a random walk. Between two
epochs (the samples a satellite fix is valid at) the state moves in closed form through
running sums of the velocity increments (V, its integral W), so the filter's work is per epoch
and the outputs of a whole slice are a few numpy operations.

A fix arrives `latency` after the sample it is valid at: the filter runs at the epochs, in the
past, and the output at a later sample is its estimate at the last epoch that has arrived,
carried forward through the accelerations measured since (for a linear model this is exactly
the filter that processes each measurement at its time of validity). In a dropout the epochs
keep coming without measurements: the position coasts on the accelerometer.

Pure Python floats inside the per-epoch step (3 x 3 matrices: a numpy call costs more than
the arithmetic).
"""

from __future__ import annotations

from collections import deque
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

Arr = NDArray[np.float64]
Mat = list[list[float]]

POSITION, VELOCITY = 0, 1
"""The measured state's row: the position, m, or the velocity, m/s."""


@dataclass(frozen=True)
class Epoch:
    """A filter epoch: the sample it is valid at, the sample it arrives at, and its scalar
    measurements (row, one value per axis, variance)."""

    valid_index: int
    arrival_index: int
    measurements: tuple[tuple[int, tuple[float, ...], float], ...] = ()


@dataclass
class _Pending:
    epoch: Epoch
    t_s: float
    v_sum: list[float]  # per axis
    w_sum: list[float]


@dataclass
class _State:
    t_s: float  # the time the estimate is valid at
    x: list[list[float]]  # per axis: position, velocity, bias
    p: Mat  # the covariance, the same for every axis
    v_sum: list[float]  # the running sums at that sample, per axis
    w_sum: list[float]


def process_noise(t_s: float, q_accel: float, q_bias: float) -> Mat:
    """The process noise over t_s of white acceleration noise (PSD q_accel, m^2/s^3) and a
    random-walk bias (PSD q_bias, m^2/s^5)."""
    t2, t3 = t_s * t_s, t_s**3
    t4, t5 = t2 * t2, t_s**5
    return [
        [q_accel * t3 / 3 + q_bias * t5 / 20, q_accel * t2 / 2 + q_bias * t4 / 8, -q_bias * t3 / 6],
        [q_accel * t2 / 2 + q_bias * t4 / 8, q_accel * t_s + q_bias * t3 / 3, -q_bias * t2 / 2],
        [-q_bias * t3 / 6, -q_bias * t2 / 2, q_bias * t_s],
    ]


def propagate_covariance(p: Mat, t_s: float, q: Mat) -> Mat:
    """Phi P Phi^T + Q over t_s (P symmetric), written out: the filter's one per-epoch cost."""
    c, d = -0.5 * t_s * t_s, -t_s
    p00, p01, p02 = p[0]
    p11, p12, p22 = p[1][1], p[1][2], p[2][2]
    u0, u1, u2 = p00 + t_s * p01 + c * p02, p01 + t_s * p11 + c * p12, p02 + t_s * p12 + c * p22
    v0, v1, v2 = p01 + d * p02, p11 + d * p12, p12 + d * p22
    n00 = u0 + t_s * u1 + c * u2
    n01 = v0 + t_s * v1 + c * v2
    n11 = v1 + d * v2
    return [
        [n00 + q[0][0], n01 + q[0][1], u2 + q[0][2]],
        [n01 + q[1][0], n11 + q[1][1], v2 + q[1][2]],
        [u2 + q[2][0], v2 + q[2][1], p22 + q[2][2]],
    ]


def _gains(
    cov: Mat, meas: tuple[tuple[int, tuple[float, ...], float], ...]
) -> tuple[list[tuple[int, float, float, float]], Mat]:
    """The sequential scalar updates' gains (row, k0, k1, k2) for a propagated covariance,
    and the covariance after them."""
    gains = []
    for row, _, r in meas:
        s = cov[row][row] + r
        k0, k1, k2 = cov[0][row] / s, cov[1][row] / s, cov[2][row] / s
        gains.append((row, k0, k1, k2))
        r0, r1, r2 = cov[row]
        cov = [
            [cov[0][0] - k0 * r0, cov[0][1] - k0 * r1, cov[0][2] - k0 * r2],
            [cov[1][0] - k1 * r0, cov[1][1] - k1 * r1, cov[1][2] - k1 * r2],
            [cov[2][0] - k2 * r0, cov[2][1] - k2 * r1, cov[2][2] - k2 * r2],
        ]
    return gains, cov


class Channel:
    """The filter of one or more axes over a run, fed slice by slice (`run`). Axes that share
    the process noise, the measurements' variances and their epochs share the covariance and
    the gains (along and across the runway: one covariance, two states)."""

    def __init__(
        self,
        x0: tuple[tuple[float, float, float], ...],
        p0: tuple[float, float, float],
        q_accel: float,
        q_bias: float,
    ) -> None:
        self.axes = len(x0)
        self.q_accel = q_accel
        self.q_bias = q_bias
        self.n = 0  # samples fed so far
        self.v_sum = np.zeros(self.axes)  # V and W at the last sample fed, per axis
        self.w_sum = np.zeros(self.axes)
        p = [[0.0] * 3 for _ in range(3)]
        for i in range(3):
            p[i][i] = p0[i]
        zeros = [0.0] * self.axes
        self.epoch = _State(0.0, [list(x) for x in x0], p, zeros, zeros)
        self.t_last: float | None = None  # the last sample's time
        self.pending: deque[_Pending] = deque()
        self._q: dict[float, Mat] = {}  # the process noise by interval (a few intervals recur)

    def _step(self, p: _Pending) -> None:
        e = self.epoch
        t = p.t_s - e.t_s
        xs = []
        for j, (x0, x1, x2) in enumerate(e.x):
            dv, dw = p.v_sum[j] - e.v_sum[j], p.w_sum[j] - e.w_sum[j]
            xs.append([x0 + t * x1 + dw - t * e.v_sum[j] - 0.5 * x2 * t * t, x1 + dv - x2 * t, x2])
        key = round(t, 6)
        q = self._q.get(key)
        if q is None:
            q = self._q[key] = process_noise(t, self.q_accel, self.q_bias)
        meas = p.epoch.measurements
        gains, cov = _gains(propagate_covariance(e.p, t, q), meas)
        for (row, k0, k1, k2), (_, zs, _) in zip(gains, meas, strict=True):
            for x, z in zip(xs, zs, strict=True):
                nu = z - x[row]
                x[0] += k0 * nu
                x[1] += k1 * nu
                x[2] += k2 * nu
        self.epoch = _State(p.t_s, xs, cov, p.v_sum, p.w_sum)

    def run(self, t_s: Arr, accel_mps2: Arr, epochs: list[Epoch]) -> tuple[Arr, Arr, Arr, Arr]:
        """A slice of sample times (s; an event's sample may fall between the regular ones) and
        measured accelerations (N x axes, m/s^2, each the mean over the interval ending at its
        sample), and the epochs valid within it, in order: the estimated position (m),
        velocity (m/s) and bias (m/s^2) per sample and axis (N x axes), and the position's
        standard deviation at the governing epoch (m, N)."""
        a = np.asarray(accel_mps2, dtype=float).reshape(len(t_s), self.axes)
        t = np.asarray(t_s, dtype=float)
        n = len(a)
        if n == 0:
            e = np.zeros((0, self.axes))
            return e, e, e, np.zeros(0)
        if self.n == 0:
            self.epoch.t_s = float(t[0])
        dt = np.diff(t, prepend=t[0] if self.t_last is None else self.t_last)[:, None]
        v_sums = self.v_sum + np.cumsum(a * dt, axis=0)
        v_prev = np.vstack([self.v_sum[None, :], v_sums[:-1]])
        w_sums = self.w_sum + np.cumsum(0.5 * (v_prev + v_sums) * dt, axis=0)
        i0 = self.n
        for ep in epochs:
            k = ep.valid_index - i0
            self.pending.append(_Pending(ep, float(t[k]), v_sums[k].tolist(), w_sums[k].tolist()))
        # the governing epoch of each sample: the last one arrived at or before it
        starts = [0]
        states = [self.epoch]
        while self.pending and self.pending[0].epoch.arrival_index < i0 + n:
            p = self.pending.popleft()
            self._step(p)
            starts.append(max(0, p.epoch.arrival_index - i0))
            states.append(self.epoch)
        counts = np.diff(np.append(starts, n))
        ex = np.repeat(np.array([s.x for s in states]), counts, axis=0)  # N x axes x 3
        e_t = np.repeat([s.t_s for s in states], counts)[:, None]
        e_v = np.repeat(np.array([s.v_sum for s in states]), counts, axis=0)
        e_w = np.repeat(np.array([s.w_sum for s in states]), counts, axis=0)
        e_sig = np.repeat([max(0.0, s.p[0][0]) ** 0.5 for s in states], counts)
        since = t[:, None] - e_t
        b = ex[:, :, 2]
        pos = ex[:, :, 0] + since * ex[:, :, 1] + (w_sums - e_w) - since * e_v - 0.5 * b * since**2
        vel = ex[:, :, 1] + (v_sums - e_v) - b * since
        self.n += n
        self.t_last = float(t[-1])
        self.v_sum = v_sums[-1].copy()
        self.w_sum = w_sums[-1].copy()
        return pos, vel, b, e_sig
