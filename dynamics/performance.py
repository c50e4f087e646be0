"""Takeoff performance helpers: static thrust probe and the reduced (assumed) thrust setting."""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass

from dynamics.catalog import aircraft_type
from dynamics.scenario import Scenario, derive
from dynamics.units import G0_MPS2

MIN_THRUST_FRACTION = 0.75
"""Airline practice: reduced takeoff thrust no lower than 75 % of the full rating."""


@functools.cache
def static_thrust_n(name: str, elevation_m: float, isa_dev_c: float, qnh_pa: float) -> float:
    """Total full-throttle static thrust of a type's engines on the runway, N."""
    from dynamics.model import FlightModel

    at = aircraft_type(name)
    m = FlightModel(at, 1.0 / 120.0)
    m.set_mass_cg(at.mtow_kg, 0.30)
    m.set_ambient(isa_dev_c, qnh_pa, 0.0, 0.0)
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


@dataclass(frozen=True)
class FieldLength:
    """CS 25.113(a) takeoff distance on a dry runway, m."""

    aeo_to_35ft_m: float | None  # all engines, brake release to 35 ft
    oei_to_35ft_m: float | None  # critical engine failed at V1, to 35 ft
    takeoff_distance_m: float | None  # max(1.15 * AEO, OEI)
    limiting: str


def field_length(
    sc: Scenario, v1_rule: str = "vr_minus_5kt", energy_control: bool = True
) -> FieldLength:
    """CS 25.113(a): the greater of 1.15 x all-engine distance to 35 ft and the one-engine one.

    The engine fails at V1 (VEF = V1 here: about a second of acceleration of margin against
    a failure recognised at V1) and the crew continues; full thrust (energetic procedure).
    V1 by the given rule: "vr_minus_5kt" (the stand-in rule) or "balanced" (the data card);
    the airborne segment flown by the energy control system, or by the simple V2 + 10 kt
    pitch law (energy_control=False).
    """
    from dynamics.takeoff import run_takeoff

    no_fail = {
        "failure.at_time_s": None,
        "failure.at_speed_kmh": None,
        "failure.at_position_m": None,
    }
    base = derive(
        sc,
        {
            "procedure.style": "energetic",
            "procedure.v1_rule": v1_rule,
            "energy_control.enabled": energy_control,
            "reject.enabled": False,
            "failure.engine": 0,
            "failure.at_v1": False,
            **no_fail,
        },
    )
    aeo = run_takeoff(base).summary["x_35ft_m"]
    oei_sc = derive(base, {"failure.engine": 1, "failure.at_v1": True})
    oei = run_takeoff(oei_sc).summary["x_35ft_m"]
    cands = {"all engines x 1.15": None if aeo is None else 1.15 * aeo, "one engine out": oei}
    known = {k: v for k, v in cands.items() if v is not None}
    if len(known) < 2:
        return FieldLength(aeo, oei, None, "35 ft not reached")
    lim = max(known, key=lambda k: known[k])
    return FieldLength(aeo, oei, known[lim], lim)


def oei_climb_gradient(sc: Scenario) -> float | None:
    """One-engine-out climb gradient at V2, gear up, takeoff flaps (CS 25.121 second segment).

    Flown in the full model: engine 1 fails at V1, the pilot holds V2 with zero sideslip.
    In a steady climb sin(gamma) = (T - D)/W = n_x along the path, so the gradient is
    tan(asin(n_x)) averaged where the gear is up, the speed within 2 m/s of V2 and the
    load factor within 0.05 g of 1. None if no such samples.
    """
    from dynamics.takeoff import TakeoffSim

    s = derive(
        sc,
        {
            "procedure.style": "energetic",
            "reject.enabled": False,
            "failure.engine": 1,
            "failure.at_v1": True,
            "failure.at_time_s": None,
            "failure.at_speed_kmh": None,
            "failure.at_position_m": None,
            "sim.energy_cap_m": max(sc.sim.energy_cap_m, 6000.0),
        },
    )
    sim = TakeoffSim(s)
    sim.run()
    ser = sim.series
    v2 = sim.speeds.v2_mps
    vals = [
        math.tan(math.asin(max(-0.5, min(0.5, nx))))
        for nx, gear, cas, nz in zip(
            ser["nx"], ser["gear_pos"], ser["cas_mps"], ser["nz"], strict=True
        )
        if gear < 0.01 and abs(cas - v2) < 2.0 and abs(nz - 1.0) < 0.05
    ]
    return sum(vals) / len(vals) if vals else None
