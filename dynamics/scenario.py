"""The takeoff scenario: one pydantic model for files, the command line, the browser and the API.

All values are SI (or degrees, hPa, kt-free): the edges convert. Unknown keys are errors.
"""

from __future__ import annotations

import hashlib
import json
import tomllib
from pathlib import Path
from typing import Annotated, Any, Literal

from pydantic import BaseModel, ConfigDict, Field, ValidationError, field_validator, model_validator


class _Strict(BaseModel):
    model_config = ConfigDict(extra="forbid", validate_assignment=True)


class Mass(_Strict):
    """Gross mass and centre of gravity."""

    gross_kg: Annotated[
        float, Field(ge=40_000.0, le=400_000.0, description="takeoff gross mass, kg")
    ] = 90_000.0
    cg_mac: Annotated[
        float,
        Field(
            ge=0.10, le=0.50, description="CG position, fraction of the MAC from its leading edge"
        ),
    ] = 0.35


class Airfield(_Strict):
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


class Weather(_Strict):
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
    gust_dist: Literal["normal", "uniform"] = Field(
        default="normal", description="distribution of the gust process's driving noise"
    )


class Obstacle(_Strict):
    """The obstacle ahead: height above the runway-end elevation, distance past the runway end."""

    height_m: Annotated[float, Field(ge=0.0, le=300.0, description="obstacle height, m")] = 100.0
    distance_m: Annotated[
        float,
        Field(ge=0.0, le=10_000.0, description="distance from the runway end to the obstacle, m"),
    ] = 1000.0


class Procedure(_Strict):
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
            ge=40_000.0,
            le=400_000.0,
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


class Failure(_Strict):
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


class Reject(_Strict):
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


class PredictionSettings(_Strict):
    """The takeoff monitor: correction, filter, event persistence, accelerometer."""

    correction: Literal["raw", "printed", "fixed", "energy"] | None = Field(
        default=None, description="correction of the raw prediction (None: the defaults file)"
    )
    coefficients: dict[str, float] = Field(
        default_factory=dict, description="correction coefficients; override the defaults file"
    )
    filter_tau_s: Annotated[
        float, Field(ge=0.0, le=5.0, description="n_x low-pass time constant, s")
    ] = 0.5
    persistence_s: Annotated[
        float, Field(ge=0.0, le=5.0, description="D <= 0 must hold this long for X_TVV, s")
    ] = 0.5
    sensor: Literal["ideal", "mems"] = "ideal"
    sensor_bias_mg: Annotated[
        float | None,
        Field(ge=0.0, le=50.0, description="accelerometer bias sigma (drawn per run), mg"),
    ] = None
    sensor_noise_mg: Annotated[
        float | None,
        Field(ge=0.0, le=50.0, description="accelerometer white noise sigma per sample, mg"),
    ] = None
    sensor_dist: Literal["normal", "uniform"] = Field(
        default="normal",
        description="distribution of the accelerometer's bias and noise draws (same sigma)",
    )


class Engines(_Strict):
    """The engines as installed on this aircraft, against the model's rating."""

    thrust_factor: Annotated[
        float,
        Field(
            ge=0.8,
            le=1.15,
            description="delivered thrust over the model's rated thrust (engine scatter, wear)",
        ),
    ] = 1.0


class EnergyControl(_Strict):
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


class Sim(_Strict):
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
        int, Field(ge=0, le=2**31 - 1, description="seed of the run's random draws")
    ] = 0
    fly_past_obstacle_m: Annotated[
        float, Field(ge=0.0, le=20_000.0, description="keep flying this far past the obstacle, m")
    ] = 0.0


class RandomFactor(_Strict):
    """One random factor of a statistical campaign: its level (one standard deviation) and kind."""

    sigma: Annotated[float, Field(ge=0.0, le=1000.0, description="one standard deviation")]
    kind: Literal["normal", "uniform"] = "normal"


class RandomTable(_Strict):
    """Random factors of a campaign beyond mass and CG (units in the names; None: not drawn)."""

    temperature_c: RandomFactor | None = None
    wind_mps: RandomFactor | None = None
    wind_direction_deg: RandomFactor | None = None
    friction_pct: RandomFactor | None = None
    nx_bias_mg: RandomFactor | None = Field(
        default=None, description="accelerometer bias: drawn per trial from this sigma"
    )
    nx_noise_mg: RandomFactor | None = Field(
        default=None, description="accelerometer white noise sigma per sample"
    )
    thrust_pct: RandomFactor | None = Field(
        default=None, description="thrust scatter of the engines, % of the rated thrust"
    )
    gust_mps: RandomFactor | None = Field(
        default=None, description="gust standard deviation; each trial its own gust history"
    )

    @model_validator(mode="after")
    def _one_sensor_kind(self) -> RandomTable:
        b, n = self.nx_bias_mg, self.nx_noise_mg
        if b is not None and n is not None and b.kind != n.kind:
            raise ValueError(
                f"nx_bias_mg.kind ({b.kind}) and nx_noise_mg.kind ({n.kind}) differ: "
                "the accelerometer has one distribution (allowed: the same kind for both)"
            )
        return self


class Bound(_Strict):
    """Accepted range of one summary figure, inclusive: min, max or both (SI, as the figure)."""

    min: Annotated[float | None, Field(allow_inf_nan=False, description="lowest accepted")] = None
    max: Annotated[float | None, Field(allow_inf_nan=False, description="highest accepted")] = None

    @model_validator(mode="before")
    @classmethod
    def _known_keys(cls, data: Any) -> Any:
        if isinstance(data, dict) and (unknown := sorted(set(data) - {"min", "max"})):
            raise ValueError(
                f"unknown key {', '.join(map(repr, unknown))} (allowed keys here: min, max)"
            )
        return data

    @model_validator(mode="after")
    def _ordered(self) -> Bound:
        if self.min is None and self.max is None:
            raise ValueError("a bound needs min, max or both (allowed keys here: min, max)")
        if self.min is not None and self.max is not None and self.min > self.max:
            raise ValueError(f"min {self.min:g} is above max {self.max:g} (allowed: min <= max)")
        return self


class Expect(_Strict):
    """What `python -m app check` requires of the run's summary: its outcome, flags and bounds
    on its figures (a bound on a figure that comes out null fails). Not part of the run."""

    outcome: (
        Literal[
            "cleared",
            "obstacle_strike",
            "overrun",
            "rejected_stopped",
            "rejected_overrun",
            "diverged",
            "runway_excursion",
            "timeout",
        ]
        | None
    ) = None
    over_mtow: bool | None = None
    tail_strike: bool | None = None
    possible_from_start: bool | None = None
    truth_possible_from_start: bool | None = None
    truth_possible: bool | None = None
    tvv_scored: bool | None = None
    mass_kg: Bound | None = None
    cg_mac: Bound | None = None
    flaps_deg: Bound | None = None
    thrust_fraction: Bound | None = None
    vsr_mps: Bound | None = None
    v1_mps: Bound | None = None
    vr_mps: Bound | None = None
    v2_mps: Bound | None = None
    v2_true_mps: Bound | None = None
    vmcg_mps: Bound | None = None
    x_v1_m: Bound | None = None
    x_vr_m: Bound | None = None
    x_liftoff_m: Bound | None = None
    v_liftoff_mps: Bound | None = None
    x_35ft_m: Bound | None = None
    x_obstacle_m: Bound | None = None
    obstacle_clearance_m: Bound | None = None
    e_req_m: Bound | None = None
    x_energy_m: Bound | None = None
    min_speed_after_liftoff_mps: Bound | None = None
    min_speed_after_35ft_mps: Bound | None = None
    max_lateral_deviation_ground_m: Bound | None = None
    headwind_mps: Bound | None = None
    crosswind_mps: Bound | None = None
    isa_dev_c: Bound | None = None
    sim_time_s: Bound | None = None
    steps: Bound | None = None
    x_tvv_m: Bound | None = None
    x_dp_true_m: Bound | None = None
    tvv_error_m: Bound | None = None
    lead_m: Bound | None = None
    lead_true_m: Bound | None = None
    runway_reserve_m: Bound | None = None
    d_v1_error_at_tvv_m: Bound | None = None
    d_vr_error_at_tvv_m: Bound | None = None
    d_v1_error_rms_m: Bound | None = None
    d_vr_error_rms_m: Bound | None = None
    x_dp_error_rms_m: Bound | None = None
    first_nogo_x_m: Bound | None = None
    first_nogo_t_s: Bound | None = None
    stop_margin_at_v1_m: Bound | None = None

    @model_validator(mode="before")
    @classmethod
    def _known_keys(cls, data: Any) -> Any:
        if isinstance(data, dict) and (unknown := sorted(set(data) - set(cls.model_fields))):
            raise ValueError(
                f"unknown key {', '.join(map(repr, unknown))} "
                f"(allowed keys here: {', '.join(cls.model_fields)})"
            )
        return data


class Scenario(_Strict):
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

    @field_validator("aircraft", mode="before")
    @classmethod
    def _aircraft_str(cls, v: Any) -> Any:
        return str(v) if isinstance(v, int) and not isinstance(v, bool) else v

    @field_validator("aircraft")
    @classmethod
    def _aircraft_known(cls, v: str) -> str:
        from dynamics.catalog import known_aircraft

        names = known_aircraft()
        if v not in names:
            raise ValueError(f"unknown aircraft; allowed: {', '.join(sorted(names))}")
        return v

    @model_validator(mode="after")
    def _type_limits(self) -> Scenario:
        problems = type_problems(self.model_dump())
        if problems:
            raise ValueError("\n".join(problems))
        return self

    def content_hash(self) -> str:
        """SHA-256 of the canonical JSON of the scenario, its [expect] left out (16 hex digits)."""
        data = self.model_dump(mode="json", exclude={"expect"})
        blob = json.dumps(data, sort_keys=True, separators=(",", ":"))
        return hashlib.sha256(blob.encode()).hexdigest()[:16]


def type_problems(data: dict[str, Any]) -> list[str]:
    """Checks that depend on the aircraft type (mass range, engine count) on a raw scenario dict."""
    from dynamics.catalog import aircraft_type, known_aircraft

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
    fail = data.get("failure", {})
    e = fail.get("engine", 0) if isinstance(fail, dict) else None
    if isinstance(e, int) and not isinstance(e, bool) and e > at.engines:
        out.append(
            f"failure.engine: the {name} has {at.engines} engines; given {e!r} (allowed: 0 to {at.engines})"
        )
    return out


class ScenarioError(Exception):
    """Bad scenario input; carries one message per problem."""

    def __init__(self, problems: list[str]) -> None:
        super().__init__("\n".join(problems))
        self.problems = problems


def _fmt_loc(loc: tuple[Any, ...]) -> str:
    return ".".join(str(p) for p in loc) if loc else "(scenario)"


def field_range(
    loc: tuple[Any, ...], root: type[BaseModel] | None = None
) -> tuple[Any, Any] | None:
    """The (low, high) bounds declared on a scenario field, or None."""
    cls: Any = root or Scenario
    info = None
    for part in loc:
        fields = getattr(cls, "model_fields", None)
        if not fields or part not in fields:
            return None
        info = fields[part]
        cls = info.annotation
    if info is None:
        return None
    lo = hi = None
    for m in info.metadata:
        if hasattr(m, "ge"):
            lo = m.ge
        elif hasattr(m, "gt"):
            lo = f">{m.gt}"
        if hasattr(m, "le"):
            hi = m.le
        elif hasattr(m, "lt"):
            hi = f"<{m.lt}"
    return (lo, hi) if lo is not None or hi is not None else None


def _allowed_keys(loc: tuple[Any, ...]) -> list[str]:
    cls: Any = Scenario
    for part in loc[:-1]:
        fields = getattr(cls, "model_fields", None)
        if not fields or part not in fields:
            return []
        cls = fields[part].annotation
    return list(getattr(cls, "model_fields", {}))


def format_validation_error(err: ValidationError) -> list[str]:
    """One human message per problem: the field, the value given, what is allowed."""
    out: list[str] = []
    for e in err.errors():
        loc = _fmt_loc(tuple(e["loc"]))
        given = e.get("input")
        msg = e["msg"].removeprefix("Value error, ")
        allowed = ""
        if e["type"] == "extra_forbidden":
            msg = "unknown key"
            keys = _allowed_keys(tuple(e["loc"]))
            allowed = f" (allowed keys here: {', '.join(keys)})" if keys else ""
        elif not e["loc"] and e["type"] == "value_error":
            # a scenario-level check: its message already names field, value and range
            out.extend(m for m in msg.split("\n") if m)
            continue
        else:
            rng = field_range(tuple(e["loc"]))
            if rng is not None:
                allowed = f" (allowed: {rng[0]} to {rng[1]})"
        if isinstance(given, dict):  # a check of a whole table: its message names the fields
            out.append(f"{loc}: {msg}{allowed}")
        else:
            out.append(f"{loc}: {msg}; given {given!r}{allowed}")
    return out


def _set_dotted(data: dict[str, Any], key: str, value: Any) -> None:
    parts = key.split(".")
    cur = data
    for p in parts[:-1]:
        nxt = cur.setdefault(p, {})
        if not isinstance(nxt, dict):
            raise ScenarioError([f"{key}: {p} is not a table"])
        cur = nxt
    cur[parts[-1]] = value


def parse_set_value(text: str) -> Any:
    """Parse a --set value: TOML scalar syntax (numbers, true/false, quoted strings), else a bare string."""
    try:
        return tomllib.loads(f"v = {text}")["v"]
    except tomllib.TOMLDecodeError:
        return text


def apply_overrides(data: dict[str, Any], overrides: list[str]) -> dict[str, Any]:
    """Apply KEY=VALUE dotted overrides to a raw scenario dict (in place, returned)."""
    problems = []
    for item in overrides:
        if "=" not in item:
            problems.append(f"--set {item!r}: expected KEY=VALUE")
            continue
        key, text = item.split("=", 1)
        key = key.strip()
        if not key:
            problems.append(f"--set {item!r}: empty key")
            continue
        try:
            _set_dotted(data, key, parse_set_value(text.strip()))
        except ScenarioError as exc:
            problems.extend(exc.problems)
    if problems:
        raise ScenarioError(problems)
    return data


def derive(sc: Scenario, changes: dict[str, Any]) -> Scenario:
    """A validated copy of a scenario with dotted-key changes, e.g. {"failure.engine": 1}."""
    data = sc.model_dump(mode="python")
    for k, v in changes.items():
        _set_dotted(data, k, v)
    return scenario_from_dict(data)


def scenario_from_dict(data: dict[str, Any]) -> Scenario:
    """Validate a raw dict into a Scenario, raising ScenarioError with one message per problem."""
    try:
        return Scenario.model_validate(data)
    except ValidationError as err:
        problems = format_validation_error(err)
        # the type checks run only on a valid model: add theirs so all problems show at once
        named = {q.split(":", 1)[0] for q in problems}
        problems.extend(q for q in type_problems(data) if q.split(":", 1)[0] not in named)
        raise ScenarioError(problems) from None


def load_scenario_dict(path: Path) -> dict[str, Any]:
    """Read a TOML scenario file into a raw dict, raising ScenarioError when unreadable or not TOML."""
    try:
        text = path.read_text(encoding="utf-8")
    except OSError as exc:
        raise ScenarioError([f"{path}: cannot read: {exc.strerror}"]) from None
    except UnicodeDecodeError:
        raise ScenarioError([f"{path}: not a UTF-8 text file"]) from None
    try:
        return tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise ScenarioError([f"{path}: not valid TOML: {exc}"]) from None


def load_scenario(path: Path, overrides: list[str] | None = None) -> Scenario:
    """Load, override and validate a scenario file."""
    data = load_scenario_dict(path)
    return scenario_from_dict(apply_overrides(data, overrides or []))
