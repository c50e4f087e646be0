"""The base of every scenario table: unknown keys are errors, assignments are validated, and no
float anywhere may be infinite or NaN (refused by field, whatever its declared range)."""

from __future__ import annotations

from pydantic import BaseModel, ConfigDict


class Strict(BaseModel):
    """A pydantic model that refuses unknown keys, inf and NaN, and validates on assignment."""

    model_config = ConfigDict(extra="forbid", validate_assignment=True, allow_inf_nan=False)
