"""The takeoff scenario: one pydantic model for files, the command line, the browser and the API.

All values are SI (or degrees, hPa, kt-free): the edges convert. Unknown keys are errors. The
model is the one source of every bound and vocabulary of a scenario: the panel, the command
line's choices and the campaign's clamps read them back (`dynamics.scenario_fields`).
"""

from __future__ import annotations

import hashlib
import json
from typing import Annotated, Any, Literal

from pydantic import (
    Field,
    field_validator,
    model_validator,
)

from dynamics.catalog import aircraft_type, known_aircraft, refused_aircraft
from dynamics.expect import Expect
from dynamics.navigation_settings import NAVIGATION_DEFAULTS
from dynamics.prediction_settings import PredictionSettings, coefficient_problems
from dynamics.random_table import Distribution, RandomTable
from dynamics.sensor_settings import (
    sensor_problems,
    unit_power_up_c,
)
from dynamics.strict import Strict


class Mass(Strict):
    """Gross mass and centre of gravity."""

    gross_kg: Annotated[
        float, Field(ge=2_000.0, le=500_000.0, description="takeoff gross mass, kg")
    ] = 90_000.0
    cg_mac: Annotated[
        float,
        Field(
            ge=0.10, le=0.50, description="CG position, fraction of the MAC from its leading edge"
        ),
    ] = 0.35


class Airfield(Strict):
    """Runway, declared distances and surface."""

    elevation_m: Annotated[
        float, Field(ge=-400.0, le=4500.0, description="airfield elevation, m")
    ] = 0.0
    runway_length_m: Annotated[
        float, Field(ge=1000.0, le=6000.0, description="runway length (TORA), m")
    ] = 3000.0
    runway_heading_deg: Annotated[
        float, Field(ge=0.0, lt=360.0, description="true runway heading, deg")
    ] = 0.0
    toda_m: Annotated[
        float | None, Field(ge=1000.0, le=8000.0, description="take-off distance available, m")
    ] = None
    asda_m: Annotated[
        float | None,
        Field(ge=1000.0, le=7000.0, description="accelerate-stop distance available, m"),
    ] = None
    lineup_allowance_m: Annotated[
        float,
        Field(
            ge=0.0, le=200.0, description="distance lost lining up, deducted from TORA/TODA/ASDA, m"
        ),
    ] = 0.0
    surface: Literal["dry", "wet"] = "dry"
    friction_factor: Annotated[
        float,
        Field(ge=0.3, le=2.0, description="rolling and braking friction against the surface's, x"),
    ] = 1.0

    @property
    def tora_eff_m(self) -> float:
        """Take-off run available after line-up, m."""
        return self.runway_length_m - self.lineup_allowance_m

    @property
    def toda_eff_m(self) -> float:
        """Take-off distance available after line-up, m."""
        return (
            self.toda_m if self.toda_m is not None else self.runway_length_m
        ) - self.lineup_allowance_m

    @property
    def asda_eff_m(self) -> float:
        """Accelerate-stop distance available after line-up, m."""
        return (
            self.asda_m if self.asda_m is not None else self.runway_length_m
        ) - self.lineup_allowance_m

    @model_validator(mode="after")
    def _declared(self) -> Airfield:
        if self.toda_m is not None and self.toda_m < self.runway_length_m:
            raise ValueError("toda_m must be at least runway_length_m (TORA)")
        if self.asda_m is not None and self.asda_m < self.runway_length_m:
            raise ValueError("asda_m must be at least runway_length_m (TORA)")
        return self


class Weather(Strict):
    """Ambient conditions and wind."""

    isa_dev_c: Annotated[
        float, Field(ge=-60.0, le=40.0, description="deviation from ISA temperature, degC")
    ] = 0.0
    oat_c: Annotated[
        float | None,
        Field(
            ge=-60.0,
            le=55.0,
            description="outside air temperature at the field, degC (overrides isa_dev_c)",
        ),
    ] = None
    qnh_hpa: Annotated[float, Field(ge=940.0, le=1070.0, description="QNH, hPa")] = 1013.25
    wind_speed_mps: Annotated[
        float, Field(ge=0.0, le=30.0, description="mean wind speed at 10 m, m/s")
    ] = 0.0
    wind_from_deg: Annotated[
        float, Field(ge=0.0, le=360.0, description="direction the wind blows from, deg true")
    ] = 0.0
    turbulence: Literal["none", "light", "moderate", "severe"] = "none"
    turbulence_seed: Annotated[
        int, Field(ge=0, le=2**31 - 1, description="seed of the turbulence and gust generators")
    ] = 1
    gust_mps: Annotated[
        float,
        Field(
            ge=0.0,
            le=15.0,
            description="standard deviation of the gusts along and across the mean wind, m/s",
        ),
    ] = 0.0
    gust_dist: Distribution = Field(
        default="normal", description="distribution of the gust process's driving noise"
    )
    gust_until_m: Annotated[
        float | None,
        Field(
            ge=0.0,
            le=20_000.0,
            description="the gusts stop at this ground coordinate from brake release, m "
            "(None: they go on; the floor's re-flight cuts them at the true decision point)",
        ),
    ] = None


class Obstacle(Strict):
    """The obstacle ahead: height above the runway-end elevation, distance past the runway end."""

    height_m: Annotated[float, Field(ge=0.0, le=300.0, description="obstacle height, m")] = 100.0
    distance_m: Annotated[
        float,
        Field(ge=0.0, le=10_000.0, description="distance from the runway end to the obstacle, m"),
    ] = 1000.0


class Procedure(Strict):
    """How the crew flies the takeoff (flight-manual style)."""

    style: Literal["comfortable", "energetic"] = "comfortable"
    flaps_deg: Annotated[
        float | None, Field(ge=0.0, le=45.0, description="takeoff flaps, deg (None: type default)")
    ] = None
    reduced_thrust: Annotated[
        float | None,
        Field(
            ge=0.6,
            le=1.0,
            description="comfortable only: takeoff thrust as a fraction of full rating (None: computed)",
        ),
    ] = None
    v1_kmh: Annotated[
        float | None, Field(ge=100.0, le=400.0, description="V1 override, km/h CAS")
    ] = None
    v1_rule: Literal["balanced", "vr_minus_5kt"] = Field(
        default="balanced", description="V1 from the balanced-field data card, or VR - 5 kt"
    )
    vr_kmh: Annotated[
        float | None, Field(ge=100.0, le=400.0, description="VR override, km/h CAS")
    ] = None
    v2_kmh: Annotated[
        float | None, Field(ge=100.0, le=400.0, description="V2 override, km/h CAS")
    ] = None
    speeds_for_mass_kg: Annotated[
        float | None,
        Field(
            ge=2_000.0,
            le=500_000.0,
            description="compute the V-speeds for this mass (wrong takeoff data)",
        ),
    ] = None
    rotation_rate_dps: Annotated[
        float, Field(ge=1.0, le=5.0, description="rotation pitch rate, deg/s")
    ] = 3.0
    climb_speed_increment_kt: Annotated[
        float, Field(ge=0.0, le=40.0, description="all-engine initial climb speed above V2, kt")
    ] = 10.0
    gear_up_delay_s: Annotated[
        float, Field(ge=0.0, le=20.0, description="delay after positive rate to gear up, s")
    ] = 2.0


class Failure(Strict):
    """Engine failure: engines numbered as pilots count (1 = left, 2 = right); 0 = none."""

    engine: Annotated[
        int, Field(ge=0, le=4, description="failed engine (0 = none, 1 = left, 2 = right)")
    ] = 0
    at_time_s: Annotated[
        float | None, Field(ge=0.0, le=600.0, description="failure time from brake release, s")
    ] = None
    at_speed_kmh: Annotated[
        float | None,
        Field(ge=0.0, le=400.0, description="failure at this calibrated airspeed, km/h"),
    ] = None
    at_position_m: Annotated[
        float | None, Field(ge=0.0, le=6000.0, description="failure at this runway coordinate, m")
    ] = None
    at_v1: bool = False

    @model_validator(mode="after")
    def _one_trigger(self) -> Failure:
        n = sum(
            x is not None for x in (self.at_time_s, self.at_speed_kmh, self.at_position_m)
        ) + int(self.at_v1)
        if self.engine != 0 and n != 1:
            raise ValueError(
                "a failed engine needs exactly one trigger: at_time_s, at_speed_kmh, at_position_m or at_v1"
            )
        return self


class Reject(Strict):
    """Rejected takeoff: triggered by the failure (after a recognition delay) or at a speed."""

    enabled: bool = False
    trigger: Literal["failure", "speed"] = "failure"
    at_speed_kmh: Annotated[
        float | None, Field(ge=0.0, le=400.0, description="reject at this CAS, km/h")
    ] = None
    recognition_delay_s: Annotated[
        float, Field(ge=0.0, le=5.0, description="failure recognition delay, s")
    ] = 1.0
    above_v1: bool = Field(default=False, description="reject even when the trigger comes after V1")

    @model_validator(mode="after")
    def _speed(self) -> Reject:
        if self.enabled and self.trigger == "speed" and self.at_speed_kmh is None:
            raise ValueError("reject.trigger = 'speed' needs reject.at_speed_kmh")
        return self


class Engines(Strict):
    """The engines as installed on this aircraft, against the model's rating."""

    thrust_factor: Annotated[
        float,
        Field(
            ge=0.8,
            le=1.15,
            description="delivered thrust over the model's rated thrust (engine scatter, wear)",
        ),
    ] = 1.0


class EnergyControl(Strict):
    """The airborne segment's energy control system (gains: None = the stand's defaults)."""

    enabled: bool = True
    kh: Annotated[float | None, Field(ge=0.0, le=1.0, description="height-error gain, 1/s")] = None
    kv: Annotated[float | None, Field(ge=0.0, le=2.0, description="speed-error gain, 1/s")] = None
    k_tp: Annotated[float | None, Field(ge=0.0, le=20.0, description="throttle P gain")] = None
    k_ti: Annotated[float | None, Field(ge=0.0, le=10.0, description="throttle I gain, 1/s")] = None
    k_ep_deg: Annotated[float | None, Field(ge=0.0, le=200.0, description="pitch P gain, deg")] = (
        None
    )
    k_ei_deg: Annotated[
        float | None, Field(ge=0.0, le=100.0, description="pitch I gain, deg/s")
    ] = None
    capture_lead_s: Annotated[
        float | None, Field(ge=0.0, le=30.0, description="altitude capture lead, s of climb")
    ] = None
    altitude_margin_m: Annotated[
        float, Field(ge=0.0, le=500.0, description="altitude setpoint above the obstacle top, m")
    ] = 200.0
    rate_every: Annotated[
        int, Field(ge=1, le=12, description="the law runs every N automation steps")
    ] = 1
    nan_every_s: Annotated[
        float | None,
        Field(ge=0.1, le=60.0, description="fault injection: one NaN input sample this often, s"),
    ] = None


class Sim(Strict):
    """Simulation settings."""

    dt_s: Annotated[
        float, Field(ge=1.0 / 480.0, le=1.0 / 50.0, description="flight-model time step, s")
    ] = 1.0 / 120.0
    control_every: Annotated[
        int, Field(ge=1, le=12, description="pilot automation runs every N model steps")
    ] = 8
    record_every: Annotated[
        int, Field(ge=1, le=120, description="time series sample every N model steps")
    ] = 8
    max_time_s: Annotated[float, Field(ge=10.0, le=600.0, description="simulated time cap, s")] = (
        180.0
    )
    energy_cap_m: Annotated[
        float,
        Field(
            ge=0.0,
            le=20_000.0,
            description="how far past the obstacle to fly looking for the energy point, m",
        ),
    ] = 3000.0
    seed: Annotated[
        int,
        Field(
            ge=0,
            le=2**31 - 1,
            description="seed of the run's inertial unit (its errors drawn from it)",
        ),
    ] = 0
    fly_past_obstacle_m: Annotated[
        float, Field(ge=0.0, le=20_000.0, description="keep flying this far past the obstacle, m")
    ] = 0.0

    @property
    def record_control_steps(self) -> int:
        """Control steps between recorded samples: record_every model steps, in whole control
        steps, at least one."""
        return max(1, self.record_every // self.control_every)

    @property
    def record_interval_s(self) -> float:
        """The time between recorded samples, s (the monitor's and the inertial unit's)."""
        return self.dt_s * self.control_every * self.record_control_steps


class Scenario(Strict):
    """A complete takeoff scenario."""

    name: Annotated[str, Field(min_length=1, max_length=80)] = "default"
    description: str = ""
    aircraft: Annotated[
        str, Field(min_length=1, max_length=40, description="aircraft type name")
    ] = "tu204"
    mass: Mass = Field(default_factory=Mass)
    airfield: Airfield = Field(default_factory=Airfield)
    weather: Weather = Field(default_factory=Weather)
    obstacle: Obstacle = Field(default_factory=Obstacle)
    procedure: Procedure = Field(default_factory=Procedure)
    engines: Engines = Field(default_factory=Engines)
    failure: Failure = Field(default_factory=Failure)
    reject: Reject = Field(default_factory=Reject)
    prediction: PredictionSettings = Field(default_factory=PredictionSettings)
    energy_control: EnergyControl = Field(default_factory=EnergyControl)
    sim: Sim = Field(default_factory=Sim)
    random: RandomTable = Field(default_factory=RandomTable)
    expect: Expect | None = Field(
        default=None, description="what `python -m app check` requires of the run (not part of it)"
    )

    @model_validator(mode="before")
    @classmethod
    def _type_cg(cls, data: Any) -> Any:
        """A CG not given is the type's default (default_cg_mac), not the Tu-204's."""
        if not isinstance(data, dict) or not isinstance(data.get("mass", {}), dict):
            return data
        name = str(data.get("aircraft", "tu204"))
        if "cg_mac" in data.get("mass", {}) or name not in known_aircraft():
            return data
        return {**data, "mass": {**data.get("mass", {}), "cg_mac": default_cg_mac(name)}}

    @field_validator("aircraft", mode="before")
    @classmethod
    def _aircraft_str(cls, v: Any) -> Any:
        return str(v) if isinstance(v, int) and not isinstance(v, bool) else v

    @field_validator("aircraft")
    @classmethod
    def _aircraft_known(cls, v: str) -> str:
        if v in (refused := refused_aircraft()):
            raise ValueError(f"the {v} cannot fly a takeoff: {refused[v]}")
        if v not in (names := known_aircraft()):
            raise ValueError(f"unknown aircraft; allowed: {', '.join(sorted(names))}")
        return v

    @model_validator(mode="after")
    def _type_limits(self) -> Scenario:
        problems = type_problems(self.model_dump()) + coefficient_problems(self.prediction)
        p = self.prediction
        problems += sensor_problems(
            p.sensor,
            self.unit_power_up_c,
            p.sensor_temperature_rate_c_per_min,
            p.standing_s,
            self.sim.max_time_s,
        )
        if problems:
            raise ValueError("\n".join(problems))
        return self

    @property
    def unit_power_up_c(self) -> float:
        """The inertial unit's temperature at power-up, degC (sensor_settings.unit_power_up_c)."""
        w = self.weather
        t = (self.prediction.sensor_temperature_c, self.airfield.elevation_m, w.oat_c, w.isa_dev_c)
        return unit_power_up_c(*t)

    def content_hash(self) -> str:
        """SHA-256 of the canonical JSON of the scenario, its [expect] left out (16 hex digits).

        Values not set (None), and the navigation table at its defaults, are left out of the
        canonical form: a new optional field leaves every other scenario's hash (and campaign id).
        """
        data = self.model_dump(mode="json", exclude={"expect"}, exclude_none=True)
        if data["prediction"]["navigation"] == NAVIGATION_DEFAULTS:  # added later: see above
            del data["prediction"]["navigation"]
        blob = json.dumps(data, sort_keys=True, separators=(",", ":"))
        return hashlib.sha256(blob.encode()).hexdigest()[:16]


def default_cg_mac(aircraft: str) -> float:
    """The CG a scenario of this type flies when none is given: the Mass table's default,
    or the nearest end of the type's CG range, MAC."""
    lo, hi = aircraft_type(aircraft).cg_range_mac
    return min(max(float(Mass.model_fields["cg_mac"].default), lo), hi)


def type_problems(data: dict[str, Any]) -> list[str]:
    """Checks that depend on the aircraft type (mass and CG range, engine count) on a raw dict."""
    name = data.get("aircraft", "tu204")
    name = str(name) if isinstance(name, int) and not isinstance(name, bool) else name
    if not isinstance(name, str) or name not in known_aircraft():
        return []
    at = aircraft_type(name)
    out: list[str] = []
    mass = data.get("mass", {})
    m = mass.get("gross_kg", Mass().gross_kg) if isinstance(mass, dict) else None
    numeric = isinstance(m, int | float) and not isinstance(m, bool)
    if numeric and not at.min_takeoff_mass_kg <= m <= at.max_accepted_mass_kg:  # type: ignore[operator]
        out.append(
            f"mass.gross_kg: outside the {name} range; given {m!r} "
            f"(allowed: {at.min_takeoff_mass_kg:.0f} to {at.max_accepted_mass_kg:.0f} kg)"
        )
    (lo, hi), cg = (
        at.cg_range_mac,
        mass.get("cg_mac", default_cg_mac(name)) if isinstance(mass, dict) else None,
    )
    if isinstance(cg, int | float) and not isinstance(cg, bool) and not lo <= cg <= hi:
        out.append(
            f"mass.cg_mac: outside the {name} range; given {cg!r} (allowed: {lo:.2f} to {hi:.2f} MAC)"
        )
    fail = data.get("failure", {})
    e = fail.get("engine", 0) if isinstance(fail, dict) else None
    if isinstance(e, int) and not isinstance(e, bool) and e > at.engines:
        out.append(
            f"failure.engine: the {name} has {at.engines} engines; given {e!r} (allowed: 0 to {at.engines})"
        )
    return out
