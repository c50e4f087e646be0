"""A type's takeoffs generated from its metadata: the base scenario, the runway sized from
its own field length, and the fitting and held-out sets `calibrate --aircraft` flies.

No hand-made scenario file is needed for a new type: masses come from its range, the
runway is 1.3 times its CS 25.113 field length at that mass and those conditions (flown),
the obstacle is the paper's (100 m high, 1000 m past the runway's end).
"""

from __future__ import annotations

import functools
import math
from concurrent.futures import ProcessPoolExecutor
from typing import Any

from dynamics.catalog import AircraftType, aircraft_type
from dynamics.performance import field_length
from dynamics.scenario import Scenario
from dynamics.scenario_fields import bounds
from dynamics.scenario_input import derive, scenario_from_dict

RUNWAY_OVER_FIELD_LENGTH = 1.3
"""Issue 16: the type's cases fly a runway 1.3 times its field length at that mass."""
RUNWAY_MIN_M, RUNWAY_MAX_M = bounds("airfield.runway_length_m")
"""The shortest and longest runway a scenario may have (dynamics.scenario's bounds); a type
whose 1.3 x field length is shorter flies the shortest."""
STYLES = ("comfortable", "energetic")
FIT_MASS_FRACTIONS = (0.0, 1.0 / 3.0, 2.0 / 3.0, 1.0)
"""Fitting masses across [lightest takeoff mass, MTOW]."""
HELD_MASS_FRACTIONS = (0.15, 0.5, 0.85)
"""Held-out masses: between the fitting ones, never one of them."""
FIT_CONDITIONS: tuple[dict[str, Any], ...] = (
    {},
    {"airfield.elevation_m": 1500.0, "weather.isa_dev_c": 20.0},
    {"weather.wind_speed_mps": 6.0, "weather.wind_from_deg": 0.0},
    {"airfield.elevation_m": 800.0, "weather.isa_dev_c": -10.0},
)
"""The fitting set's conditions (each mass in each): sea level ISA calm, hot and high, a
headwind, a cold field above sea level."""
HELD_HOT_HIGH_WIND: tuple[dict[str, Any], ...] = (
    {"airfield.elevation_m": 1500.0, "weather.isa_dev_c": 25.0},
    {"weather.wind_speed_mps": 8.0, "weather.wind_from_deg": 0.0},
    {"weather.wind_speed_mps": 10.0, "weather.wind_from_deg": 90.0},
)
"""The held-out hot-and-high and wind cases (issue 13's envelope: 1500 m ISA+25, a headwind,
a crosswind)."""


def cg_ends_mac(at: AircraftType) -> tuple[float, float]:
    """The held-out CGs of a type: its takeoff CG range's forward and aft ends, pulled in by
    0.01 MAC (whole 0.01), MAC fractions."""
    lo, hi = at.cg_range_mac
    return round(lo + 0.01, 2), round(hi - 0.01, 2)


def type_mass_kg(at: AircraftType, fraction: float) -> float:
    """A mass at a fraction of the type's takeoff range [lightest, MTOW], kg (whole 100 kg)."""
    m = at.min_takeoff_mass_kg + fraction * (at.mtow_kg - at.min_takeoff_mass_kg)
    return float(round(m / 100.0) * 100.0)


def base_scenario(name: str, mass_kg: float, style: str, **changes: Any) -> Scenario:
    """The type's takeoff at a mass and procedure: takeoff flaps, CG 0.30 MAC, the paper's
    obstacle, a 4000 m runway unless changed (dotted keys with '__' for '.')."""
    at = aircraft_type(name)
    data: dict[str, Any] = {
        "name": f"{name}_{mass_kg / 1000:.0f}t_{style}",
        "aircraft": name,
        "mass": {"gross_kg": mass_kg, "cg_mac": 0.30},
        "airfield": {"runway_length_m": 4000.0},
        "obstacle": {"height_m": 100.0, "distance_m": 1000.0},
        "procedure": {"style": style, "flaps_deg": at.takeoff_flaps_deg},
    }
    sc = scenario_from_dict(data)
    return derive(sc, {k.replace("__", "."): v for k, v in changes.items()}) if changes else sc


@functools.lru_cache(maxsize=512)
def _field_length_m(key: str) -> float | None:
    sc = Scenario.model_validate_json(key)
    return field_length(sc).takeoff_distance_m


def sized_runway(sc: Scenario) -> Scenario | None:
    """The scenario on a runway 1.3 times its own CS 25.113 field length (whole 50 m), the
    length found by flying it on a long runway (at least RUNWAY_MIN_M); None when 35 ft is
    never reached or the runway would be longer than any the stand models (RUNWAY_MAX_M)."""
    long = derive(sc, {"airfield.runway_length_m": RUNWAY_MAX_M})
    tod = _field_length_m(long.model_dump_json(exclude={"expect"}))
    if tod is None:
        return None
    length = max(RUNWAY_MIN_M, math.ceil(RUNWAY_OVER_FIELD_LENGTH * tod / 50.0) * 50.0)
    if length > RUNWAY_MAX_M:
        return None
    return derive(sc, {"airfield.runway_length_m": float(length)})


def _sized(scenarios: list[tuple[Scenario, str]]) -> list[Scenario]:
    """Each scenario on its sized runway, named with its tag; those that cannot be sized
    (35 ft not reached, or beyond the longest runway) are left out. Sized in parallel
    processes (every core)."""
    scs = [sc for sc, _ in scenarios]
    if len(scs) > 1:
        with ProcessPoolExecutor() as ex:
            sized = list(ex.map(sized_runway, scs))
    else:
        sized = [sized_runway(sc) for sc in scs]
    return [
        derive(s, {"name": f"{sc.name}_{tag}"})
        for (sc, tag), s in zip(scenarios, sized, strict=True)
        if s is not None
    ]


def fitting_set(
    name: str, conditions: tuple[dict[str, Any], ...] = FIT_CONDITIONS
) -> list[Scenario]:
    """The fitting set of a type: four masses across its range, each in the four conditions
    (or those given), both procedures (32 takeoffs), runways sized to the field length."""
    at = aircraft_type(name)
    return _sized(
        [
            (derive(base_scenario(name, type_mass_kg(at, f), style), dict(cond)), f"fit{i}{j}")
            for i, f in enumerate(FIT_MASS_FRACTIONS)
            for j, cond in enumerate(conditions)
            for style in STYLES
        ]
    )


def held_out_calm(name: str) -> list[Scenario]:
    """Issue 16's held-out calm cases: three masses x two procedures, sea level ISA calm,
    runway 1.3 x the field length, obstacle 100 m at 1000 m."""
    at = aircraft_type(name)
    return _sized(
        [
            (base_scenario(name, type_mass_kg(at, f), style), "held")
            for f in HELD_MASS_FRACTIONS
            for style in STYLES
        ]
    )


def held_out_envelope(name: str) -> list[Scenario]:
    """Held-out hot-and-high and wind cases: the held-out masses in each condition of
    HELD_HOT_HIGH_WIND in turn, both procedures."""
    at = aircraft_type(name)
    return _sized(
        [
            (
                derive(
                    base_scenario(name, type_mass_kg(at, f), style),
                    dict(HELD_HOT_HIGH_WIND[i % len(HELD_HOT_HIGH_WIND)]),
                ),
                f"env{i}",
            )
            for i, f in enumerate(HELD_MASS_FRACTIONS)
            for style in STYLES
        ]
    )


def held_out_cg(name: str) -> list[Scenario]:
    """Held-out cases at the ends of the type's CG range (the fitting set flies 0.30): the
    held-out masses at the forward, aft, forward end in turn, both procedures, calm sea level."""
    at = aircraft_type(name)
    ends = cg_ends_mac(at)
    return _sized(
        [
            (
                derive(
                    base_scenario(name, type_mass_kg(at, f), style),
                    {"mass.cg_mac": ends[i % 2]},
                ),
                f"cg{i}",
            )
            for i, f in enumerate(HELD_MASS_FRACTIONS)
            for style in STYLES
        ]
    )
