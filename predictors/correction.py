"""Corrections of the raw (constant-n_x) prediction, METHOD.md section 3.

Every correction returns, per sample, the corrected ground distance to the energy point
S (so D = S - L_obs) and the corrected ground distances to V1 and VR. They act where the
method says a correction can act: on S for the decision point (a factor on D itself would
never move its zero), on the whole distance for V1 and VR.

- ``raw``: constant n_x (the paper's formula), no correction.
- ``printed``: the paper's printed k = k1 sqrt(k0 V / V2) on S, D_V1, D_Vr. As printed k -> 0
  at rest and only the product k1 sqrt(k0) is identifiable.
- ``fixed``: the likely misprint fix k = k1 sqrt(k0 + V / V2).
- ``energy`` (this project's): n_x is predicted along the rest of the roll from a physics
  shape, n_x(V) = tau0 L(M) - mu - beta (V/V2)^2, with L(M) = 1 + l1 M + l2 M^2 the thrust
  lapse, mu the rolling friction and beta the drag-minus-lift-relief group; (V/V2)^2 makes
  it mass-free, since V2^2 is proportional to W/S. The thrust level tau0 = T0/W of this run is
  solved at each sample from the measured (filtered, lag-compensated) n_x. The energy path
  is integrated (Gauss-Legendre) over V to VR on the ground, then flown at
  n_air = n_x(VR) - delta - delta_t tau0: delta the airborne drop (induced drag after
  rotation, gear, the friction no longer there), delta_t tau0 the thrust lapse from VR to
  the climb-out speed, proportional to the thrust level. The shape coefficients (l1, l2,
  beta, delta, delta_t) are learnt by `app calibrate` on other runs; tau0 is never learnt,
  so the correction carries no run's own future.
  With `climb_out = "card"` (the default, where the takeoff data carry the card's climb-out)
  the roll is the card's n_x(V) and the air path the card's energy per ground metre, all
  engines and one out, both moved to this run by its thrust against the card's
  (`card_deviation`, averaged with `running_mean`); the shape then only maps that deviation
  to n_x (METHOD.md section 4).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from dynamics.energy_height import energy_height_m, required_energy_m
from dynamics.prediction_settings import CORRECTIONS, NEUTRAL_COEFFICIENTS
from dynamics.units import G0_MPS2
from predictors.energy import NX_EPS, ground_path_to_energy_m, kinematic_ground_distance_m

Arr = NDArray[np.float64]

_GL_X, _GL_W = np.polynomial.legendre.leggauss(16)


@dataclass(frozen=True)
class Constants:
    """What the predictor knows of this takeoff before the roll (SI, true airspeeds)."""

    v1_tas_mps: float
    vr_tas_mps: float
    v2_tas_mps: float
    h_obs_m: float
    l_obs_m: float
    runway_length_m: float
    sound_speed_mps: float
    asda_end_m: float = float(
        "inf"
    )  # end of the accelerate-stop distance available, from brake release
    braking_decel_mps2: float = 3.4  # mean braking deceleration on this surface (data card)
    # the card's climb-out (dynamics.takeoff_data.ClimbOut), speeds along the track:
    nx_expected: tuple[tuple[float, float], ...] = ()  # n_x(V) on the roll
    nx_expected_f: tuple[tuple[float, float], ...] = ()  # through the monitor's filter, by Vg
    air_expected: tuple[tuple[float, float], ...] = ()  # (E m, dE/dX) from VR on
    nx_expected_out_f: tuple[tuple[float, float], ...] = ()  # filtered, an engine out early
    # the reported mean wind (along, across; runway axes), m/s: the card flew in it, and the
    # monitor reckons with it until the air data are valid
    reported_wind_mps: tuple[float, float] | None = None
    air_expected_out: tuple[tuple[float, float], ...] = ()  # (E m, dE/dX), an engine out


@dataclass
class Samples:
    """Measured inputs, one entry per sample (arrays of equal length)."""

    t_s: Arr
    x_m: Arr
    h_m: Arr
    v_tas_mps: Arr
    vg_mps: Arr
    nx_f: Arr  # filtered measured n_x
    on_ground: Arr  # 1.0 on the wheels, 0.0 airborne
    lag_s: float  # filter lag (time constant), s
    clean: Arr | None = (
        None  # 1.0 airborne with the gear up: the measured n_x is the climb-out rate
    )
    e_cross_m: Arr | None = None  # kinetic energy across the track (crosswind), as a height
    v_indicated_mps: Arr | None = None  # the airspeed as the crew reads it (gusts in it), TAS
    thrust_lost: Arr | None = None  # 1.0 while the n_x filter tracks a loss of thrust
    gust_sigma_mps: Arr | None = None  # the gust level estimated so far, m/s (monitor.MeanWind)

    @property
    def headwind_mps(self) -> Arr:
        """Headwind estimate V - Vg (the along-runway wind component), m/s."""
        return self.v_tas_mps - self.vg_mps

    @property
    def e_offset_m(self) -> Arr | float:
        """The energy that is not along the track (the crosswind's), as a height, m."""
        return 0.0 if self.e_cross_m is None else self.e_cross_m


@dataclass
class Distances:
    """Corrected ground distances per sample, m (inf: unreachable at the present rate)."""

    s_m: Arr  # to the energy point
    d_v1_m: Arr
    d_vr_m: Arr


def _k_factor(kind: str, coef: dict[str, float], v: Arr, v2: float) -> Arr:
    k0, k1 = coef.get("k0", 1.0), coef.get("k1", 1.0)
    r = np.maximum(v, 0.0) / v2
    if kind == "printed":
        return k1 * np.sqrt(np.maximum(k0 * r, 0.0))
    return k1 * np.sqrt(np.maximum(k0 + r, 0.0))


def raw_distances(c: Constants, smp: Samples) -> Distances:
    """The paper's constant-n_x distances (ground, wind-converted)."""
    w = smp.headwind_mps
    n = smp.nx_f
    v = smp.v_tas_mps
    s = ground_path_to_energy_m(smp.h_m + smp.e_offset_m, v, n, c.h_obs_m, c.v2_tas_mps, w)
    d_v1 = kinematic_ground_distance_m(c.v1_tas_mps, v, n, w)
    d_vr = kinematic_ground_distance_m(c.vr_tas_mps, v, n, w)
    return Distances(np.atleast_1d(s), np.atleast_1d(d_v1), np.atleast_1d(d_vr))


def _lapse(coef: dict[str, float], v: Arr, a: float) -> Arr:
    m = v / a
    return 1.0 + coef["l1"] * m + coef["l2"] * m * m


def _nx_model(coef: dict[str, float], tau0: Arr, u: Arr, c: Constants) -> Arr:
    return (
        tau0 * _lapse(coef, u, c.sound_speed_mps)
        - coef["mu"]
        - coef["beta"] * (u / c.v2_tas_mps) ** 2
    )


def _integrate(nx_of: Callable[[Arr], Arr], v0: Arr, v1: float | Arr, w: Arr) -> tuple[Arr, Arr]:
    """(air path, ground distance) to accelerate from v0 to v1 (per sample, m/s) with n_x a
    function of the speed (per sample: rows), m."""
    v1a = np.broadcast_to(np.asarray(v1, dtype=float), v0.shape)
    lo = np.minimum(v0, v1a)
    span = np.maximum(v1a - v0, 0.0)
    u = lo[:, None] + span[:, None] * (_GL_X[None, :] + 1.0) / 2.0
    n = nx_of(u)
    bad = np.any(n <= NX_EPS, axis=1) & (span > 0)
    n = np.maximum(n, NX_EPS)
    wts = _GL_W[None, :] * span[:, None] / 2.0
    s_air = np.sum(wts * u / (G0_MPS2 * n), axis=1)
    s_gnd = np.sum(wts * (u - w[:, None]) / (G0_MPS2 * n), axis=1)
    s_air = np.where(bad, np.inf, s_air)
    s_gnd = np.where(bad, np.inf, s_gnd)
    return s_air, s_gnd


def _card_roll_nx(coef: dict[str, float], c: Constants, dev: Arr, u: Arr) -> Arr:
    """The n_x the card's roll shows at speeds u (rows: samples), its thrust level scaled by
    1 + dev (this run's deviation per sample), through the n_x model's thrust term."""
    prof = np.asarray(c.nx_expected)
    n_card = np.interp(u, prof[:, 0], prof[:, 1])
    tau_card = _solve_thrust_level(coef, c, u, n_card)
    return n_card + dev[:, None] * tau_card * _lapse(coef, u, c.sound_speed_mps)


def thrust_level(
    coef: dict[str, float], c: Constants, smp: Samples
) -> tuple[Arr, NDArray[np.bool_]]:
    """(tau0 = T0/W solved per sample from the measured n_x, mask of samples where it is valid).

    The filtered n_x describes the state one filter lag ago, so tau0 is solved at the speed
    of then. It is valid on the ground below VR; from rotation on the n_x carries the
    rotation and the air, and the last valid tau0 is held.
    """
    v_lag = lag_speed_mps(smp)
    tau0 = _solve_thrust_level(coef, c, v_lag, smp.nx_f)
    return tau0, (smp.on_ground > 0.5) & (smp.v_tas_mps < c.vr_tas_mps)


SHIFT_FROM_MPS = 15.0
"""The thrust against the card's is averaged from this speed on (below it the spool-up and, before the
mean wind is known, the gusts in the airspeed dominate), m/s."""


def lag_speed_mps(smp: Samples) -> Arr:
    """The speed the filtered n_x describes: one filter lag ago on the wheels (the speed
    itself in the air), m/s."""
    v = smp.v_tas_mps
    lagged = np.maximum(v - smp.lag_s * G0_MPS2 * np.maximum(smp.nx_f, 0.0), 0.0)
    return np.where(smp.on_ground > 0.5, lagged, v)


def _solve_thrust_level(coef: dict[str, float], c: Constants, v: Arr, n: Arr) -> Arr:
    """tau0 = T0/W that puts the n_x model through n at speed v (the model's inverse)."""
    lap = _lapse(coef, v, c.sound_speed_mps)
    return (n + coef["mu"] + coef["beta"] * (v / c.v2_tas_mps) ** 2) / np.maximum(lap, 1e-3)


def card_deviation(
    coef: dict[str, float], c: Constants, smp: Samples
) -> tuple[Arr, NDArray[np.bool_]]:
    """(This run's thrust relative to the card's, minus 1, per sample; mask of the samples
    where it is measured). Both thrust levels are solved through the n_x model at the speed
    the filtered n_x describes: this run's from its filtered n_x, the card's from its roll
    through the same filter at the same ground speed (in gusts the speed through the air
    jitters, the ground speed does not; the card flew the reported wind). Measured on the
    wheels from SHIFT_FROM_MPS of ground speed to the end of the card's roll (where it
    rotated: in a crosswind the speed along the track at rotation is below VR's true
    airspeed) and below VR."""
    prof = np.asarray(c.nx_expected_f)
    vg = smp.vg_mps
    v_lag = lag_speed_mps(smp)
    tau_run = _solve_thrust_level(coef, c, v_lag, smp.nx_f)
    tau_card = _solve_thrust_level(coef, c, v_lag, np.interp(vg, prof[:, 0], prof[:, 1]))
    dev = tau_run / np.maximum(tau_card, 1e-3) - 1.0
    on = (smp.on_ground > 0.5) & (vg >= SHIFT_FROM_MPS) & (vg < float(prof[-1, 0]))
    return dev, on & (smp.v_tas_mps < c.vr_tas_mps)


def engine_out_deviation(coef: dict[str, float], c: Constants) -> float:
    """The thrust deviation against the card's (minus, a fraction) that the card's climb-out
    with an engine out shows on its roll once the engine has run down: the median over the
    speeds both rolls share (-0.5 for a twin if nobody touched the live engine's lever)."""
    one, all_eng = np.asarray(c.nx_expected_out_f), np.asarray(c.nx_expected_f)
    vg = one[:, 0]  # both rolls by ground speed; the thrust level solved at it
    tau_out = _solve_thrust_level(coef, c, vg, one[:, 1])
    tau_all = _solve_thrust_level(coef, c, vg, np.interp(vg, all_eng[:, 0], all_eng[:, 1]))
    return min(float(np.median(tau_out / np.maximum(tau_all, 1e-3))) - 1.0, -0.05)


def running_mean(
    x: Arr,
    valid: NDArray[np.bool_],
    restart: Arr | None = None,
    carry: tuple[float, float] = (0.0, 0.0),
) -> tuple[Arr, tuple[float, float]]:
    """(The causal mean of x over the valid samples since the last restart, per sample; the
    sum and count to carry into the next slice). carry: those of earlier samples; a sample
    with no valid one before it in its stretch takes its own x."""
    n = len(x)
    rs = np.zeros(n, dtype=bool) if restart is None else np.asarray(restart) > 0.5
    xv = np.where(valid, x, 0.0)
    cs, cn = np.cumsum(xv), np.cumsum(valid.astype(float))
    last = np.maximum.accumulate(np.where(rs, np.arange(n), -1))
    before = np.maximum(last - 1, 0)
    fresh = last >= 0  # a restart earlier in this slice: its sums start there
    base_s = np.where(fresh, np.where(last > 0, cs[before], 0.0), -carry[0])
    base_n = np.where(fresh, np.where(last > 0, cn[before], 0.0), -carry[1])
    ss, nn = cs - base_s, cn - base_n
    mean = np.where(nn > 0, ss / np.maximum(nn, 1.0), x)
    out = (float(ss[-1]), float(nn[-1])) if n else carry
    return mean, out


def has_climb_out(c: Constants) -> bool:
    """True when the takeoff data carry the card's climb-out (its roll and its air path)."""
    return all((c.air_expected, c.air_expected_out, c.nx_expected_f, c.nx_expected_out_f))


def hold_last_valid(x: Arr, valid: NDArray[np.bool_], before: float | None = None) -> Arr:
    """Causal hold: each sample takes the latest valid value up to it (itself if valid);
    samples before the first valid one take `before` (a value held from earlier samples), or
    their own value when there is none."""
    idx = np.where(valid, np.arange(len(x)), -1)
    idx = np.maximum.accumulate(idx)
    return np.where(idx >= 0, x[np.maximum(idx, 0)], x if before is None else before)


def _fitted_air_rate(coef: dict[str, float], c: Constants, tau0: Arr, ee: Arr) -> Arr:
    """The fitted airborne n_x at energies ee past VR's (rows: samples, with their tau0).

    n_x drops after rotation (induced drag, friction gone, the gear) and the thrust lapses
    from VR to the climb-out speed (proportional to the thrust level). The drop grows with
    the energy gained since VR, from delta0 towards delta + delta_t tau0 over an energy scale
    e_scale: early in the air (in ground effect, still accelerating) n_x is closer to the
    ground value than in the settled climb. The gear comes up (positive rate + a delay) at
    an energy e_gear past VR, and its drag goes: a smooth step of delta_gear."""
    n_vr = _nx_model(coef, tau0, np.full_like(tau0, c.vr_tas_mps), c)
    d_inf = coef["delta"] + coef["delta_t"] * tau0
    e_s = max(coef["e_scale"], 1e-3)
    ramp = np.maximum(0.0, 1.0 - np.maximum(ee, 0.0) / e_s)
    drop = d_inf[:, None] - (d_inf[:, None] - coef["delta0"]) * ramp
    step = 0.5 * (1.0 + np.tanh((ee - coef["e_gear"]) / 5.0))
    return n_vr[:, None] - drop + coef["delta_gear"] * step


def gust_loss(coef: dict[str, float], smp: Samples) -> Arr:
    """The energy per ground metre the card's climb-out loses in gusts against calm air, per
    sample: gust_loss times the gust level estimated so far (m/s; monitor.MeanWind; none
    where the monitor reckons with the true airspeed, which estimates no gust level).

    The card's climb-outs are flown in calm air. In gusts the crew rotates early (the gusty
    airspeed reaches VR first) and the automation works against the gusts: the climb-out
    gains its energy over more ground (1-3 % more at sigma 2 m/s). The loss is taken in sigma:
    on the fitting runs the early bias grows faster (-2.8 m at 1 m/s, -17.5 m at 2 m/s at the
    comfortable procedure) and a loss in sigma^2 fits them better, but on the held-out cases
    it grows slower (-10.7 and -18.5 m at 105 t comfortable) and sigma^2 overshot there
    (+12.7 m in moderate gusts), sigma did not. The coefficient is fitted by `app calibrate`
    with the card's climb-out, and only that climb-out takes it; 0 in its neutral form."""
    if smp.gust_sigma_mps is None:
        return np.zeros(len(smp.t_s))
    return coef.get("gust_loss", 0.0) * smp.gust_sigma_mps


def _card_air_rate(c: Constants, dev: Arr, e_at: Arr, engine_out_dev: float) -> Arr:
    """The card's climb-outs, all engines and one out, interpolated at the thrust this run
    delivers against the card's (dev per sample; engine_out_dev: the deviation the card's
    engine-out roll shows): the energy per ground metre at energies e_at (rows: samples)."""
    lost = dev / engine_out_dev  # engines' worth of thrust missing
    all_eng, one_out = np.asarray(c.air_expected), np.asarray(c.air_expected_out)
    rate_all = np.interp(e_at, all_eng[:, 0], all_eng[:, 1])
    rate_out = np.interp(e_at, one_out[:, 0], one_out[:, 1])
    return rate_all + lost[:, None] * (rate_out - rate_all)


def energy_distances(
    c: Constants,
    smp: Samples,
    coef: dict[str, float],
    tau0_held: Arr | None = None,
    deviation_held: Arr | None = None,
    climb_out: str = "card",
    engine_out_dev: float | None = None,
) -> Distances:
    """This project's correction: integrate a physics-shaped n_x(V) over the roll, then the
    card's climb-out ("card", when the takeoff data have one) or the fitted drop ("fitted").
    tau0_held, deviation_held: the thrust level and the thrust against the card's, held
    over earlier samples; engine_out_dev: `engine_out_deviation`, computed here if None."""
    v = smp.v_tas_mps
    w = smp.headwind_mps
    tau0, fresh = thrust_level(coef, c, smp)
    tau0 = hold_last_valid(tau0, fresh) if tau0_held is None else tau0_held
    vr = c.vr_tas_mps
    before_vr = fresh
    card = climb_out == "card" and has_climb_out(c)
    if card and deviation_held is None:
        deviation_held = running_mean(*card_deviation(coef, c, smp), smp.thrust_lost)[0]
    if card and deviation_held is not None:
        dev = deviation_held

        def nx_of(u: Arr) -> Arr:  # the card's roll at this run's thrust
            return _card_roll_nx(coef, c, dev, u)
    else:

        def nx_of(u: Arr) -> Arr:  # the n_x model at this run's thrust level
            return _nx_model(coef, tau0[:, None], u, c)

    # ground part to VR (zero once past it), then the airborne part at n_air
    _, gnd_to_vr = _integrate(nx_of, v, vr, w)
    e_req = required_energy_m(c.h_obs_m, c.v2_tas_mps)
    e_now = energy_height_m(smp.h_m + smp.e_offset_m, v)
    e_vr = energy_height_m(np.zeros_like(v) + smp.e_offset_m, np.full_like(v, vr))
    e_from = np.where(before_vr, np.maximum(e_now, e_vr), e_now)
    rem = e_req - e_from
    span = np.maximum(rem, 0.0)
    ee = (e_from - e_vr)[:, None] + span[:, None] * (_GL_X[None, :] + 1.0) / 2.0
    wind_air = 1.0 - w / c.v2_tas_mps  # air path per ground metre near V2
    if card and deviation_held is not None:
        eod = engine_out_deviation(coef, c) if engine_out_dev is None else engine_out_dev
        n_path = _card_air_rate(c, deviation_held, ee + e_vr[:, None], eod) * wind_air[:, None]
        n_path = n_path - gust_loss(coef, smp)[:, None]  # fitted with the card's climb-out
    else:
        n_path = _fitted_air_rate(coef, c, tau0, ee)
    if smp.clean is not None:  # gear up in the air: the measured rate is the airborne one
        n_path = np.where(smp.clean[:, None] > 0.5, smp.nx_f[:, None], n_path)
    bad = np.any(n_path <= NX_EPS, axis=1) & (span > 0)
    ahead = np.sum(_GL_W[None, :] * span[:, None] / 2.0 / np.maximum(n_path, NX_EPS), axis=1)
    ahead = np.where(bad, np.inf, ahead)
    n_last = n_path[:, -1]
    behind = rem / np.maximum(np.abs(n_last), 0.05)  # energy already past E_req
    air = np.where(rem <= 0.0, behind, ahead) * wind_air
    s = np.where(before_vr, gnd_to_vr, 0.0) + air
    _, d_v1 = _integrate(nx_of, v, c.v1_tas_mps, w)
    _, d_vr = _integrate(nx_of, v, c.vr_tas_mps, w)
    return Distances(s, d_v1, d_vr)


def full_coefficients(kind: str, coef: dict[str, float] | None) -> dict[str, float]:
    """A correction's coefficients, its neutral values filled in; unknown names refused."""
    if kind not in CORRECTIONS:
        raise ValueError(f"correction {kind!r}; allowed: {', '.join(CORRECTIONS)}")
    unknown = set(coef or {}) - set(NEUTRAL_COEFFICIENTS[kind])
    if unknown:
        raise ValueError(
            f"prediction.coefficients: {', '.join(sorted(unknown))} not a coefficient of {kind!r}; "
            f"allowed: {', '.join(NEUTRAL_COEFFICIENTS[kind]) or 'none'}"
        )
    return {**NEUTRAL_COEFFICIENTS[kind], **(coef or {})}


def corrected_distances(
    kind: str,
    c: Constants,
    smp: Samples,
    coef: dict[str, float] | None = None,
    tau0_held: Arr | None = None,
    deviation_held: Arr | None = None,
    climb_out: str = "card",
    engine_out_dev: float | None = None,
) -> Distances:
    """Distances for a correction kind with its coefficients (defaults for missing ones); the
    energy correction's held thrust level and thrust deviation, its airborne part, and the
    engine-out deviation of its card (computed when None)."""
    co = full_coefficients(kind, coef)
    if kind == "energy":
        return energy_distances(c, smp, co, tau0_held, deviation_held, climb_out, engine_out_dev)
    raw = raw_distances(c, smp)
    if kind == "raw":
        return raw
    k = _k_factor(kind, co, smp.v_tas_mps, c.v2_tas_mps)
    return Distances(k * raw.s_m, k * raw.d_v1_m, k * raw.d_vr_m)
