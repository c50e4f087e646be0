"""The operator panel's fields: which scenario values it edits, and how (no viser here).

The panel edits a draft: the raw scenario dict. Every edit is validated by the same pydantic
model as a scenario file (`dynamics.scenario.scenario_from_dict`); its messages are mapped
back to the fields they name, to be shown beside the controls. A number is typed as text and
read here (`parse_number`): what is not a number is refused with a message and the draft
keeps its value (a browser's number box would have read "1e12" as 112). The mass has one
range, its aircraft type's (`mass_range_text`), in its hint and in its message.
"""

from __future__ import annotations

import copy
import math
import re
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any, Literal

from dynamics.atmosphere import isa_temperature_k
from dynamics.catalog import aircraft_type, known_aircraft
from dynamics.scenario import Scenario
from dynamics.scenario_fields import choices, field_range
from dynamics.scenario_input import ScenarioError, get_dotted, scenario_from_dict, set_dotted
from services.energy_tuning import present_gains
from services.takeoff_run import effective_scenario, monitor_config

Kind = Literal["number", "dropdown", "checkbox", "optional"]
"""number: a number typed as text; optional: one that may be left empty (None)."""

_NUMBER = re.compile(r"[+-]?(\d+(\.\d*)?|\.\d+)([eE][+-]?\d+)?")


def parse_number(text: str) -> float | None:
    """A typed number ("90000", "-2.5", "1e5"), or None for anything else ("abc", "12abc",
    "1,5", "inf"): never another value than the one written."""
    t = text.strip()
    if not _NUMBER.fullmatch(t):
        return None
    v = float(t)
    return v if math.isfinite(v) else None


def number_text(v: Any) -> str:
    """What a number box shows for a draft's value: whole numbers without a point, others to
    the last digit they hold ("" for None)."""
    if v is None:
        return ""
    if isinstance(v, bool) or not isinstance(v, int | float):
        return str(v)
    f = float(v)
    return str(int(f)) if f.is_integer() and abs(f) < 1e15 else repr(f)


def shows(text: str, v: Any) -> bool:
    """Whether a number box's text stands for a draft's value ("95000.0" for 95000, "" for
    None)."""
    typed = parse_number(text)
    if typed is not None and isinstance(v, int | float) and not isinstance(v, bool):
        return typed == float(v)
    return text.strip() == number_text(v)


def mass_range_text(aircraft: Any) -> str | None:
    """The gross mass an aircraft type accepts, naming the type, in kg and t ("the tu204's
    range, 62000 to 115000 kg (62–115 t)"); None for an unknown type."""
    if not isinstance(aircraft, str) or aircraft not in known_aircraft():
        return None
    at = aircraft_type(aircraft)
    lo, hi = at.min_takeoff_mass_kg, at.max_accepted_mass_kg
    return f"the {aircraft}'s range, {lo:.0f} to {hi:.0f} kg ({lo / 1e3:g}\u2013{hi / 1e3:g} t)"


MASS_KEY = "mass.gross_kg"


@dataclass
class FieldSpec:
    """One control of the operator panel."""

    key: str  # the scenario's dotted key this control stands for (messages name it)
    label: str
    kind: Kind = "number"
    group: str = "Aircraft"
    options: tuple[str, ...] = ()
    hint: str = ""
    # for controls that are not one plain scenario value: read and write the draft
    read: Callable[[dict[str, Any], Scenario | None], Any] | None = None
    write: Callable[[dict[str, Any], Any], None] | None = None
    also: tuple[str, ...] = ()  # further keys whose messages belong beside this control

    def value(self, draft: dict[str, Any], effective: Scenario | None) -> Any:
        """The value the control shows for a draft (effective: the validated scenario in effect)."""
        if self.read is not None:
            return self.read(draft, effective)
        v = get_dotted(draft, self.key)
        if v is None and effective is not None:
            v = get_dotted(effective.model_dump(mode="python"), self.key)
        if v is None:
            v = get_dotted(Scenario().model_dump(mode="python"), self.key)
        return v

    def apply(self, draft: dict[str, Any], value: Any) -> None:
        """Write the control's value into the draft."""
        if self.write is not None:
            self.write(draft, value)
        else:
            set_dotted(draft, self.key, value, remove_none=True)

    def range_text(self, draft: dict[str, Any]) -> str:
        """The allowed range of the control's value for a draft, as text ("" if none): the
        mass its aircraft type's, any other the one declared on the scenario field."""
        if self.key == MASS_KEY:
            rng_text = mass_range_text(draft.get("aircraft", Scenario().aircraft))
            if rng_text:
                return rng_text
        rng = field_range(tuple(self.key.split(".")))
        return f"{rng[0]} to {rng[1]}" if rng else ""

    def hint_text(self, draft: dict[str, Any]) -> str:
        """The control's hint for a draft: its own words and its allowed range."""
        rng = self.range_text(draft)
        return "; ".join(t for t in (self.hint, f"allowed: {rng}" if rng else "") if t)


ENGINE_OPTIONS = ("none", "1 (left)", "2 (right)")
TRIGGERS = ("at V1", "at time, s", "at speed, km/h", "at position, m")
_TRIGGER_KEYS = {
    "at time, s": "failure.at_time_s",
    "at speed, km/h": "failure.at_speed_kmh",
    "at position, m": "failure.at_position_m",
}
TEMP_MODES = ("ISA deviation", "OAT")
CORRECTION_ORDER = tuple(reversed(choices("prediction.correction")))
"""The corrections as the panel lists them: the stand's own first, the raw formula last."""


def _temp_mode_read(d: dict[str, Any], _e: Scenario | None) -> str:
    return "OAT" if get_dotted(d, "weather.oat_c") is not None else "ISA deviation"


def _isa_c(d: dict[str, Any]) -> float:
    """ISA temperature at the draft's airfield elevation, degC."""
    elev = get_dotted(d, "airfield.elevation_m")
    return isa_temperature_k(float(elev) if isinstance(elev, int | float) else 0.0) - 273.15


def _temp_mode_write(d: dict[str, Any], v: Any) -> None:
    """Switch between ISA deviation and OAT keeping the same air (converted at the elevation)."""
    oat = get_dotted(d, "weather.oat_c")
    dev = get_dotted(d, "weather.isa_dev_c")
    if v == "OAT" and oat is None:
        dev_c = float(dev) if isinstance(dev, int | float) else 0.0
        set_dotted(d, "weather.oat_c", round(_isa_c(d) + dev_c, 2), remove_none=True)
        set_dotted(d, "weather.isa_dev_c", None, remove_none=True)
    elif v != "OAT" and oat is not None:
        oat_c = float(oat) if isinstance(oat, int | float) else _isa_c(d)
        set_dotted(d, "weather.isa_dev_c", round(oat_c - _isa_c(d), 2), remove_none=True)
        set_dotted(d, "weather.oat_c", None, remove_none=True)


def _temp_read(d: dict[str, Any], _e: Scenario | None) -> float:
    oat = get_dotted(d, "weather.oat_c")
    if oat is not None:
        return float(oat)
    v = get_dotted(d, "weather.isa_dev_c")
    return float(v) if v is not None else 0.0


def _temp_write(d: dict[str, Any], v: Any) -> None:
    if get_dotted(d, "weather.oat_c") is not None:
        set_dotted(d, "weather.oat_c", v, remove_none=True)
    else:
        set_dotted(d, "weather.isa_dev_c", v, remove_none=True)


def _engine_read(d: dict[str, Any], _e: Scenario | None) -> str:
    e = get_dotted(d, "failure.engine") or 0
    return ENGINE_OPTIONS[e] if isinstance(e, int) and 0 <= e < len(ENGINE_OPTIONS) else str(e)


def _engine_write(d: dict[str, Any], v: Any) -> None:
    e = ENGINE_OPTIONS.index(v) if v in ENGINE_OPTIONS else 0
    set_dotted(d, "failure.engine", e or None, remove_none=True)
    if not e:  # no failure: no trigger left to check
        for key in (*_TRIGGER_KEYS.values(), "failure.at_v1"):
            set_dotted(d, key, None, remove_none=True)
        return
    if e and _trigger_read(d, None) == "at V1" and not get_dotted(d, "failure.at_v1"):
        set_dotted(d, "failure.at_v1", True, remove_none=True)


def _trigger_read(d: dict[str, Any], _e: Scenario | None) -> str:
    for name, key in _TRIGGER_KEYS.items():
        if get_dotted(d, key) is not None:
            return name
    return "at V1"


TRIGGER_DEFAULTS = {"at time, s": 15.0, "at speed, km/h": 150.0, "at position, m": 500.0}
"""What a newly chosen trigger starts from (a number of one kind is not one of another)."""


def _trigger_write(d: dict[str, Any], v: Any) -> None:
    if v == _trigger_read(d, None) and (v == "at V1") == bool(get_dotted(d, "failure.at_v1")):
        return
    for key in (*_TRIGGER_KEYS.values(), "failure.at_v1"):
        set_dotted(d, key, None, remove_none=True)
    if v == "at V1":
        if get_dotted(d, "failure.engine"):
            set_dotted(d, "failure.at_v1", True, remove_none=True)
    else:
        set_dotted(d, _TRIGGER_KEYS[v], TRIGGER_DEFAULTS[v], remove_none=True)


def _trigger_value_read(d: dict[str, Any], _e: Scenario | None) -> float | None:
    for key in _TRIGGER_KEYS.values():
        v = get_dotted(d, key)
        if v is not None:
            return float(v)
    return 0.0


def _trigger_value_write(d: dict[str, Any], v: Any) -> None:
    name = _trigger_read(d, None)
    if name in _TRIGGER_KEYS:
        set_dotted(d, _TRIGGER_KEYS[name], v, remove_none=True)


def _correction_read(d: dict[str, Any], e: Scenario | None) -> str:
    v = get_dotted(d, "prediction.correction")
    if v is not None:
        return str(v)
    return monitor_config(e or Scenario()).correction


def _flaps_read(d: dict[str, Any], e: Scenario | None) -> float:
    v = get_dotted(d, "procedure.flaps_deg")
    if v is not None:
        return float(v)
    return float(aircraft_type((e or Scenario()).aircraft).takeoff_flaps_deg)


def _declared_read(key: str) -> Callable[[dict[str, Any], Scenario | None], float]:
    def read(d: dict[str, Any], e: Scenario | None) -> float:
        v = get_dotted(d, f"airfield.{key}")
        if v is not None:
            return float(v)
        rl = get_dotted(d, "airfield.runway_length_m")
        return float(rl if rl is not None else (e or Scenario()).airfield.runway_length_m)

    return read


def _coef_field(name: str) -> FieldSpec:
    key = f"prediction.coefficients.{name}"

    def read(d: dict[str, Any], e: Scenario | None) -> float:
        v = get_dotted(d, key)
        if v is not None:
            return float(v)
        sc = e or Scenario()
        return float(monitor_config(sc).coefficients.get(name, 0.0))

    return FieldSpec(
        key, name, group="Prediction", read=read, hint=f"correction coefficient {name}"
    )


def model_hint(key: str) -> str:
    """The description declared on a dotted scenario field ("" if none)."""
    cls: Any = Scenario
    info = None
    for part in key.split("."):
        fields_of = getattr(cls, "model_fields", None)
        if not fields_of or part not in fields_of:
            return ""
        info = fields_of[part]
        cls = info.annotation
    return (info.description or "") if info is not None else ""


def _nav_field(name: str, label: str, kind: Kind = "number") -> FieldSpec:
    """A control of the Navigation folder: its hint and options from the scenario model."""
    key = f"prediction.navigation.{name}"
    hint = model_hint(key) + ("; an empty box leaves it unset" if kind == "optional" else "")
    options = choices(key) if kind == "dropdown" else ()
    return FieldSpec(key, label, kind, group="Navigation", options=options, hint=hint)


def _unit_temperature_read(d: dict[str, Any], e: Scenario | None) -> float:
    v = get_dotted(d, "prediction.sensor_temperature_c")
    return float(v) if v is not None else round((e or Scenario()).unit_power_up_c, 1)


def _energy_field(name: str, label: str, hint: str) -> FieldSpec:
    key = f"energy_control.{name}"

    def read(d: dict[str, Any], e: Scenario | None) -> float:
        v = get_dotted(d, key)
        if v is not None:
            return float(v)
        return float(present_gains(e or Scenario()).get(name, 0.0))

    return FieldSpec(key, label, group="Energy control", read=read, hint=hint)


def panel_fields(aircraft: list[str], coefficient_names: list[str]) -> list[FieldSpec]:
    """The operator panel's controls, in order, grouped (paper Fig. 3)."""
    f = [
        FieldSpec(
            "aircraft",
            "Aircraft",
            "dropdown",
            options=tuple(aircraft),
            hint="; ".join(f"{n}: {aircraft_type(n).speeds_status}" for n in aircraft),
        ),
        FieldSpec("mass.gross_kg", "Mass, kg"),
        FieldSpec("mass.cg_mac", "CG, fraction of MAC"),
        FieldSpec("engines.thrust_factor", "Thrust, delivered / rated"),
        FieldSpec(
            "weather.temperature_mode",
            "Temperature given as",
            "dropdown",
            group="Climate",
            options=TEMP_MODES,
            read=_temp_mode_read,
            write=_temp_mode_write,
            also=("weather.oat_c",),
        ),
        FieldSpec(
            "weather.isa_dev_c",
            "Temperature, degC",
            group="Climate",
            read=_temp_read,
            write=_temp_write,
            also=("weather.oat_c",),
            hint="ISA deviation or OAT, as chosen above",
        ),
        FieldSpec("weather.qnh_hpa", "QNH, hPa", group="Climate"),
        FieldSpec("weather.wind_speed_mps", "Wind, m/s", group="Climate"),
        FieldSpec("weather.wind_from_deg", "Wind from, deg", group="Climate"),
        FieldSpec(
            "weather.turbulence",
            "Turbulence",
            "dropdown",
            group="Climate",
            options=choices("weather.turbulence"),
        ),
        FieldSpec("weather.gust_mps", "Gusts (sigma), m/s", group="Climate"),
        FieldSpec("airfield.elevation_m", "Elevation, m", group="Airfield"),
        FieldSpec("airfield.runway_length_m", "Runway (TORA), m", group="Airfield"),
        FieldSpec("airfield.toda_m", "TODA, m", group="Airfield", read=_declared_read("toda_m")),
        FieldSpec("airfield.asda_m", "ASDA, m", group="Airfield", read=_declared_read("asda_m")),
        FieldSpec("airfield.runway_heading_deg", "Heading, deg", group="Airfield"),
        FieldSpec(
            "airfield.surface",
            "Surface",
            "dropdown",
            group="Airfield",
            options=choices("airfield.surface"),
        ),
        FieldSpec("obstacle.height_m", "Obstacle height, m", group="Obstacle"),
        FieldSpec("obstacle.distance_m", "Obstacle past runway end, m", group="Obstacle"),
        FieldSpec(
            "procedure.style",
            "Procedure",
            "dropdown",
            group="Procedure",
            options=choices("procedure.style"),
        ),
        FieldSpec("procedure.flaps_deg", "Flaps, deg", group="Procedure", read=_flaps_read),
        FieldSpec(
            "procedure.v1_rule",
            "V1 rule",
            "dropdown",
            group="Procedure",
            options=choices("procedure.v1_rule"),
        ),
        FieldSpec(
            "procedure.climb_speed_increment_kt",
            "Climb speed above V2, kt",
            group="Procedure",
        ),
        FieldSpec("procedure.rotation_rate_dps", "Rotation rate, deg/s", group="Procedure"),
        FieldSpec(
            "failure.engine",
            "Engine failure",
            "dropdown",
            group="Engine failure",
            options=ENGINE_OPTIONS,
            read=_engine_read,
            write=_engine_write,
            also=("failure",),
        ),
        FieldSpec(
            "failure.trigger",
            "Fails",
            "dropdown",
            group="Engine failure",
            options=TRIGGERS,
            read=_trigger_read,
            write=_trigger_write,
        ),
        FieldSpec(
            "failure.at_time_s",
            "Trigger value",
            group="Engine failure",
            read=_trigger_value_read,
            write=_trigger_value_write,
            also=tuple(_TRIGGER_KEYS.values()),
            hint="seconds from brake release, km/h CAS or runway metres, as chosen above",
        ),
        FieldSpec("reject.enabled", "Reject on failure", "checkbox", group="Engine failure"),
        FieldSpec(
            "energy_control.enabled",
            "Energy control in the air",
            "checkbox",
            group="Energy control",
        ),
        _energy_field("kh", "Kh, 1/s", "height-error gain of the energy control"),
        _energy_field("kv", "Kv, 1/s", "speed-error gain of the energy control"),
        FieldSpec(
            "prediction.correction",
            "Correction",
            "dropdown",
            group="Prediction",
            options=CORRECTION_ORDER,
            read=_correction_read,
        ),
        *[_coef_field(n) for n in coefficient_names],
        FieldSpec(
            "prediction.sensor",
            "Unit grade",
            "dropdown",
            group="Inertial unit",
            options=choices("prediction.sensor"),
            hint="ideal: the model's truth; ms9010, adxl326: MEMS; hg9900: navigation grade",
        ),
        FieldSpec(
            "prediction.sensor_temperature_c",
            "Unit temperature at power-up, °C",
            group="Inertial unit",
            read=_unit_temperature_read,
            hint="unset: the outside air's",
        ),
        FieldSpec(
            "prediction.sensor_temperature_rate_c_per_min",
            "Unit temperature change, °C/min",
            group="Inertial unit",
        ),
        FieldSpec("prediction.standing_s", "Standing before the roll, s", group="Inertial unit"),
        FieldSpec(
            "prediction.power_up_compensation",
            "Power-up compensation",
            "checkbox",
            group="Inertial unit",
        ),
        FieldSpec(
            "sim.seed",
            "Seed",
            group="Inertial unit",
            hint="draws the unit's errors (nothing else: the gusts have their own seed)",
        ),
        _nav_field("mode", "Navigation mode", "dropdown"),
        _nav_field("air_data", "Air-data grade", "dropdown"),
        _nav_field("satellite_noise_m", "Satellite noise (1 sigma), m"),
        _nav_field("satellite_rate_hz", "Satellite rate, Hz"),
        _nav_field("satellite_latency_s", "Satellite latency, s"),
        _nav_field("dropout_start_s", "Satellite dropout start, s", "optional"),
        _nav_field("dropout_s", "Satellite dropout length, s"),
    ]
    return f


@dataclass
class Draft:
    """The scenario being composed: a raw dict, validated on every edit."""

    data: dict[str, Any]
    scenario: Scenario | None = None  # the last valid state of the draft
    problems: list[str] = field(default_factory=list)
    refused: dict[str, str] = field(default_factory=dict)  # key: why its typed text was refused

    @classmethod
    def of(cls, sc: Scenario) -> Draft:
        """A draft holding a valid scenario."""
        d = cls(sc.model_dump(mode="python", exclude_none=True))
        d.validate()
        return d

    def edit(self, spec: FieldSpec, value: Any) -> bool:
        """Apply one control's value and validate; a number control's text is read first, and
        what is not a number is refused (a message, the draft's value kept). True when valid."""
        if spec.kind in ("number", "optional") and isinstance(value, str):
            v = parse_number(value)
            if v is None and not (spec.kind == "optional" and not value.strip()):
                kept = number_text(spec.value(self.data, self.scenario)) or "unset"
                rng = spec.range_text(self.data)
                self.refused[spec.key] = (
                    f"{spec.key}: {value.strip()!r} is not a number; {kept} kept"
                    + (f"; allowed: {rng}" if rng else "")
                )
                return self.validate()
            value = int(v) if v is not None and spec.key == "sim.seed" and v.is_integer() else v
        self.refused.pop(spec.key, None)
        spec.apply(self.data, value)
        return self.validate()

    def validate(self) -> bool:
        """Check the draft with the scenario model; True when it is valid (and no typed entry
        is refused)."""
        try:
            sc = scenario_from_dict(copy.deepcopy(self.data))
            effective_scenario(sc)  # its coefficients against the defaults file's correction
            self.scenario = sc
            self.problems = []
        except ScenarioError as exc:
            self.problems = self._one_mass_range(exc.problems)
        return self.valid

    def _one_mass_range(self, problems: list[str]) -> list[str]:
        """The mass's messages (the field's bounds, the type's range) as one, naming the
        type's range as its hint does."""
        rng = mass_range_text(self.data.get("aircraft", Scenario().aircraft))
        mass = [p for p in problems if p.partition(":")[0].strip() == MASS_KEY]
        if not mass or rng is None:
            return problems
        m = get_dotted(self.data, MASS_KEY)
        one = f"{MASS_KEY}: given {m!r}; allowed: {rng}"
        at = problems.index(mass[0])
        rest = [p for p in problems if p not in mass]
        return [*rest[:at], one, *rest[at:]]

    @property
    def valid(self) -> bool:
        """No problems with the present draft, and no typed entry refused."""
        return not self.problems and not self.refused

    def problems_for(self, spec: FieldSpec) -> list[str]:
        """The messages that name this control's scenario keys."""
        keys = (spec.key, *spec.also)
        out = [self.refused[spec.key]] if spec.key in self.refused else []
        for p in self.problems:
            loc, _, text = p.partition(":")
            loc = loc.strip()
            if any(
                loc == k or loc.startswith(k + ".") for k in keys
            ) or any(  # a check of the whole table that names this field first
                k.startswith(loc + ".") and text.strip().startswith(k.rsplit(".", 1)[1])
                for k in keys
            ):
                out.append(p)
        return out

    def unplaced(self, specs: list[FieldSpec]) -> list[str]:
        """Messages no control claims (shown at the start button)."""
        placed = {p for s in specs for p in self.problems_for(s)}
        return [p for p in self.problems if p not in placed]
