"""ISA atmosphere and airspeed conversions (pure functions, SI)."""

from __future__ import annotations

import math

from dynamics.units import G0_MPS2

R_AIR_JKGK = 287.05287
"""Specific gas constant of dry air, J/(kg K)."""
GAMMA_AIR = 1.4
"""Ratio of specific heats of air."""
T0_K = 288.15
"""ISA sea-level temperature, K."""
P0_PA = 101325.0
"""ISA sea-level pressure, Pa."""
RHO0_KGM3 = P0_PA / (R_AIR_JKGK * T0_K)
"""ISA sea-level density, kg/m^3 (1.225)."""
A0_MPS = math.sqrt(GAMMA_AIR * R_AIR_JKGK * T0_K)
"""ISA sea-level speed of sound, m/s."""
LAPSE_KPM = -0.0065
"""ISA troposphere temperature lapse rate, K/m."""


def isa_pressure_pa(h_m: float) -> float:
    """ISA static pressure at geopotential pressure altitude h_m (troposphere), Pa."""
    return P0_PA * (1.0 + LAPSE_KPM * h_m / T0_K) ** (-G0_MPS2 / (LAPSE_KPM * R_AIR_JKGK))


def isa_temperature_k(h_m: float) -> float:
    """ISA temperature at geopotential altitude h_m (troposphere), K."""
    return T0_K + LAPSE_KPM * h_m


def pressure_altitude_m(p_pa: float) -> float:
    """Pressure altitude for a static pressure p_pa (troposphere), m."""
    return (T0_K / LAPSE_KPM) * ((p_pa / P0_PA) ** (-LAPSE_KPM * R_AIR_JKGK / G0_MPS2) - 1.0)


def field_pressure_pa(elevation_m: float, qnh_pa: float) -> float:
    """Static pressure at an airfield of given elevation with a given QNH, Pa.

    The field's pressure altitude is its elevation plus the pressure altitude of QNH
    (a low QNH puts the field higher in the standard atmosphere).
    """
    return isa_pressure_pa(elevation_m + pressure_altitude_m(qnh_pa))


EARTH_RADIUS_M = 6356766.0
"""The radius of the geopotential altitude (US Standard Atmosphere 1976, as JSBSim), m."""


def geopotential_altitude_m(h_m: float) -> float:
    """Geopotential altitude of a geometric altitude h_m, m."""
    return EARTH_RADIUS_M * h_m / (EARTH_RADIUS_M + h_m)


def sea_level_pressure_for_field_pa(
    p_field_pa: float, elevation_m: float, isa_dev_c: float
) -> float:
    """The sea-level pressure under which an air column ISA + isa_dev_c throughout, in
    hydrostatic balance, has p_field_pa at elevation_m, Pa.

    JSBSim builds its atmosphere so from `atmosphere/P-sl-psf` and `atmosphere/delta-T`: a warm
    column is thicker, and the same sea-level pressure gives a higher pressure at the field
    than the standard atmosphere's. A field's reported pressure (QNH, through the standard
    atmosphere) is what the aircraft meets, so the model is given this sea-level pressure.
    """
    t_sl_k = T0_K + isa_dev_c
    t_field_k = t_sl_k + LAPSE_KPM * geopotential_altitude_m(elevation_m)
    ratio = (t_field_k / t_sl_k) ** (-G0_MPS2 / (LAPSE_KPM * R_AIR_JKGK))
    return p_field_pa / ratio


def density_kgm3(p_pa: float, t_k: float) -> float:
    """Density of dry air from pressure and temperature, kg/m^3."""
    return p_pa / (R_AIR_JKGK * t_k)


def cas_from_tas_mps(tas_mps: float, p_pa: float, t_k: float) -> float:
    """Calibrated airspeed from true airspeed (subsonic, compressible), m/s."""
    a_mps = math.sqrt(GAMMA_AIR * R_AIR_JKGK * t_k)
    mach = tas_mps / a_mps
    qc_pa = p_pa * ((1.0 + 0.2 * mach * mach) ** 3.5 - 1.0)
    return A0_MPS * math.sqrt(5.0 * ((qc_pa / P0_PA + 1.0) ** (2.0 / 7.0) - 1.0))


def tas_from_cas_mps(cas_mps: float, p_pa: float, t_k: float) -> float:
    """True airspeed from calibrated airspeed (subsonic, compressible), m/s."""
    qc_pa = P0_PA * ((1.0 + 0.2 * (cas_mps / A0_MPS) ** 2) ** 3.5 - 1.0)
    mach = math.sqrt(5.0 * ((qc_pa / p_pa + 1.0) ** (2.0 / 7.0) - 1.0))
    return mach * math.sqrt(GAMMA_AIR * R_AIR_JKGK * t_k)


def tas_from_eas_mps(eas_mps: float, rho_kgm3: float) -> float:
    """True airspeed from equivalent airspeed, m/s."""
    return eas_mps * math.sqrt(RHO0_KGM3 / rho_kgm3)


def cas_from_eas_mps(eas_mps: float, p_pa: float, t_k: float) -> float:
    """Calibrated airspeed from equivalent airspeed at the given ambient state, m/s."""
    return cas_from_tas_mps(tas_from_eas_mps(eas_mps, density_kgm3(p_pa, t_k)), p_pa, t_k)
