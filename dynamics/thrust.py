"""Takeoff thrust: the static thrust probe, the lever for a thrust fraction, and the reduced
(assumed-temperature) thrust setting a crew takes for the mass and runway."""

from __future__ import annotations

import functools
import math

from dynamics.atmosphere import field_pressure_pa
from dynamics.catalog import aircraft_type
from dynamics.model import FlightModel
from dynamics.units import G0_MPS2

MIN_THRUST_FRACTION = 0.75
"""Airline practice: reduced takeoff thrust no lower than 75 % of the full rating."""


@functools.cache
def static_thrust_n(name: str, elevation_m: float, isa_dev_c: float, qnh_pa: float) -> float:
    """Total full-throttle static thrust of a type's engines on the runway, N."""
    at = aircraft_type(name)
    m = FlightModel(at, 1.0 / 120.0)
    m.set_mass_cg(at.mtow_kg, 0.30)
    m.set_ambient(isa_dev_c, field_pressure_pa(elevation_m, qnh_pa), elevation_m, 0.0, 0.0)
    m.place_on_runway(elevation_m, 0.0, at.flap_cmd_norm(at.takeoff_flaps_deg))
    for _ in range(int(12.0 * 120)):
        m.command((1.0,) * at.engines, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, True, 0.0)
        m.step()
    return float(sum(m.state().thrust_n))


def lever_for_thrust_fraction(fraction: float) -> float:
    """Thrust lever giving a fraction of full thrust (JSBSim turbine: thrust ~ N2norm^2)."""
    return math.sqrt(max(0.0, min(1.0, fraction)))


def reduced_thrust_fraction(
    mass_kg: float,
    static_thrust_total_n: float,
    vlof_tas_mps: float,
    toda_m: float,
    rolling_mu: float = 0.02,
) -> float:
    """Assumed-temperature style thrust fraction for the mass and runway, in [0.75, 1].

    A kinematic estimate: the all-engine distance to 35 ft times 1.15 (CS 25.113) must fit
    in 90 % of TODA; ground roll at a mean acceleration of g(r*0.88*T0/W - mu - 0.03)
    (0.88: mean thrust lapse over the roll; 0.03: mean aerodynamic drag over weight) plus a
    fixed 350 m air segment. The crew takes the lowest thrust that meets it, plus 10 %.
    """
    weight_n = mass_kg * G0_MPS2
    s_ground_max_m = max(300.0, 0.9 * toda_m / 1.15 - 350.0)
    a_req = vlof_tas_mps**2 / (2.0 * s_ground_max_m)
    r = (a_req / G0_MPS2 + rolling_mu + 0.03) * weight_n / (0.88 * static_thrust_total_n)
    return max(MIN_THRUST_FRACTION, min(1.0, 1.1 * r))
