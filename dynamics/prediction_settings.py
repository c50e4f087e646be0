"""The scenario's [prediction] table: the monitor's correction and its coefficients, the
filter, the event persistence, the accelerometer and the navigation (dynamics.scenario holds
it as `Scenario.prediction`)."""

from __future__ import annotations

from typing import Annotated, Any, Literal, get_args

from pydantic import (
    Field,
    SerializerFunctionWrapHandler,
    model_serializer,
    model_validator,
)

from dynamics.navigation_settings import NavigationSettings
from dynamics.sensor_settings import Interpolation, SensorGrade, retired_prediction_keys
from dynamics.strict import Strict

Correction = Literal["raw", "printed", "fixed", "energy"]
"""The corrections of the raw (constant-n_x) prediction (predictors.correction)."""
CORRECTIONS: tuple[str, ...] = get_args(Correction)

NEUTRAL_COEFFICIENTS: dict[str, dict[str, float]] = {
    "raw": {},
    "printed": {"k0": 1.0, "k1": 1.0},
    "fixed": {"k0": 0.0, "k1": 1.0},
    "energy": {
        "l1": -1.2,
        "l2": 1.2,
        "beta": 0.05,
        "delta": 0.06,
        "delta_t": 0.0,
        "delta0": 0.06,
        "e_scale": 50.0,
        "delta_gear": 0.0,
        "e_gear": 40.0,
        "mu": 0.02,
        "gust_loss": 0.0,
    },
}
"""Each correction's coefficients and their neutral values (the defaults file holds the
calibrated ones; a scenario's own override both)."""


def _coefficient(lo: float, hi: float, text: str) -> Any:
    return Field(default=None, ge=lo, le=hi, allow_inf_nan=False, description=text)


class Coefficients(Strict):
    """The correction's coefficients; None: the defaults file's, else the neutral value.

    Each range is also the box `python -m app calibrate` searches (predictors.calibration).
    """

    k0: float | None = _coefficient(
        0.0, 20.0, "printed / fixed: k0 of k = k1 sqrt(k0 V/V2) / k1 sqrt(k0 + V/V2)"
    )
    k1: float | None = _coefficient(0.1, 5.0, "printed / fixed: the factor k1")
    l1: float | None = _coefficient(-3.0, 1.0, "energy: thrust lapse, linear in Mach")
    l2: float | None = _coefficient(-3.0, 5.0, "energy: thrust lapse, quadratic in Mach")
    beta: float | None = _coefficient(-0.5, 0.5, "energy: drag minus lift relief over (V/V2)^2")
    delta: float | None = _coefficient(-0.2, 0.3, "energy: settled airborne drop of n_x")
    delta_t: float | None = _coefficient(
        -0.3, 0.3, "energy: thrust lapse to the climb, per unit T0/W"
    )
    delta0: float | None = _coefficient(0.0, 0.2, "energy: airborne drop of n_x just after VR")
    e_scale: float | None = _coefficient(
        1.0, 300.0, "energy: energy over which the drop settles, m"
    )
    delta_gear: float | None = _coefficient(0.0, 0.05, "energy: n_x regained when the gear is up")
    e_gear: float | None = _coefficient(
        0.0, 150.0, "energy: energy past VR where the gear comes up, m"
    )
    mu: float | None = _coefficient(0.0, 0.05, "energy: rolling friction")
    gust_loss: float | None = _coefficient(
        -0.01, 0.01, "energy: climb-out energy per ground metre lost in gusts, per m/s of sigma"
    )

    @model_serializer(mode="wrap")
    def _given_only(self, handler: SerializerFunctionWrapHandler) -> dict[str, Any]:
        # a table dumps what was set: files, hashes and the schema's examples stay as written
        return {k: v for k, v in handler(self).items() if v is not None}

    def given(self) -> dict[str, float]:
        """The coefficients set, by name."""
        return {k: v for k, v in self.model_dump().items() if v is not None}


class PredictionSettings(Strict):
    """The takeoff monitor: correction, filter, event persistence, accelerometer."""

    correction: Correction | None = Field(
        default=None, description="correction of the raw prediction (None: the defaults file)"
    )
    coefficients: Coefficients = Field(
        default_factory=lambda: Coefficients(),
        description="correction coefficients; override the defaults file",
    )
    filter_tau_s: Annotated[
        float, Field(ge=0.0, le=5.0, description="n_x low-pass time constant, s")
    ] = 1.0
    persistence_s: Annotated[
        float, Field(ge=0.0, le=5.0, description="D <= 0 must hold this long for X_TVV, s")
    ] = 0.5
    air_speed: Literal["true", "mean_air"] = Field(
        default="mean_air",
        description="the speed the energy is reckoned with: the true airspeed (gusts in it), "
        "or the speed relative to the mean air mass (the mean wind estimated from air data)",
    )
    climb_out: Literal["card", "fitted"] | None = Field(
        default=None,
        description="the energy correction's rest of the path: the data card's roll and "
        "climb-outs, flown in the model for the reported conditions (unset: the same; the "
        "fitted shape where there is no card), or the fitted shape and drop",
    )
    sensor: SensorGrade = Field(
        default="ideal",
        description="the inertial unit the monitor reads (sensors.grades): ideal (the model's "
        "truth), ms9010 (Colibrys MS9010 + STIM-210), adxl326 (ADXL326 + ADXRS646), hg9900 "
        "(navigation grade); each run's unit drawn from sim.seed",
    )
    sensor_temperature_c: Annotated[
        float | None,
        Field(
            ge=-60.0,
            le=70.0,
            description="the inertial unit's temperature at power-up, degC (unset: the outside "
            "air's, held within the unit's -60 to +70 degC)",
        ),
    ] = None
    sensor_temperature_rate_c_per_min: Annotated[
        float, Field(ge=-20.0, le=20.0, description="the unit's temperature change, degC/min")
    ] = 0.0
    standing_s: Annotated[
        float, Field(ge=1.0, le=1800.0, description="at rest before the roll, powered up, s")
    ] = 60.0
    power_up_compensation: bool = Field(
        default=True,
        description="take the zero signals found at rest (known attitude) off the unit's outputs",
    )
    drift_compensation: bool = Field(
        default=True,
        description="the gyros' in-flight drift compensation (the article's eq. 11-17)",
    )
    sensor_interpolation: Interpolation = Field(
        default="linear",
        description="how the unit's calibration is interpolated between its nine temperatures",
    )
    navigation: NavigationSettings = Field(default_factory=lambda: NavigationSettings())

    @model_validator(mode="before")
    @classmethod
    def _refuse_old_sensor(cls, data: Any) -> Any:
        if isinstance(data, dict) and (problems := retired_prediction_keys(data)):
            raise ValueError("; ".join(problems))
        return data


def coefficient_problems(p: PredictionSettings) -> list[str]:
    """Coefficients set that are not the correction's (checked once the correction is known:
    a scenario that leaves it to the defaults file is checked when they are applied)."""
    if p.correction is None:
        return []
    allowed = NEUTRAL_COEFFICIENTS[p.correction]
    return [
        f"prediction.coefficients.{k}: not a coefficient of the {p.correction!r} correction; "
        f"given {v!r} (allowed: {', '.join(allowed) or 'none'})"
        for k, v in p.coefficients.given().items()
        if k not in allowed
    ]
