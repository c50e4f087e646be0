"""The takeoff monitor: filtered n_x, the raw and corrected predictions, and the events.

One driver: `Monitor` is fed samples as they come (one, or a slice of several), and the
batch evaluation of a whole recorded run (`predict_series`: campaigns, calibration, tests)
is the same driver fed the whole recording at once. The filter, the thrust-level hold, the
takeoff-possible detector and the deficit detector each exist once; judging starts when the
takeoff roll at takeoff thrust does (`dynamics.pilot.takeoff_roll_start_s`).

Filtering of n_x: a first-order low-pass with time constant tau (default 1 s) against
spool-up transients, gear bumps and turbulence, restarted from the measured value when
takeoff thrust is set with the brakes released (the step of n_x at brake release is not a
transient to smooth). Its lag is accounted for in the `energy` correction (the thrust level
is solved at the speed of one lag ago). The takeoff-possible event needs D <= 0 held for
`persistence_s` (default 0.5 s); X_TVV is the coordinate where that run of samples began.
n_x <= eps makes D infinite: never "possible" while decelerating.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any, ClassVar, Literal

import numpy as np
from numpy.typing import NDArray

from dynamics.air_data import TRACK_MIN_MPS, nx_along_mean_air, track_frame
from dynamics.energy_height import energy_height_m
from predictors.advisory import DeficitDetector, advisory_codes, past_v1, stop_point_m
from predictors.correction import (
    Constants,
    Distances,
    Samples,
    card_deviation,
    corrected_distances,
    engine_out_deviation,
    full_coefficients,
    has_climb_out,
    hold_last_valid,
    running_mean,
    thrust_level,
)
from predictors.energy import decision_point_m, distance_to_decision_point_m, runway_reserve_m
from predictors.nx_filter import NxFilter

Arr = NDArray[np.float64]

AIR_DATA_VALID_MPS = 15.0
"""Below this true airspeed the air data's wind (speed and direction) is not used, m/s."""


def not_judging_reason(active: bool, thrust_set: bool, brakes_released: bool) -> str:
    """Why the advisory says nothing (code 0), from the monitor's own conditions, an SI
    sentence: judging starts at takeoff thrust with the brakes released (active), advice
    needs an airspeed of AIR_DATA_VALID_MPS."""
    if active:
        return f"airspeed below {AIR_DATA_VALID_MPS:.0f} m/s"
    if not thrust_set:
        return "takeoff thrust not set"
    if not brakes_released:
        return "brakes not released"
    return "brakes just released, the roll settling"


GUST_PATH_M = 200.0
"""The air path (a few of the gusts' scale lengths near the ground, 44 m) the gust level is
estimated over before the monitor uses it, m."""


@dataclass(frozen=True)
class MonitorConfig:
    """How the monitor filters and which correction it applies."""

    correction: str = "energy"
    coefficients: dict[str, float] = field(default_factory=dict)
    filter_tau_s: float = 1.0
    persistence_s: float = 0.5
    air_speed: Literal["true", "mean_air"] = "mean_air"  # "true": the true airspeed, gusts in it
    climb_out: Literal["card", "fitted"] = "card"  # energy's airborne part (correction.py)
    # the mean wind: estimated online from the air data, or the reported one throughout (an
    # analysis setting: in the stand's scenarios the report is the true mean wind)
    mean_wind: Literal["estimated", "reported"] = "estimated"


class MeanWind:
    """The mean wind from the air data's wind at the aircraft (gusts in it): its mean over the
    air path flown since the air data are valid, each sample weighted by V dt.

    Gusts are frozen in the air mass and decorrelate over the distance flown through it, so a
    sample taken faster carries more new information; the mean wind is constant here.
    """

    def __init__(self, valid_above_mps: float = AIR_DATA_VALID_MPS) -> None:
        self.valid_above_mps = valid_above_mps
        self._t: float | None = None
        self._sum = [0.0, 0.0]
        self._sum_sq = 0.0  # the weighted sum of the squared wind, both axes
        self._weight = 0.0

    def update(
        self, t_s: float, v_tas_mps: float, along_mps: float, across_mps: float
    ) -> tuple[float, float] | None:
        """One sample of the air-data wind (runway axes, m/s); the mean so far, or None."""
        dt = 0.0 if self._t is None else t_s - self._t
        self._t = t_s
        if v_tas_mps >= self.valid_above_mps and math.isfinite(along_mps + across_mps):
            w = v_tas_mps * dt
            self._sum[0] += along_mps * w
            self._sum[1] += across_mps * w
            self._sum_sq += (along_mps * along_mps + across_mps * across_mps) * w
            self._weight += w
        if self._weight <= 0.0:
            return None
        return self._sum[0] / self._weight, self._sum[1] / self._weight

    def gust_sigma_mps(self) -> float:
        """The gusts' standard deviation per horizontal axis about the mean wind so far, m/s
        (0 until GUST_PATH_M of air path has been flown with valid air data)."""
        if self._weight < GUST_PATH_M:
            return 0.0
        mean_sq = (self._sum[0] ** 2 + self._sum[1] ** 2) / self._weight**2
        return math.sqrt(max(0.0, (self._sum_sq / self._weight - mean_sq) / 2.0))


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


@dataclass(frozen=True)
class AirMotion:
    """What the monitor needs beyond the along-track motion to reckon in the mean air mass:
    the lateral ground speed, the climb rate and the air-data wind (runway axes), m/s; and
    the specific force in runway axes, g (to project n_x on the velocity relative to the mean
    air rather than on the gusty air velocity; None in series of earlier versions); the mean
    wind as an estimator gives it, m/s (NaN until it has one; None: the monitor averages the
    air-data wind itself)."""

    vy_mps: Arr
    climb_mps: Arr
    wind_along_mps: Arr
    wind_across_mps: Arr
    f_along_g: Arr | None = None
    f_across_g: Arr | None = None
    f_up_g: Arr | None = None
    mean_wind_along_mps: Arr | None = None
    mean_wind_across_mps: Arr | None = None

    COLUMNS: ClassVar[tuple[str, ...]] = (
        "vy_mps",
        "climb_mps",
        "wind_along_mps",
        "wind_across_mps",
        "f_along_g",
        "f_across_g",
        "f_up_g",
    )
    """The recorded columns it is made of, in the order of its fields."""
    ESTIMATED_COLUMNS: ClassVar[tuple[str, ...]] = ("mean_wind_along_mps", "mean_wind_across_mps")
    """The columns an estimator adds (the mean wind), after the recorded ones."""

    @staticmethod
    def of(series: Mapping[str, Arr | None]) -> AirMotion | None:
        """The air motion columns of a recorded series, or None when it has none (a series
        of an earlier version, or a synthetic one: the true airspeed is used as it is)."""
        cols = [series.get(k) for k in (*AirMotion.COLUMNS, *AirMotion.ESTIMATED_COLUMNS)]
        arrs = [None if c is None else np.asarray(c, dtype=float) for c in cols]
        vy, climb, along, across, fa, fc, fu, ma, mc = arrs
        if vy is None or climb is None or along is None or across is None:
            return None
        return AirMotion(vy, climb, along, across, fa, fc, fu, ma, mc)


@dataclass
class Prediction:
    """The monitor's output over a whole run (arrays, per sample) and its events."""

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
    stop_margin_m: Arr  # ASDA end minus the predicted stop point (negative: a stop overruns)
    advisory: Arr  # advisory codes (predictors.advisory)
    past_v1: Arr  # 1 once the airspeed has reached V1 (the crew committed)
    x_tvv_m: float | None
    t_tvv_s: float | None
    possible_from_start: bool
    i_tvv: int | None
    samples: Samples  # the inputs as the monitor saw them (n_x filtered)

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


class Monitor:
    """The monitor of one takeoff, fed sample by sample or a slice at a time."""

    def __init__(self, c: Constants, cfg: MonitorConfig) -> None:
        self.c = c
        self.cfg = cfg
        self.filter = NxFilter(cfg.filter_tau_s)
        self.wind = MeanWind()
        self.t_thrust_set_s: float | None = None
        self.detector = TvvDetector(cfg.persistence_s)
        self.deficit = DeficitDetector(c.nx_expected)
        self._coef = full_coefficients(cfg.correction, cfg.coefficients)
        # the card's climb-outs where the energy correction flies them (constant per takeoff)
        self._card = cfg.correction == "energy" and cfg.climb_out == "card" and has_climb_out(c)
        self._engine_out = engine_out_deviation(self._coef, c) if self._card else None
        self._prev: tuple[float, float] | None = None  # (x, D) of the last judged sample
        self._tau0: float | None = None  # the thrust level held over from the last slice
        self._deviation = (0.0, 0.0)  # the thrust deviation's sum and count over earlier slices
        self._n = 0  # samples fed so far
        self._past_v1 = False  # the airspeed has reached V1 (in an earlier slice)
        self.i_tvv: int | None = None  # index of the sample where X_TVV was called
        self.samples: Samples | None = None  # the last slice's inputs as the monitor saw them
        self.last: dict[str, float] = {}

    def thrust_set(self, t_s: float) -> None:
        """Takeoff thrust is set with the brakes released: the monitor judges from here on;
        the filter restarts from the next measured value."""
        if self.t_thrust_set_s is None:
            self.t_thrust_set_s = t_s
            self.filter.restart()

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
        air: tuple[float, ...] | None = None,
    ) -> dict[str, float]:
        """One sample in; the present predictions out (SI; inf where unreachable). air: the
        lateral speed, the climb rate and the air-data wind along and across, m/s, and
        optionally the specific force along, across and up, g (AirMotion.COLUMNS)."""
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
            air=None if air is None else AirMotion(*(one(v) for v in air)),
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
        air: AirMotion | None = None,
    ) -> dict[str, Arr]:
        """Consecutive samples in (SI arrays), their predictions out, one array per column.

        The same numbers as feeding update() one sample at a time; the formulas run once per
        slice. With t_active_s, thrust_set() is called at the first sample at or after it.
        With `air` (the lateral and vertical speeds and the air-data wind) and the
        "mean_air" setting, the energy is reckoned with the speed relative to the mean air
        mass, the mean wind estimated so far (the true airspeed until there is one).
        """
        n = len(t_s)
        nx_f = np.empty(n)
        act = np.zeros(n)
        v = np.array(v_tas_mps, dtype=float)
        mean_air = air is not None and self.cfg.air_speed == "mean_air"
        e_cross = np.zeros(n) if mean_air else None
        gust = np.zeros(n) if mean_air else None
        lost = np.zeros(n)
        for i in range(n):
            t = float(t_s[i])
            if t_active_s is not None and self.t_thrust_set_s is None and t >= t_active_s - 1e-9:
                self.thrust_set(t)
            nx = float(nx_measured[i])
            speed = float(v[i])  # along the track in the mean air mass, once it is known
            if mean_air:
                assert air is not None and e_cross is not None
                w = self.wind.update(
                    t, v[i], float(air.wind_along_mps[i]), float(air.wind_across_mps[i])
                )
                assert gust is not None
                gust[i] = self.wind.gust_sigma_mps()
                if air.mean_wind_along_mps is not None and air.mean_wind_across_mps is not None:
                    ma, mc = float(air.mean_wind_along_mps[i]), float(air.mean_wind_across_mps[i])
                    w = (ma, mc) if math.isfinite(ma + mc) else None
                if w is None or self.cfg.mean_wind == "reported":
                    # the wind the card flew in, the tower's: until the air data give one (in
                    # a tailwind, or side-on to a crosswind, the pitot reads nothing at first)
                    w = self.c.reported_wind_mps
                if w is not None:
                    # the track's frame in the mean air mass: the speed along it (and up),
                    # and the motion across it (the crosswind's) as an energy offset; the
                    # energy rate per metre along the track is n_x |V| / V_track, n_x along
                    # the velocity relative to the mean air (not the gusty air velocity)
                    gs, vy, climb = float(vg_mps[i]), float(air.vy_mps[i]), float(air.climb_mps[i])
                    v_track, gain, across = track_frame(gs, vy, climb, *w)
                    speed = v_track
                    if v_track > TRACK_MIN_MPS:
                        if air.f_along_g is not None and air.f_across_g is not None:
                            assert air.f_up_g is not None
                            nx = nx_along_mean_air(
                                nx,
                                (
                                    float(air.f_along_g[i]),
                                    float(air.f_across_g[i]),
                                    float(air.f_up_g[i]),
                                ),
                                (
                                    gs - float(air.wind_along_mps[i]),
                                    vy - float(air.wind_across_mps[i]),
                                    climb,
                                ),
                                (gs - w[0], vy - w[1], climb),
                            )
                        nx *= gain
                        v[i] = v_track
                        e_cross[i] = energy_height_m(0.0, across)
            # a loss of thrust is looked for on the wheels once the speed along the track in
            # the mean air is valid (slower, in a crosswind, n_x per metre of track is
            # ill-conditioned), and until the airspeed reaches VR: from there the rotation's
            # drag drops n_x as fast as a failed engine would
            watch = (
                bool(on_ground[i] > 0.5)
                and speed >= AIR_DATA_VALID_MPS
                and float(v_tas_mps[i]) < self.c.vr_tas_mps
            )
            nx_f[i] = self.filter.update(t, nx, watch)
            lost[i] = 1.0 if self.filter.tracking else 0.0
            if self.t_thrust_set_s is not None and t >= self.t_thrust_set_s - 1e-9:
                act[i] = 1.0
        g = np.asarray(on_ground, dtype=float)
        smp = Samples(
            np.asarray(t_s, dtype=float),
            np.asarray(x_m, dtype=float),
            np.asarray(h_m, dtype=float),
            v,
            np.asarray(vg_mps, dtype=float),
            nx_f,
            g,
            self.cfg.filter_tau_s,
            ((np.asarray(gear_up) > 0.5) & (g < 0.5)).astype(float),
            e_cross,
            np.asarray(v_tas_mps, dtype=float),
            lost,
            gust,
        )
        return self.judge(smp, act)

    def judge(self, smp: Samples, act: Arr) -> dict[str, Arr]:
        """The predictions and events over filtered samples (act: 1 where judging), by column."""
        c = self.c
        n = len(smp.t_s)
        self.samples = smp
        raw = corrected_distances("raw", c, smp)
        held = deviation = None
        if self.cfg.correction == "energy":
            tau0, fresh = thrust_level(self._coef, c, smp)
            held = hold_last_valid(tau0, fresh, before=self._tau0)
            if self._card:
                dev, measured = card_deviation(self._coef, c, smp)
                deviation, self._deviation = running_mean(
                    dev, measured & (act > 0.5), smp.thrust_lost, self._deviation
                )
            if n:
                self._tau0 = float(held[-1])
        corr = corrected_distances(
            self.cfg.correction,
            c,
            smp,
            self._coef,
            held,
            deviation,
            self.cfg.climb_out,
            self._engine_out,
        )
        d_raw = distance_to_decision_point_m(raw.s_m, c.l_obs_m)
        d_corr = distance_to_decision_point_m(corr.s_m, c.l_obs_m)
        x = smp.x_m
        on_rw = x + np.maximum(d_corr, 0.0) <= c.runway_length_m
        possible = np.zeros(n)
        flags = np.zeros(n)
        # GO / NO-GO once the airspeed means something: at a standstill in gusts or a tailwind
        # the air data read the wind, not the aircraft's speed
        advise = act * (smp.v_tas_mps >= AIR_DATA_VALID_MPS)
        for i in range(n):
            if act[i] > 0.5:
                xp, dp = self._prev if self._prev is not None else (None, None)
                xi, di = float(x[i]), float(d_corr[i])
                if self.detector.update(float(smp.t_s[i]), xi, di, xp, dp, bool(on_rw[i])):
                    self.i_tvv = self._n + i
                self._prev = (xi, di)
            possible[i] = 1.0 if self.detector.x_tvv_m is not None else 0.0
            v, nxf = float(smp.v_tas_mps[i]), float(smp.nx_f[i])
            judging = advise[i] > 0.5 and smp.on_ground[i] > 0.5
            if self.deficit.update(float(smp.t_s[i]), v, nxf, smp.lag_s, judging):
                flags[i] = 1.0
        self._n += n
        l_res = runway_reserve_m(c.runway_length_m, x, d_corr)
        v_ind = smp.v_tas_mps if smp.v_indicated_mps is None else smp.v_indicated_mps
        committed = past_v1(v_ind, c.v1_tas_mps, self._past_v1)
        if n:
            self._past_v1 = bool(committed[-1])
        x_stop = stop_point_m(x, smp.vg_mps, c.braking_decel_mps2)
        out = {
            "t_s": smp.t_s,
            "nx_filtered": smp.nx_f,
            "s_raw_m": raw.s_m,
            "s_corr_m": corr.s_m,
            "d_raw_m": d_raw,
            "d_corr_m": d_corr,
            "x_dp_raw_m": decision_point_m(x, d_raw),
            "x_dp_corr_m": decision_point_m(x, d_corr),
            "l_res_raw_m": runway_reserve_m(c.runway_length_m, x, d_raw),
            "l_res_corr_m": l_res,
            "d_v1_raw_m": raw.d_v1_m,
            "d_v1_corr_m": corr.d_v1_m,
            "d_vr_raw_m": raw.d_vr_m,
            "d_vr_corr_m": corr.d_vr_m,
            "xg_v1_m": x + corr.d_v1_m,
            "xg_vr_m": x + corr.d_vr_m,
            "monitor_active": act,
            "possible": possible,
            "x_stop_pred_m": x_stop,
            "stop_margin_m": c.asda_end_m - x_stop,
            "advisory": advisory_codes(advise, ~committed, l_res, flags),
            "past_v1": committed.astype(float),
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

    def prediction(self, out: Mapping[str, Arr], smp: Samples) -> Prediction:
        """A whole run's output (one update_many or judge over all of it) as a Prediction."""
        return Prediction(
            t_s=out["t_s"],
            nx_f=out["nx_filtered"],
            raw=Distances(out["s_raw_m"], out["d_v1_raw_m"], out["d_vr_raw_m"]),
            corr=Distances(out["s_corr_m"], out["d_v1_corr_m"], out["d_vr_corr_m"]),
            d_raw_m=out["d_raw_m"],
            d_corr_m=out["d_corr_m"],
            x_dp_raw_m=out["x_dp_raw_m"],
            x_dp_corr_m=out["x_dp_corr_m"],
            l_res_raw_m=out["l_res_raw_m"],
            l_res_corr_m=out["l_res_corr_m"],
            xg_v1_m=out["xg_v1_m"],
            xg_vr_m=out["xg_vr_m"],
            active=out["monitor_active"],
            x_stop_m=out["x_stop_pred_m"],
            stop_margin_m=out["stop_margin_m"],
            advisory=out["advisory"],
            past_v1=out["past_v1"],
            x_tvv_m=self.detector.x_tvv_m,
            t_tvv_s=self.detector.t_tvv_s,
            possible_from_start=self.detector.possible_from_start,
            i_tvv=self.i_tvv,
            samples=smp,
        )


def predict_series(
    c: Constants,
    series: Mapping[str, Arr],
    nx_measured: Arr,
    t_active_s: float | None,
    cfg: MonitorConfig,
) -> Prediction:
    """The monitor over a whole recorded run (judging from t_active_s on; None: never)."""
    m = Monitor(c, cfg)
    out = m.update_many(
        series["t_s"],
        series["x_m"],
        series["h_cg_m"],
        series["tas_mps"],
        series["gs_mps"],
        nx_measured,
        series["wow_main"],
        (np.asarray(series["gear_pos"]) < 0.02).astype(float),
        t_active_s=t_active_s,
        air=AirMotion.of(series),
    )
    assert m.samples is not None
    return m.prediction(out, m.samples)


def judge_samples(c: Constants, cfg: MonitorConfig, smp: Samples, active: Arr) -> Prediction:
    """The monitor over inputs already filtered (a recorded run's `Prediction.samples`),
    judging where `active` is 1: how the calibration scores a correction on its runs."""
    m = Monitor(c, cfg)
    return m.prediction(m.judge(smp, active), smp)
