"""Air data from a pitot-static system: true and calibrated airspeed, and the flow angles, in the
error terms of the journal's dead-reckoning article (Kikin, Trudy MIEA 27, 2019).

The article's measurement model: the dynamic (impact) pressure, the static pressure and the air
temperature are each measured with an error that is a random constant over the interval
(q* = q + Δq, p* = p + Δp, T* = T + ΔT), and the speed is computed from them (V* from q* and
ρ* = p*/(R T*)). Here the speed comes from the compressible pitot formula an air-data computer
uses (at the takeoff's Mach 0.1-0.3 the article's incompressible V = sqrt(2q/ρ) reads up to
0.7 % high), and three things are added that a real system has: the transducer's zero offset
and white noise on the impact pressure, the pneumatic lag of the pitot line (first order), and
the angle-of-attack and sideslip vanes' bias and noise.

Grades (`AIR_DATA_GRADES`): `ideal` passes the truth through; `adc` an air-data computer after
its position-error calibration (figures chosen, said so beside each); `article` the article's
ranges (±5 % on q, p and T), a worst case for cruise that no certified system approaches.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from sensors.noise import FirstOrderLag

Arr = NDArray[np.float64]

R_AIR_JKGK = 287.05287
"""The specific gas constant of dry air (the ISA's), J/(kg K)."""
GAMMA_AIR = 1.4
"""The ratio of specific heats of air."""
P0_PA = 101325.0
"""Sea-level static pressure of the ISA, the reference of calibrated airspeed, Pa."""
A0_MPS = math.sqrt(GAMMA_AIR * R_AIR_JKGK * 288.15)
"""Sea-level speed of sound of the ISA, m/s."""


@dataclass(frozen=True)
class AirDataFigures:
    """A grade of air data: each error drawn uniform within ± the figure, once per run (the
    article's random constants), except the noise (white, per √Hz)."""

    name: str
    source: str
    dq_rel: float
    """Impact pressure's relative error, ± (the article's Δq / q)."""
    dp_rel: float
    """Static pressure's relative error, ± (the article's Δp / p)."""
    dt_rel: float
    """Air temperature's relative error, ± (the article's ΔT / T)."""
    zero_pa: float
    """Impact-pressure transducer's zero offset, ± Pa."""
    noise_pa_rthz: float
    """Impact pressure's white noise density, Pa/√Hz."""
    lag_s: float
    """Pitot line's nominal first-order lag, s (what the estimator is told)."""
    lag_tol: float
    """The unit's lag within ± this fraction of the nominal."""
    vane_bias_deg: float
    """Angle-of-attack and sideslip vanes' bias, ± deg each."""
    vane_noise_deg_rthz: float
    """The vanes' white noise density, deg/√Hz."""

    @property
    def ideal(self) -> bool:
        """True when the grade passes the truth through."""
        return self.name == "ideal"

    @property
    def speed_scale_sigma(self) -> float:
        """The standard deviation of the true airspeed's relative error these constant errors
        make (V ∝ sqrt(q T / p) at low Mach; uniform draws), a fraction."""
        half = 0.5 * math.sqrt(self.dq_rel**2 + self.dp_rel**2 + self.dt_rel**2)
        return half / math.sqrt(3.0)

    def noise_sigma_mps(self, v_mps: float, rho_kgm3: float, dt_s: float) -> float:
        """The airspeed noise the impact pressure's noise makes at speed v and sample interval
        dt, before the pitot lag, m/s (dV = dq / (rho V))."""
        return self.noise_pa_rthz / math.sqrt(2.0 * dt_s) / (rho_kgm3 * max(v_mps, 1.0))


IDEAL_AIR_DATA = AirDataFigures(
    "ideal",
    "the model's truth (the pitot's axial airspeed, the true angles)",
    0,
    0,
    0,
    0,
    0,
    0,
    0,
    0,
    0,
)
ADC = AirDataFigures(
    "adc",
    "an air-data computer after its position-error calibration (figures chosen: CS 25.1323 "
    "asks 3 % or 5 kt before calibration; flight-test calibrations leave a few tenths of a "
    "percent)",
    dq_rel=0.005,  # chosen: residual position error and transducer scale
    dp_rel=0.0005,  # chosen: a 0.05 % static transducer (±50 Pa at sea level)
    dt_rel=0.0017,  # chosen: ±0.5 K on 288 K
    zero_pa=5.0,  # chosen
    noise_pa_rthz=1.0,  # chosen
    lag_s=0.1,  # chosen: a short pitot line
    lag_tol=0.1,  # chosen: the line's lag measured on the ground, as flight test does
    vane_bias_deg=0.25,  # chosen: vanes after their in-flight calibration
    vane_noise_deg_rthz=0.05,  # chosen
)
ARTICLE = AirDataFigures(
    "article",
    "the dead-reckoning article's ranges: Δq, Δp, ΔT each within ±5 % (Kikin 2019, "
    "section 4 of its problem statement); the rest as adc",
    dq_rel=0.05,
    dp_rel=0.05,
    dt_rel=0.05,
    zero_pa=5.0,
    noise_pa_rthz=1.0,
    lag_s=0.1,
    lag_tol=0.3,
    vane_bias_deg=0.5,
    vane_noise_deg_rthz=0.05,
)
AIR_DATA_GRADES: dict[str, AirDataFigures] = {g.name: g for g in (IDEAL_AIR_DATA, ADC, ARTICLE)}
"""The air-data grades by name."""


def impact_pressure_pa(tas_mps: Arr, p_pa: Arr | float, t_k: Arr | float) -> Arr:
    """The pitot's impact pressure at true airspeed tas in air of static pressure p and
    temperature t (subsonic, isentropic), Pa."""
    a = np.sqrt(GAMMA_AIR * R_AIR_JKGK * np.asarray(t_k, dtype=float))
    m = np.asarray(tas_mps, dtype=float) / a
    return np.asarray(p_pa, dtype=float) * ((1.0 + 0.2 * m * m) ** 3.5 - 1.0)


def mach_from_impact(qc_pa: Arr, p_pa: Arr | float) -> Arr:
    """The Mach number an impact pressure qc gives at static pressure p (0 where qc <= 0)."""
    r = np.maximum(np.asarray(qc_pa, dtype=float), 0.0) / np.asarray(p_pa, dtype=float)
    return np.sqrt(5.0 * ((r + 1.0) ** (2.0 / 7.0) - 1.0))


def tas_from_impact_mps(qc_pa: Arr, p_pa: Arr | float, t_k: Arr | float) -> Arr:
    """True airspeed from impact pressure, static pressure and temperature, m/s."""
    a = np.sqrt(GAMMA_AIR * R_AIR_JKGK * np.asarray(t_k, dtype=float))
    return mach_from_impact(qc_pa, p_pa) * a


def cas_from_impact_mps(qc_pa: Arr) -> Arr:
    """Calibrated airspeed from impact pressure (the sea-level ISA's relation), m/s."""
    return mach_from_impact(qc_pa, P0_PA) * A0_MPS


@dataclass(frozen=True)
class AirDataErrors:
    """One unit's constant errors, drawn from its grade."""

    dq_rel: float
    dp_rel: float
    dt_rel: float
    zero_pa: float
    lag_s: float
    alpha_bias_rad: float
    beta_bias_rad: float


def draw_air_data_errors(g: AirDataFigures, seed: int) -> AirDataErrors:
    """One unit's constant errors, each uniform within its grade's ± figure, from seed."""
    if g.ideal:
        return AirDataErrors(0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0)
    u = np.random.default_rng([seed, 0xA1D]).uniform(-1.0, 1.0, 7)
    d = math.pi / 180.0
    return AirDataErrors(
        dq_rel=g.dq_rel * float(u[0]),
        dp_rel=g.dp_rel * float(u[1]),
        dt_rel=g.dt_rel * float(u[2]),
        zero_pa=g.zero_pa * float(u[3]),
        lag_s=g.lag_s * (1.0 + g.lag_tol * float(u[4])),
        alpha_bias_rad=g.vane_bias_deg * d * float(u[5]),
        beta_bias_rad=g.vane_bias_deg * d * float(u[6]),
    )


@dataclass(frozen=True)
class AirData:
    """A slice of air-data outputs: the true and calibrated airspeed an air-data computer gives
    from the impact pressure along the pitot's axis (the body's forward component of the air
    velocity, u = V cos(alpha) cos(beta), m/s; the whole airspeed follows from it and the
    vanes' angles), the flow angles (rad), the static pressure (Pa) and the air temperature
    (K) as measured."""

    tas_mps: Arr
    cas_mps: Arr
    alpha_rad: Arr
    beta_rad: Arr
    p_pa: Arr
    t_k: Arr


class PitotStatic:
    """One run's air-data system: its constant errors, its noise stream and its pitot lag,
    slice by slice (the same numbers in any slicing: the noise comes from one generator in
    sample order and the lag's state is carried). Noise densities are one-sided: a sample's
    sigma is the density over the Nyquist band, N / sqrt(2 dt)."""

    def __init__(self, g: AirDataFigures, seed: int, dt_s: float) -> None:
        self.grade = g
        self.errors = draw_air_data_errors(g, seed)
        self.dt_s = dt_s
        self.rng = np.random.default_rng([seed, 0xA1E])
        lag = self.errors.lag_s
        self.lag = FirstOrderLag(math.exp(-dt_s / lag) if lag > 0.0 else 0.0)
        self.sigma_q_pa = g.noise_pa_rthz / math.sqrt(2.0 * dt_s)
        self.sigma_vane_rad = g.vane_noise_deg_rthz / math.sqrt(2.0 * dt_s) * math.pi / 180.0

    def measure(self, tas_mps: Arr, alpha_rad: Arr, beta_rad: Arr, p_pa: Arr, t_k: Arr) -> AirData:
        """The air data of a slice of true values (the air's static pressure and temperature
        at the aircraft), each a 1-D array. The pitot senses the impact pressure of the air
        velocity's component along its axis (u = V cos(alpha) cos(beta): in a sideslip the side
        component is not airspeed to it; at rest in a crosswind it reads about nothing); the
        vanes lag as the pitot line does (chosen)."""
        alpha = np.asarray(alpha_rad, dtype=float)
        beta = np.asarray(beta_rad, dtype=float)
        axial = np.maximum(np.asarray(tas_mps, dtype=float) * np.cos(alpha) * np.cos(beta), 0.0)
        p = np.asarray(p_pa, dtype=float)
        t = np.asarray(t_k, dtype=float)
        if not self.grade.ideal:
            e = self.errors
            noise = self.rng.standard_normal((len(axial), 3))
            qc = impact_pressure_pa(axial, p, t) * (1.0 + e.dq_rel) + e.zero_pa
            lagged = np.column_stack(
                [
                    qc + self.sigma_q_pa * noise[:, 0],
                    alpha + e.alpha_bias_rad + self.sigma_vane_rad * noise[:, 1],
                    beta + e.beta_bias_rad + self.sigma_vane_rad * noise[:, 2],
                ]
            )
            qc_m, alpha, beta = self.lag(lagged).T
            p, t = p * (1.0 + e.dp_rel), t * (1.0 + e.dt_rel)
            axial = tas_from_impact_mps(qc_m, p, t)
        else:
            qc_m = impact_pressure_pa(axial, p, t)
        return AirData(axial, cas_from_impact_mps(qc_m), alpha, beta, p, t)
