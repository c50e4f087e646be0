"""A scenario's [expect] table: what `python -m app check` requires of the run's summary.

Not part of the run: the table changes neither the run nor the scenario's hash.
"""

from __future__ import annotations

from typing import Annotated, Any

from pydantic import Field, model_validator

from dynamics.recording import Outcome
from dynamics.strict import Strict

FIGURE_LIMIT = 1.0e6
"""The largest magnitude a bound of [expect] may state (every summary figure, SI, and the step
count of the longest run, 288,000, lie well inside it)."""


class Bound(Strict):
    """Accepted range of one summary figure, inclusive: min, max or both (SI, as the figure)."""

    min: Annotated[
        float | None, Field(ge=-FIGURE_LIMIT, le=FIGURE_LIMIT, description="lowest accepted")
    ] = None
    max: Annotated[
        float | None, Field(ge=-FIGURE_LIMIT, le=FIGURE_LIMIT, description="highest accepted")
    ] = None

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


class Expect(Strict):
    """What `python -m app check` requires of the run's summary: its outcome, flags and bounds
    on its figures (a bound on a figure that comes out null fails). Not part of the run."""

    outcome: Outcome | None = None
    over_mtow: bool | None = None
    tail_strike: bool | None = None
    possible_from_start: bool | None = None
    truth_possible_from_start: bool | None = None
    truth_possible: bool | None = None
    tvv_scored: bool | None = None
    false_nogo: bool | None = None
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
    x_energy_tas_m: Bound | None = None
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
    x_dp_true_tas_m: Bound | None = None
    tvv_error_tas_m: Bound | None = None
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
