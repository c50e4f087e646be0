"""The inertial unit's settings in a scenario: the grades and interpolation rules it may name,
and the earlier accelerometer's keys, refused with what replaces them."""

from __future__ import annotations

from typing import Any, Literal, get_args

from dynamics.atmosphere import isa_temperature_k
from sensors.temperature_grid import T_MAX_DEGC, T_MIN_DEGC

SensorGrade = Literal["ideal", "ms9010", "adxl326", "hg9900"]
"""The inertial unit's grades (sensors.grades.GRADES, one name each)."""
SENSOR_GRADES: tuple[str, ...] = get_args(SensorGrade)
Interpolation = Literal["linear", "lagrange", "spline", "polynomial"]
"""How a unit's calibration is interpolated in temperature (sensors.interpolation.METHODS)."""
_GRADE_WORD = (
    "replaced by prediction.sensor, a grade of inertial unit whose errors each run draws "
    "from its seed"
)
REPLACED_SENSOR_KEYS: dict[str, str] = {
    "sensor_bias_mg": f"the accelerometer bias sigma is {_GRADE_WORD} (allowed: remove the key)",
    "sensor_noise_mg": f"the accelerometer noise sigma is {_GRADE_WORD} (allowed: remove the key)",
    "sensor_dist": f"the distribution of the accelerometer's draws is {_GRADE_WORD} "
    "(allowed: remove the key)",
}
"""The earlier accelerometer's keys and what replaces them."""
REPLACED_RANDOM_KEYS: dict[str, str] = {
    "nx_bias_mg": "the accelerometer bias is replaced by prediction.sensor: each trial draws "
    "its unit's errors from its own seed (allowed: remove the key, set prediction.sensor)",
    "nx_noise_mg": "the accelerometer noise is replaced by prediction.sensor: each trial draws "
    "its unit's errors from its own seed (allowed: remove the key, set prediction.sensor)",
}
"""The earlier campaign's accelerometer factors and what replaces them."""


def retired_prediction_keys(data: dict[str, Any]) -> list[str]:
    """One message per retired accelerometer key or value in a raw [prediction] table."""
    problems = [
        f"prediction.{k}: {REPLACED_SENSOR_KEYS[k]}" for k in data if k in REPLACED_SENSOR_KEYS
    ]
    if data.get("sensor") == "mems":
        problems.append(
            "prediction.sensor: 'mems' (a per-run bias and white noise) is replaced by "
            f"the inertial unit's grades (allowed: {', '.join(SENSOR_GRADES)}; "
            "'ms9010' is the calibrated MEMS unit)"
        )
    return problems


def retired_random_keys(data: dict[str, Any]) -> list[str]:
    """One message per retired accelerometer factor in a raw [random] table."""
    return [f"random.{k}: {v}" for k, v in REPLACED_RANDOM_KEYS.items() if k in data]


def unit_power_up_c(
    given_c: float | None, elevation_m: float, oat_c: float | None, isa_dev_c: float
) -> float:
    """The unit's temperature at power-up: the one given, else the outside air's (the OAT
    given, else ISA at the field's elevation plus the deviation) held within the unit's
    range, degC."""
    if given_c is not None:
        return given_c
    outside = oat_c if oat_c is not None else isa_temperature_k(elevation_m) - 273.15 + isa_dev_c
    return min(T_MAX_DEGC, max(T_MIN_DEGC, outside))


def sensor_problems(
    sensor: str, t0_c: float, rate_c_per_min: float, standing_s: float, max_time_s: float
) -> list[str]:
    """The inertial unit's settings that do not hold together: its temperature over the
    standing time and the longest run (none for the ideal unit or a steady temperature)."""
    if sensor == "ideal" or rate_c_per_min == 0.0:
        return []
    return unit_temperature_problems(t0_c, rate_c_per_min, standing_s + max_time_s)


def unit_temperature_problems(t0_c: float, rate_c_per_min: float, horizon_s: float) -> list[str]:
    """A message when the unit's temperature, from t0_c changing at rate_c_per_min, leaves the
    range it is calibrated over within horizon_s of its power-up (the standing time and the
    longest run); the rate allowed there named."""
    t_end = t0_c + rate_c_per_min * horizon_s / 60.0
    if T_MIN_DEGC <= t_end <= T_MAX_DEGC:
        return []
    lo = (T_MIN_DEGC - t0_c) / horizon_s * 60.0
    hi = (T_MAX_DEGC - t0_c) / horizon_s * 60.0
    return [
        "prediction.sensor_temperature_rate_c_per_min: the unit, powered up at "
        f"{t0_c:.1f} degC, would reach {t_end:.1f} degC within the standing time and "
        f"sim.max_time_s ({horizon_s:.0f} s), outside its calibrated {T_MIN_DEGC:.0f} to "
        f"+{T_MAX_DEGC:.0f} degC; given {rate_c_per_min!r} (allowed here: {lo:.2f} to {hi:.2f})"
    ]
