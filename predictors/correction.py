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
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from dynamics.energy_height import energy_height_m, required_energy_m
from dynamics.scenario import CORRECTIONS, NEUTRAL_COEFFICIENTS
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
    nx_expected: tuple[tuple[float, float], ...] = ()  # the card's n_x(V_tas) on the roll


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


def _integrate(
    coef: dict[str, float], tau0: Arr, v0: Arr, v1: float | Arr, w: Arr, c: Constants
) -> tuple[Arr, Arr]:
    """(air path, ground distance) to accelerate from v0 to v1 under the n_x model, m."""
    v1a = np.broadcast_to(np.asarray(v1, dtype=float), v0.shape)
    lo = np.minimum(v0, v1a)
    span = np.maximum(v1a - v0, 0.0)
    u = lo[:, None] + span[:, None] * (_GL_X[None, :] + 1.0) / 2.0
    n = _nx_model(coef, tau0[:, None], u, c)
    bad = np.any(n <= NX_EPS, axis=1) & (span > 0)
    n = np.maximum(n, NX_EPS)
    wts = _GL_W[None, :] * span[:, None] / 2.0
    s_air = np.sum(wts * u / (G0_MPS2 * n), axis=1)
    s_gnd = np.sum(wts * (u - w[:, None]) / (G0_MPS2 * n), axis=1)
    s_air = np.where(bad, np.inf, s_air)
    s_gnd = np.where(bad, np.inf, s_gnd)
    return s_air, s_gnd


def thrust_level(
    coef: dict[str, float], c: Constants, smp: Samples
) -> tuple[Arr, NDArray[np.bool_]]:
    """(tau0 = T0/W solved per sample from the measured n_x, mask of samples where it is valid).

    The filtered n_x describes the state one filter lag ago, so tau0 is solved at the speed
    of then. It is valid on the ground below VR; from rotation on the n_x carries the
    rotation and the air, and the last valid tau0 is held.
    """
    v = smp.v_tas_mps
    n = smp.nx_f
    g = smp.on_ground > 0.5
    v_lag = np.where(g, np.maximum(v - smp.lag_s * G0_MPS2 * np.maximum(n, 0.0), 0.0), v)
    lap = _lapse(coef, v_lag, c.sound_speed_mps)
    tau0 = (n + coef["mu"] + coef["beta"] * (v_lag / c.v2_tas_mps) ** 2) / np.maximum(lap, 1e-3)
    return tau0, g & (v < c.vr_tas_mps)


def hold_last_valid(x: Arr, valid: NDArray[np.bool_], before: float | None = None) -> Arr:
    """Causal hold: each sample takes the latest valid value up to it (itself if valid);
    samples before the first valid one take `before` (a value held from earlier samples), or
    their own value when there is none."""
    idx = np.where(valid, np.arange(len(x)), -1)
    idx = np.maximum.accumulate(idx)
    return np.where(idx >= 0, x[np.maximum(idx, 0)], x if before is None else before)


def energy_distances(
    c: Constants, smp: Samples, coef: dict[str, float], tau0_held: Arr | None = None
) -> Distances:
    """This project's correction: integrate a physics-shaped n_x(V) over the rest of the path."""
    v = smp.v_tas_mps
    w = smp.headwind_mps
    tau0, fresh = thrust_level(coef, c, smp)
    tau0 = hold_last_valid(tau0, fresh) if tau0_held is None else tau0_held
    vr = c.vr_tas_mps
    before_vr = fresh
    # ground part to VR (zero once past it), then the airborne part at n_air
    _, gnd_to_vr = _integrate(coef, tau0, v, vr, w, c)
    # airborne: n_x drops after rotation (induced drag, friction gone, the gear) and the
    # thrust lapses from VR to the climb-out speed (proportional to the thrust level). The
    # drop grows with the energy gained since VR, e, from delta0 towards
    # delta + delta_t tau0 over an energy scale e_scale: early in the air (in ground effect,
    # still accelerating) n_x is closer to the ground value than in the settled climb.
    n_vr = _nx_model(coef, tau0, np.full_like(v, vr), c)
    d_inf = coef["delta"] + coef["delta_t"] * tau0
    d_0 = coef["delta0"]
    e_s = max(coef["e_scale"], 1e-3)
    e_req = required_energy_m(c.h_obs_m, c.v2_tas_mps)
    e_now = energy_height_m(smp.h_m + smp.e_offset_m, v)
    e_vr = energy_height_m(np.zeros_like(v) + smp.e_offset_m, np.full_like(v, vr))
    e_from = np.where(before_vr, np.maximum(e_now, e_vr), e_now)
    rem = e_req - e_from
    span = np.maximum(rem, 0.0)
    ee = (e_from - e_vr)[:, None] + span[:, None] * (_GL_X[None, :] + 1.0) / 2.0
    drop = d_inf[:, None] - (d_inf[:, None] - d_0) * np.maximum(
        0.0, 1.0 - np.maximum(ee, 0.0) / e_s
    )
    # the gear comes up (the procedure: positive rate + a delay) at an energy e_gear past VR,
    # and its drag goes: a smooth step of delta_gear
    step = 0.5 * (1.0 + np.tanh((ee - coef["e_gear"]) / 5.0))
    drop = drop - coef["delta_gear"] * step
    n_path = n_vr[:, None] - drop
    if smp.clean is not None:  # gear up in the air: the measured rate is the airborne one
        n_path = np.where(smp.clean[:, None] > 0.5, smp.nx_f[:, None], n_path)
    bad = np.any(n_path <= NX_EPS, axis=1) & (span > 0)
    ahead = np.sum(_GL_W[None, :] * span[:, None] / 2.0 / np.maximum(n_path, NX_EPS), axis=1)
    ahead = np.where(bad, np.inf, ahead)
    n_last = n_path[:, -1]
    wind_air = 1.0 - w / c.v2_tas_mps
    behind = rem / np.maximum(np.abs(n_last), 0.05)  # energy already past E_req
    air = np.where(rem <= 0.0, behind, ahead) * wind_air
    s = np.where(before_vr, gnd_to_vr, 0.0) + air
    _, d_v1 = _integrate(coef, tau0, v, c.v1_tas_mps, w, c)
    _, d_vr = _integrate(coef, tau0, v, c.vr_tas_mps, w, c)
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
) -> Distances:
    """Distances for a correction kind with its coefficients (defaults for missing ones)."""
    co = full_coefficients(kind, coef)
    if kind == "energy":
        return energy_distances(c, smp, co, tau0_held)
    raw = raw_distances(c, smp)
    if kind == "raw":
        return raw
    k = _k_factor(kind, co, smp.v_tas_mps, c.v2_tas_mps)
    return Distances(k * raw.s_m, k * raw.d_v1_m, k * raw.d_vr_m)
