"""The takeoff monitor: filtered n_x, the raw and corrected predictions, and the events.

One set of formulas, two drivers: `predict_series` evaluates a whole recorded run at once
(campaigns, calibration, tests); `StreamingPredictor` is fed sample by sample (the browser
stand). Both use the same causal filter and event logic, and give the same numbers.

Filtering of n_x: a first-order low-pass with time constant tau (default 0.5 s) against
spool-up transients, gear bumps and turbulence. Its lag is accounted for in the `energy`
correction (the thrust level is solved at the speed of one lag ago). The takeoff-possible
event needs D <= 0 held for `persistence_s` (default 0.5 s); X_TVV is the coordinate where
that run of samples began. n_x <= eps makes D infinite: never "possible" while decelerating.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import NDArray

from predictors.advisory import DeficitDetector, advisory_codes, stop_point_m
from predictors.correction import (
    Constants,
    Distances,
    Samples,
    corrected_distances,
    full_coefficients,
    thrust_level,
)

Arr = NDArray[np.float64]


@dataclass(frozen=True)
class MonitorConfig:
    """How the monitor filters and which correction it applies."""

    correction: str = "energy"
    coefficients: dict[str, float] = field(default_factory=dict)
    filter_tau_s: float = 0.5
    persistence_s: float = 0.5


def lowpass(x: Arr, t: Arr, tau_s: float, y0: float | None = None) -> Arr:
    """First-order causal low-pass of x sampled at times t (exact for a piecewise-constant input)."""
    y = np.empty_like(x)
    prev = x[0] if y0 is None else y0
    t_prev = t[0]
    for i in range(len(x)):
        a = 1.0 - math.exp(-(t[i] - t_prev) / tau_s) if tau_s > 0 else 1.0
        prev = prev + a * (x[i] - prev)
        y[i] = prev
        t_prev = t[i]
    return y


class TvvDetector:
    """The takeoff-possible event: D <= 0 held for a persistence time."""

    def __init__(self, persistence_s: float) -> None:
        self.persistence_s = persistence_s
        self.run_start: tuple[float, float] | None = None  # (t, x) where D first went <= 0
        self.x_tvv_m: float | None = None
        self.t_tvv_s: float | None = None
        self.possible_from_start = False
        self._first = True
        self._from_start = False

    def update(
        self,
        t_s: float,
        x_m: float,
        d_m: float,
        x_prev: float | None,
        d_prev: float | None,
        on_runway: bool = True,
    ) -> bool:
        """Feed one sample (after thrust set); True when the event fires on this sample.

        The point must lie on the runway (L_res >= 0): a decision point past the runway end
        is reached in the air, and then the energy comes after the obstacle.
        """
        first = self._first
        self._first = False
        if self.x_tvv_m is not None:
            return False
        if not d_m <= 0.0 or not on_runway:  # also catches NaN and +inf
            self.run_start = None
            return False
        if self.run_start is None:
            x0 = x_m
            if x_prev is not None and d_prev is not None and math.isfinite(d_prev) and d_prev > 0.0:
                f = d_prev / (d_prev - d_m)  # D linear between samples: where it crossed zero
                x0 = x_prev + f * (x_m - x_prev)
            self.run_start = (t_s, x0)
            self._from_start = first
        if t_s - self.run_start[0] >= self.persistence_s - 1e-9:
            self.t_tvv_s, self.x_tvv_m = self.run_start
            self.possible_from_start = self._from_start
            return True
        return False


@dataclass
class Prediction:
    """The monitor's output per sample (arrays) and its events."""

    t_s: Arr
    nx_f: Arr
    raw: Distances
    corr: Distances
    d_raw_m: Arr
    d_corr_m: Arr
    x_dp_raw_m: Arr
    x_dp_corr_m: Arr
    l_res_raw_m: Arr
    l_res_corr_m: Arr
    xg_v1_m: Arr
    xg_vr_m: Arr
    active: Arr  # 1 from thrust set on
    x_stop_m: Arr  # where a reject now would stop
    advisory: Arr  # advisory codes (predictors.advisory)
    x_tvv_m: float | None
    t_tvv_s: float | None
    possible_from_start: bool
    i_tvv: int | None

    def columns(self) -> dict[str, Arr]:
        """Time-series columns (SI) to record beside the run's own."""
        return {
            "nx_filtered": self.nx_f,
            "s_raw_m": self.raw.s_m,
            "s_corr_m": self.corr.s_m,
            "d_raw_m": self.d_raw_m,
            "d_corr_m": self.d_corr_m,
            "x_dp_raw_m": self.x_dp_raw_m,
            "x_dp_corr_m": self.x_dp_corr_m,
            "l_res_raw_m": self.l_res_raw_m,
            "l_res_corr_m": self.l_res_corr_m,
            "d_v1_raw_m": self.raw.d_v1_m,
            "d_v1_corr_m": self.corr.d_v1_m,
            "d_vr_raw_m": self.raw.d_vr_m,
            "d_vr_corr_m": self.corr.d_vr_m,
            "xg_v1_m": self.xg_v1_m,
            "xg_vr_m": self.xg_vr_m,
            "monitor_active": self.active,
            "x_stop_pred_m": self.x_stop_m,
            "stop_margin_m": self.stop_margin_m,
            "advisory": self.advisory,
        }

    @property
    def stop_margin_m(self) -> Arr:
        """ASDA end minus the predicted stop point, m (negative: a reject now overruns)."""
        return self._asda_end_m - self.x_stop_m

    _asda_end_m: float = float("inf")


def make_samples(
    series: dict[str, Arr], nx_measured: Arr, tau_s: float, t_active_s: float = -math.inf
) -> Samples:
    """Monitor inputs from a recorded series and the measured n_x.

    The filter restarts from the measured value at t_active_s (takeoff thrust set with the
    brakes released): the step of n_x at brake release is not a transient to smooth.
    """
    t = np.asarray(series["t_s"], dtype=float)
    nxm = np.asarray(nx_measured, dtype=float)
    i0 = int(np.searchsorted(t, t_active_s - 1e-9)) if math.isfinite(t_active_s) else 0
    nx_f = lowpass(nxm, t, tau_s)
    if 0 < i0 < len(t):
        nx_f[i0:] = lowpass(nxm[i0:], t[i0:], tau_s)
    return Samples(
        t_s=t,
        x_m=np.asarray(series["x_m"], dtype=float),
        h_m=np.asarray(series["h_cg_m"], dtype=float),
        v_tas_mps=np.asarray(series["tas_mps"], dtype=float),
        vg_mps=np.asarray(series["gs_mps"], dtype=float),
        nx_f=nx_f,
        on_ground=np.asarray(series["wow_main"], dtype=float),
        lag_s=tau_s,
        clean=(
            (np.asarray(series["wow_main"]) < 0.5) & (np.asarray(series["gear_pos"]) < 0.02)
        ).astype(float),
    )


def predict_series(
    c: Constants,
    series: dict[str, Arr],
    nx_measured: Arr,
    t_active_s: float,
    cfg: MonitorConfig,
) -> Prediction:
    """Evaluate the monitor over a whole recorded run, judging from t_active_s on."""
    smp = make_samples(series, nx_measured, cfg.filter_tau_s, t_active_s)
    return _evaluate(c, smp, t_active_s, cfg)


def _evaluate(c: Constants, smp: Samples, t_thrust_set_s: float, cfg: MonitorConfig) -> Prediction:
    raw = corrected_distances("raw", c, smp)
    corr = corrected_distances(cfg.correction, c, smp, cfg.coefficients)
    d_raw = raw.s_m - c.l_obs_m
    d_corr = corr.s_m - c.l_obs_m
    active = (smp.t_s >= t_thrust_set_s - 1e-9).astype(float)
    det = TvvDetector(cfg.persistence_s)
    i_tvv = None
    xp = dp = None
    for i in range(len(smp.t_s)):
        if active[i] < 0.5:
            continue
        on_rw = bool(smp.x_m[i] + max(float(d_corr[i]), 0.0) <= c.runway_length_m)
        if det.update(float(smp.t_s[i]), float(smp.x_m[i]), float(d_corr[i]), xp, dp, on_rw):
            i_tvv = i
        xp, dp = float(smp.x_m[i]), float(d_corr[i])
    x = smp.x_m
    l_res_corr = c.runway_length_m - x - d_corr
    dd = DeficitDetector(c.nx_expected)
    deficit = np.array(
        [
            1.0
            if dd.update(
                float(smp.t_s[i]),
                float(smp.v_tas_mps[i]),
                float(smp.nx_f[i]),
                smp.lag_s,
                bool(active[i] > 0.5 and smp.on_ground[i] > 0.5),
            )
            else 0.0
            for i in range(len(x))
        ]
    )
    pred = Prediction(
        t_s=smp.t_s,
        nx_f=smp.nx_f,
        raw=raw,
        corr=corr,
        d_raw_m=d_raw,
        d_corr_m=d_corr,
        x_dp_raw_m=x + d_raw,
        x_dp_corr_m=x + d_corr,
        l_res_raw_m=c.runway_length_m - x - d_raw,
        l_res_corr_m=l_res_corr,
        xg_v1_m=x + corr.d_v1_m,
        xg_vr_m=x + corr.d_vr_m,
        active=active,
        x_stop_m=stop_point_m(x, smp.vg_mps, c.braking_decel_mps2),
        advisory=advisory_codes(active, smp.v_tas_mps, c.v1_tas_mps, l_res_corr, deficit),
        x_tvv_m=det.x_tvv_m,
        t_tvv_s=det.t_tvv_s,
        possible_from_start=det.possible_from_start,
        i_tvv=i_tvv,
    )
    pred._asda_end_m = c.asda_end_m
    return pred


class StreamingPredictor:
    """The monitor fed one sample at a time (the live indicator)."""

    def __init__(self, c: Constants, cfg: MonitorConfig) -> None:
        self.c = c
        self.cfg = cfg
        self._y: float | None = None
        self._t_prev: float | None = None
        self.t_thrust_set_s: float | None = None
        self.detector = TvvDetector(cfg.persistence_s)
        self._prev: tuple[float, float] | None = None
        self._tau0: float | None = None
        self._coef = full_coefficients(cfg.correction, cfg.coefficients)
        self.deficit = DeficitDetector(c.nx_expected)
        self.last: dict[str, float] = {}

    def thrust_set(self, t_s: float) -> None:
        """Takeoff thrust is set with the brakes released: the monitor judges from here on.

        The filter restarts from the next measured value, as the batch driver does.
        """
        if self.t_thrust_set_s is None:
            self.t_thrust_set_s = t_s
            self._y = None

    def update(
        self,
        t_s: float,
        x_m: float,
        h_m: float,
        v_tas_mps: float,
        vg_mps: float,
        nx_measured: float,
        on_ground: bool,
        gear_up: bool = False,
    ) -> dict[str, float]:
        """One sample in; the present predictions out (SI; inf where unreachable)."""
        one = lambda v: np.array([v], dtype=float)  # noqa: E731
        self.update_many(
            one(t_s),
            one(x_m),
            one(h_m),
            one(v_tas_mps),
            one(vg_mps),
            one(nx_measured),
            one(1.0 if on_ground else 0.0),
            one(1.0 if gear_up else 0.0),
        )
        return self.last

    def update_many(
        self,
        t_s: Arr,
        x_m: Arr,
        h_m: Arr,
        v_tas_mps: Arr,
        vg_mps: Arr,
        nx_measured: Arr,
        on_ground: Arr,
        gear_up: Arr,
        t_active_s: float | None = None,
    ) -> dict[str, Arr]:
        """Several consecutive samples in (SI arrays), their predictions out, sample by sample.

        The same numbers as feeding update() one sample at a time; the formulas run once per
        slice. With t_active_s, thrust_set() is called at the first sample at or after it.
        """
        n = len(t_s)
        nx_f = np.empty(n)
        act = np.zeros(n)
        tau = self.cfg.filter_tau_s
        for i in range(n):
            t = float(t_s[i])
            if t_active_s is not None and self.t_thrust_set_s is None and t >= t_active_s - 1e-9:
                self.thrust_set(t)
            m = float(nx_measured[i])
            if self._y is None or self._t_prev is None:
                self._y = m
            else:
                a = 1.0 - math.exp(-(t - self._t_prev) / tau) if tau > 0 else 1.0
                self._y = self._y + a * (m - self._y)
            self._t_prev = t
            nx_f[i] = self._y
            act[i] = (
                1.0 if self.t_thrust_set_s is not None and t >= self.t_thrust_set_s - 1e-9 else 0.0
            )
        g = np.asarray(on_ground, dtype=float)
        smp = Samples(
            np.asarray(t_s, dtype=float),
            np.asarray(x_m, dtype=float),
            np.asarray(h_m, dtype=float),
            np.asarray(v_tas_mps, dtype=float),
            np.asarray(vg_mps, dtype=float),
            nx_f,
            g,
            tau,
            ((np.asarray(gear_up) > 0.5) & (g < 0.5)).astype(float),
        )
        raw = corrected_distances("raw", self.c, smp)
        held = None
        if self.cfg.correction == "energy":
            tau0, fresh = thrust_level(self._coef, self.c, smp)
            carry = self._tau0 if self._tau0 is not None else float(tau0[0])
            idx = np.maximum.accumulate(np.where(fresh, np.arange(n), -1))
            held = np.where(idx >= 0, tau0[np.maximum(idx, 0)], carry)
            self._tau0 = float(held[-1])
        corr = corrected_distances(self.cfg.correction, self.c, smp, self._coef, held)
        d_corr = corr.s_m - self.c.l_obs_m
        d_raw = raw.s_m - self.c.l_obs_m
        x = smp.x_m
        on_rw = x + np.maximum(d_corr, 0.0) <= self.c.runway_length_m
        possible = np.zeros(n)
        flags = np.zeros(n)
        for i in range(n):
            if act[i] > 0.5:
                xp, dp = self._prev if self._prev is not None else (None, None)
                self.detector.update(
                    float(t_s[i]), float(x[i]), float(d_corr[i]), xp, dp, bool(on_rw[i])
                )
                self._prev = (float(x[i]), float(d_corr[i]))
            possible[i] = 1.0 if self.detector.x_tvv_m is not None else 0.0
            flags[i] = (
                1.0
                if self.deficit.update(
                    float(t_s[i]),
                    float(smp.v_tas_mps[i]),
                    float(nx_f[i]),
                    tau,
                    act[i] > 0.5 and g[i] > 0.5,
                )
                else 0.0
            )
        l_res = self.c.runway_length_m - x - d_corr
        x_stop = stop_point_m(x, smp.vg_mps, self.c.braking_decel_mps2)
        out = {
            "t_s": smp.t_s,
            "nx_filtered": nx_f,
            "d_raw_m": d_raw,
            "d_corr_m": d_corr,
            "x_dp_corr_m": x + d_corr,
            "l_res_corr_m": l_res,
            "l_res_raw_m": self.c.runway_length_m - x - d_raw,
            "d_v1_corr_m": corr.d_v1_m,
            "d_vr_corr_m": corr.d_vr_m,
            "xg_v1_m": x + corr.d_v1_m,
            "xg_vr_m": x + corr.d_vr_m,
            "possible": possible,
            "x_stop_pred_m": x_stop,
            "stop_margin_m": self.c.asda_end_m - x_stop,
            "advisory": advisory_codes(act, smp.v_tas_mps, self.c.v1_tas_mps, l_res, flags),
        }
        if n:
            self.last = {k: float(v[-1]) for k, v in out.items()}
        return out

    def events(self) -> dict[str, Any]:
        """The takeoff-possible event so far."""
        return {
            "x_tvv_m": self.detector.x_tvv_m,
            "t_tvv_s": self.detector.t_tvv_s,
            "possible_from_start": self.detector.possible_from_start,
        }
