"""The environment of a takeoff: ambient state, wind components, runway surface (SI)."""

from __future__ import annotations

import math
from dataclasses import dataclass

from dynamics.atmosphere import density_kgm3, field_pressure_pa, isa_temperature_k
from dynamics.scenario import Scenario
from dynamics.units import HPA_PA

SURFACE_FRICTION = {
    # rolling coefficient, maximum (anti-skid) braking coefficient
    "dry": (0.020, 0.45),
    "wet": (0.025, 0.25),
}
"""Wheel friction by runway surface. Braking: effective anti-skid mu of transport-category
brakes (dry ~0.4-0.5, wet ~0.2-0.3, as in ESDU 71026-type data); rolling: tyres on
concrete, a wet surface adding spray drag."""


def wind_components_mps(
    speed_mps: float, from_deg: float, runway_heading_deg: float
) -> tuple[float, float]:
    """(headwind, crosswind from the right) for a wind blowing from from_deg, m/s."""
    rel = math.radians(from_deg - runway_heading_deg)
    return speed_mps * math.cos(rel), speed_mps * math.sin(rel)


@dataclass(frozen=True)
class Environment:
    """Ambient and runway conditions derived from a scenario."""

    isa_dev_c: float
    qnh_pa: float
    p_pa: float
    t_k: float
    rho_kgm3: float
    wind_north_mps: float
    wind_east_mps: float
    headwind_mps: float
    crosswind_mps: float
    rolling_mu: float
    braking_mu: float

    @staticmethod
    def from_scenario(sc: Scenario) -> Environment:
        """Derive the environment (OAT overrides the ISA deviation when given)."""
        w, a = sc.weather, sc.airfield
        t_isa_k = isa_temperature_k(a.elevation_m)
        isa_dev = (w.oat_c + 273.15 - t_isa_k) if w.oat_c is not None else w.isa_dev_c
        qnh_pa = w.qnh_hpa * HPA_PA
        p_pa = field_pressure_pa(a.elevation_m, qnh_pa)
        t_k = t_isa_k + isa_dev
        to = math.radians(w.wind_from_deg + 180.0)  # direction the air moves towards
        head, cross = wind_components_mps(w.wind_speed_mps, w.wind_from_deg, a.runway_heading_deg)
        roll, brake = (a.friction_factor * mu for mu in SURFACE_FRICTION[a.surface])
        return Environment(
            isa_dev_c=isa_dev,
            qnh_pa=qnh_pa,
            p_pa=p_pa,
            t_k=t_k,
            rho_kgm3=density_kgm3(p_pa, t_k),
            wind_north_mps=w.wind_speed_mps * math.cos(to),
            wind_east_mps=w.wind_speed_mps * math.sin(to),
            headwind_mps=head,
            crosswind_mps=cross,
            rolling_mu=roll,
            braking_mu=brake,
        )
