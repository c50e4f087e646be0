"""A statistical campaign's random factors beyond mass and CG: the scenario's [random] table."""

from __future__ import annotations

from typing import Annotated, Any, Literal

from pydantic import Field, model_validator

from dynamics.sensor_settings import retired_random_keys
from dynamics.strict import Strict

Distribution = Literal["normal", "uniform"]
"""The kind of a random draw: normal, or uniform of the same standard deviation."""


class RandomFactor(Strict):
    """One random factor of a statistical campaign: its level (one standard deviation) and kind."""

    sigma: Annotated[float, Field(ge=0.0, le=1000.0, description="one standard deviation")]
    kind: Distribution = "normal"


class RandomTable(Strict):
    """Random factors of a campaign beyond mass and CG (units in the names; None: not drawn)."""

    temperature_c: RandomFactor | None = None
    wind_mps: RandomFactor | None = None
    wind_direction_deg: RandomFactor | None = None
    friction_pct: RandomFactor | None = None
    thrust_pct: RandomFactor | None = Field(
        default=None, description="thrust scatter of the engines, % of the rated thrust"
    )
    gust_mps: RandomFactor | None = Field(
        default=None, description="gust standard deviation; each trial its own gust history"
    )

    @model_validator(mode="before")
    @classmethod
    def _refuse_old_sensor(cls, data: Any) -> Any:
        if isinstance(data, dict):
            problems = retired_random_keys(data)
            if problems:
                raise ValueError("; ".join(problems))
        return data
