"""The scenario's navigation table (`[prediction.navigation]`): whether the monitor reads the
model's truth or only what the aircraft measures, and the air data and satellite receiver it
measures with."""

from __future__ import annotations

from typing import Annotated, Literal, get_args

from pydantic import Field, model_validator

from dynamics.strict import Strict

NavigationMode = Literal["ideal", "measured"]
"""ideal: the monitor reads the model's position, speeds, height and wind (the inertial unit's
n_x and force as `prediction.sensor` gives them); measured: only the estimator's outputs."""
NAVIGATION_MODES: tuple[str, ...] = get_args(NavigationMode)
AirDataGrade = Literal["ideal", "adc", "article"]
"""The air data's grades (sensors.pitot_static.AIR_DATA_GRADES)."""
AIR_DATA_GRADES: tuple[str, ...] = get_args(AirDataGrade)


class NavigationSettings(Strict):
    """What the monitor reads its position, speeds, height and wind from."""

    mode: NavigationMode = Field(
        default="ideal",
        description="ideal: the model's position, speeds, height and wind; measured: only the "
        "estimator's, fusing the inertial unit, the air data and the satellite fixes",
    )
    air_data: AirDataGrade = Field(
        default="adc",
        description="the air data in measured mode: ideal (the truth), adc (an air-data "
        "computer after calibration), article (the dead-reckoning article's ±5 % ranges)",
    )
    satellite_noise_m: Annotated[
        float, Field(ge=0.0, le=20.0, description="satellite position noise per axis, 1 sigma, m")
    ] = 2.0
    satellite_velocity_noise_mps: Annotated[
        float, Field(ge=0.0, le=2.0, description="satellite velocity noise per axis, 1 sigma, m/s")
    ] = 0.1
    satellite_rate_hz: Annotated[
        float, Field(ge=1.0, le=20.0, description="satellite fixes per second, Hz")
    ] = 5.0
    satellite_latency_s: Annotated[
        float, Field(ge=0.0, le=1.0, description="from a fix's time of validity to its delivery, s")
    ] = 0.2
    dropout_start_s: Annotated[
        float | None,
        Field(
            ge=0.0, le=600.0, description="run time the satellite fixes stop at, s (unset: none)"
        ),
    ] = None
    dropout_s: Annotated[
        float, Field(ge=0.0, le=120.0, description="how long the satellite fixes stay away, s")
    ] = 0.0

    @model_validator(mode="after")
    def _dropout_whole(self) -> NavigationSettings:
        if self.dropout_s > 0.0 and self.dropout_start_s is None:
            raise ValueError(
                "dropout_s: a dropout needs its start (set dropout_start_s, 0 to 600 s)"
            )
        return self

    @property
    def measured(self) -> bool:
        """True when the monitor reads only the estimator's outputs."""
        return self.mode == "measured"


NAVIGATION_DEFAULTS = NavigationSettings().model_dump(mode="json", exclude_none=True)
"""The table at its defaults, as a scenario's canonical form writes it (`content_hash` leaves
it out: it came after the first stored campaigns)."""
