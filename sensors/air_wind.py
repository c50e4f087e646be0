"""The mean wind estimated online from air data and the navigation's ground velocity, with the
air data's constant speed error identified on the way (no a-priori wind).

The air data measure the air velocity (runway axes) with a constant relative error: a* = k (a)
along, from the constant errors of the impact pressure, the static pressure and the temperature
(the dead-reckoning article's random constants). With a steady wind w, a = v_g - w, so

    a* = k v_g + m + z a* / u*^2,   m = -k w,

nearly a straight line in the ground speed v_g, which the takeoff roll sweeps from 15 m/s to
past VR: k and w are observable, where in the article's level flight at a held speed they are
not (z / u is what the impact-pressure transducer's zero offset does to the pitot's axial
airspeed u, z = Δq0 / ρ, and a* / u* its share along the runway: small beside the rest but for
the slowest samples). The line is fitted by weighted least squares with a prior on k (its grade's spread) and weak
ones on m and z, each sample weighted by what it carries: the air data's noise is independent
from sample to sample, gusts are frozen in the air and decorrelate over the distance flown
through it (`AirWind`); both levels are estimated from the data, so calm air fits the line
tightly and gusts lean on the prior. The ground velocity is passed
through the pitot line's nominal lag before it is compared, so the lag reads as no wind.

Across the runway the crosswind is the mean of v_g,y less the corrected a*_y over the same
path.
All sums are running ones, so the estimate of every sample is a few numpy operations and any
slicing of a run gives the same numbers to rounding.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from sensors.noise import FirstOrderLag

Arr = NDArray[np.float64]

VALID_ABOVE_MPS = 15.0
"""Below this measured airspeed the air data's direction and speed are not used, m/s."""
GUST_PATH_M = 50.0
"""The air path over which gusts decorrelate (about the gusts' scale length near the ground),
m: the residual's variance per metre weighted."""
RESIDUAL_FLOOR_MPS = 0.05
"""The least residual the fit assumes (the air data's noise after its lag), m/s."""
PRIOR_LEVEL_MPS = 1.0
"""The residual's level the fit starts from (light turbulence's gusts), m/s."""
PRIOR_PATH_M = 200.0
"""The air path flown before the residual's level is taken from the data, m (the monitor's own
gust estimate waits as long)."""
OFFSET_PRIOR_MPS = 30.0
"""The prior's spread of the line's offset m (a wind of this order), m/s."""


@dataclass(frozen=True)
class WindEstimate:
    """A slice of the estimator's outputs: the share of the measured air velocity that is
    left once the identified errors are taken off (the corrected airspeed over the measured
    one), the wind at the aircraft along and across (m/s, NaN where the air data are not
    valid), the mean wind along and across (m/s, NaN until they are), and the identified
    scale k."""

    ratio: Arr
    wind_along_mps: Arr
    wind_across_mps: Arr
    mean_along_mps: Arr
    mean_across_mps: Arr
    scale: Arr


def _products(x: Arr, y: Arr, w: Arr) -> Arr:
    """The weighted products of the regressors x (3 x N) with themselves (6 rows: 00, 01, 02,
    11, 12, 22), with y (3 rows) and y with itself (1 row): 10 x N."""
    g, one, u = x
    return np.stack(
        [
            w * g * g,
            w * g,
            w * g * u,
            w * one,
            w * u,
            w * u * u,
            w * g * y,
            w * y,
            w * u * y,
            w * y * y,
        ]
    )


def _solve(sums: Arr, prior: Arr, prior_rhs: Arr) -> Arr:
    """The regression's solution per sample from running product sums (10 x N): N x 3."""
    n = sums.shape[1]
    if n == 0:
        return np.zeros((0, 3))
    s00, s01, s02, s11, s12, s22, s0y, s1y, s2y, _ = sums
    info = np.empty((n, 3, 3))
    info[:, 0, 0], info[:, 0, 1], info[:, 0, 2] = s00, s01, s02
    info[:, 1, 0], info[:, 1, 1], info[:, 1, 2] = s01, s11, s12
    info[:, 2, 0], info[:, 2, 1], info[:, 2, 2] = s02, s12, s22
    rhs = np.stack([s0y, s1y, s2y], axis=-1) + prior_rhs
    return np.asarray(np.linalg.solve(info + prior, rhs[..., None])[..., 0])


WEAK_PRIOR = np.diag([1.0, 1.0 / OFFSET_PRIOR_MPS**2, 1e-4])
"""The prior of the residual's fit (scale within 1, offset within OFFSET_PRIOR_MPS, zero
within 100 m^2/s^2): the data alone, kept solvable."""


class AirWind:
    """The running fit of one run (`update` per slice).

    The fit's information follows what the residual about the line is made of: the air data's
    noise, falling as 1 / V (its level from the residual's first differences, the pitot lag's
    correlation taken out of the level though not out of the count), and gusts, correlated
    over GUST_PATH_M of air path (the rest of the residual's spread about the data's own line,
    once PRIOR_PATH_M has been flown). Every sample so far is counted at the present levels:
    in calm air by u^2 over the noise, in gusts by its air path over the gusts' variance and
    scale, the two blended by how far the present sample's gusts outweigh its noise.
    """

    def __init__(
        self, dt_s: float, lag_s: float, scale_sigma: float, zero_sigma_m2ps2: float
    ) -> None:
        self.dt_s = dt_s
        self.lag = FirstOrderLag(math.exp(-dt_s / lag_s) if lag_s > 0.0 else 0.0)
        # the prior: k = 1, m = 0, z = 0, each with its spread
        self.prior = np.diag(
            [
                1.0 / max(scale_sigma, 1e-4) ** 2,
                1.0 / OFFSET_PRIOR_MPS**2,
                1.0 / max(zero_sigma_m2ps2, 1e-3) ** 2,
            ]
        )
        self.prior_rhs = self.prior @ np.array([1.0, 0.0, 0.0])
        self.weak_rhs = WEAK_PRIOR @ np.array([1.0, 0.0, 0.0])
        # running sums: the noise's level (the path, the differences' squares times u^2, the
        # path over u^2), the products weighted by the path and by u^2, and across the path,
        # g_y, a_y and a_y / u^2 over it
        self.sums = np.zeros(27)
        self.last_wind: float | None = None  # the last valid sample's raw wind along

    def update(
        self, gs_mps: Arr, vy_mps: Arr, air_along_mps: Arr, air_across_mps: Arr, axial_mps: Arr
    ) -> WindEstimate:
        """One slice: the navigation's ground velocity along and across (m/s; while it coasts
        without satellite fixes the inertial unit carries it well enough to fit on), the
        measured air velocity along and across (runway axes, m/s) and the measured airspeed
        along the pitot's axis, whose errors the air velocity carries (m/s)."""
        n = len(gs_mps)
        g_lag = self.lag(np.stack([gs_mps, vy_mps], axis=-1)) if n else np.zeros((0, 2))
        ga, gc = g_lag[:, 0], g_lag[:, 1]
        a, ac = np.asarray(air_along_mps, dtype=float), np.asarray(air_across_mps, dtype=float)
        tas = np.asarray(axial_mps, dtype=float)
        ok = (tas >= VALID_ABOVE_MPS) & np.isfinite(a + ac)
        path = np.where(ok, tas * self.dt_s, 0.0)
        a0, ac0 = np.where(ok, a, 0.0), np.where(ok, ac, 0.0)
        inv2 = np.where(ok, 1.0 / np.maximum(tas, VALID_ABOVE_MPS) ** 2, 0.0)
        u = a0 * inv2  # the zero offset's shape along: z / u on the axial speed, its share along
        x = np.stack([ga, np.ones(n), u])
        # the noise: half the squared first difference of the raw wind between valid samples
        raw = np.where(ok, ga - a0, np.nan)
        prev = np.concatenate([[np.nan if self.last_wind is None else self.last_wind], raw[:-1]])
        step = raw - prev
        both = np.isfinite(step)
        half_sq = np.where(both, 0.5 * np.where(both, step, 0.0) ** 2, 0.0)
        if n:  # the slice's last sample's (None where it is not valid: no difference across)
            self.last_wind = float(raw[-1]) if ok[-1] else None
        # the noise of a pressure reading is V's over rho V: its square times u^2 is the level
        w_d = np.where(both, path, 0.0)
        tas2 = np.where(ok, tas * tas, 0.0)
        terms = np.concatenate(
            [
                np.stack([w_d, w_d * half_sq * tas2, path * inv2]),  # the noise's level
                _products(x, a0, path),  # the residual about the data's own line
                _products(x, a0, tas2),  # the calm air's information (over the noise)
                np.stack([path, path * gc, path * ac0, path * ac0 * inv2]),  # across
            ]
        )
        sums = self.sums[:, None] + np.cumsum(terms, axis=1)
        if n:
            self.sums = sums[:, -1].copy()
        ds, ps, ns, cs = sums[:3], sums[3:13], sums[13:23], sums[23:]
        th = _solve(ps, WEAK_PRIOR, self.weak_rhs)
        s00, s01, s02, s11, s12, s22, s0y, s1y, s2y, syy = ps
        k0, m0, z0 = th.T if n else (np.zeros(0),) * 3
        rss = (
            syy
            - 2.0 * (k0 * s0y + m0 * s1y + z0 * s2y)
            + k0 * k0 * s00
            + m0 * m0 * s11
            + z0 * z0 * s22
            + 2.0 * (k0 * m0 * s01 + k0 * z0 * s02 + m0 * z0 * s12)
        )
        has = s11 > 0.0
        # the residual's level: taken as gusty until PRIOR_PATH_M of air path has shown what it
        # is (a few calm samples at the start would otherwise outweigh all the rest)
        measured = s11 >= PRIOR_PATH_M
        level = np.where(
            measured, np.maximum(rss, 0.0) / np.where(measured, s11, 1.0), PRIOR_LEVEL_MPS**2
        )
        # the lag makes the noise correlated from sample to sample (pole p): half the squared
        # first difference is (1 - p) of its variance
        c = np.where(ds[0] > 0.0, ds[1] / np.where(ds[0] > 0.0, ds[0], 1.0), 0.0)
        c = c / (1.0 - self.lag.pole)  # noise^2 u^2, m^4/s^4
        c = np.maximum(c, RESIDUAL_FLOOR_MPS**2 * VALID_ABOVE_MPS**2)
        mean_noise = c * ds[2] / np.where(has, s11, 1.0)  # over the path flown
        gusts = np.maximum(level - mean_noise, 0.0)
        # the information of all samples so far at the present levels: in calm air each
        # sample's u^2 over the noise, in gusts each sample's air path over the gusts' variance
        # and scale; in between the two blended by how far the present sample's gusts (over
        # the path it covers) outweigh its noise, so that the fit moves smoothly between them
        r = gusts * GUST_PATH_M * np.maximum(tas, VALID_ABOVE_MPS) / (c * self.dt_s)
        calm = 1.0 / (1.0 + r)
        fs = calm * ns / c + (1.0 - calm) * ps / np.maximum(gusts * GUST_PATH_M, 1e-12)
        theta = _solve(fs, self.prior, self.prior_rhs)
        k = np.where(has, theta[:, 0], 1.0)
        m, z = theta[:, 1], theta[:, 2]
        mean_along = np.where(has, -m / k, np.nan)
        d = np.where(has, cs[0], 1.0)
        mean_across = np.where(has, (cs[1] - (cs[2] - z * cs[3]) / k) / d, np.nan)
        # the air velocity's share left once the identified errors are taken off
        ratio = (1.0 - z * inv2) / k
        # the wind at the aircraft where the air data are valid (NaN elsewhere: at a crawl, or
        # side-on to a crosswind, the pitot reads nothing to take a wind from)
        along = np.where(ok, ga - a * ratio, np.nan)
        across = np.where(ok, gc - ac * ratio, np.nan)
        return WindEstimate(ratio, along, across, mean_along, mean_across, k)
