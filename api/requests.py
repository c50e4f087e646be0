"""The API's request bodies (one pydantic model each) and the scenario a request names.

A run or campaign request names its scenario as a full object or as a name of the scenario
library (never a path), with dotted overrides; the campaign's options are the statistical
test's own model (`services.stats_campaign.StatsOptions`) with this server's trial limit.
"""

from __future__ import annotations

import re
from typing import Annotated, Any

from pydantic import BaseModel, ConfigDict, Field

from api.errors import BadInputError, short_repr
from dynamics.scenario import Scenario
from dynamics.scenario_input import ScenarioError, derive, load_scenario_dict, scenario_from_dict
from services.library import NAME_RE, ScenarioLibrary
from services.limits import API_CAMPAIGN, SEED_MAX
from services.stats_campaign import StatsOptions

KEY_RE = re.compile(r"^[A-Za-z_][A-Za-z0-9_]{0,39}(\.[A-Za-z_][A-Za-z0-9_]{0,39}){0,4}$")
"""A dotted override key, e.g. mass.gross_kg."""

JsonScalar = str | float | int | bool | None


class RunEnvelope(BaseModel):
    """What every request that flies a scenario carries: the scenario and dotted overrides."""

    model_config = ConfigDict(extra="forbid")

    scenario: dict[str, Any] | str | None = Field(
        default=None,
        description="a full scenario object, or the name of a shipped or user scenario "
        "(GET /scenarios); none: the embedded defaults",
    )
    overrides: dict[str, JsonScalar] = Field(
        default_factory=dict,
        description='dotted scenario keys and their values, e.g. {"mass.gross_kg": 95000}',
    )


class CampaignEnvelope(RunEnvelope, StatsOptions):
    """A campaign request: the scenario, the statistical test's options and a seed."""

    model_config = ConfigDict(extra="forbid", frozen=False)

    # strict: a boolean (or a numeric string) is not a count; JSON integers only
    trials: int = Field(
        default=API_CAMPAIGN.default_trials,
        ge=1,
        strict=True,
        description="trials of the campaign (this server's limit: 413 above)",
    )
    seed: int | None = Field(
        default=None,
        ge=0,
        le=SEED_MAX,
        strict=True,
        description="campaign seed; none: drawn and returned",
    )

    def options(self) -> StatsOptions:
        """The statistical test's options of this request."""
        return StatsOptions(**{k: getattr(self, k) for k in StatsOptions.model_fields})


ScenarioName = Annotated[str, Field(pattern=NAME_RE.pattern, description="a scenario name")]


class RunRequest(RunEnvelope):
    """POST /runs: the scenario to fly (an object or a name) and dotted overrides."""

    scenario: Scenario | ScenarioName | None = None  # type: ignore[assignment]


class CampaignRequest(CampaignEnvelope):
    """POST /campaigns: the nominal scenario and the statistical test's options."""

    scenario: Scenario | ScenarioName | None = None  # type: ignore[assignment]


def prefixed(prefix: str, problems: list[str]) -> list[str]:
    """Scenario messages with their field names put under a request field."""
    out = []
    for p in problems:
        p = p.removeprefix("(scenario)").lstrip(":").strip() if p.startswith("(scenario)") else p
        head, sep, _ = p.partition(": ")
        out.append(f"{prefix}.{p}" if sep and " " not in head else f"{prefix}: {p}")
    return out


def request_scenario(library: ScenarioLibrary, env: RunEnvelope) -> Scenario:
    """The scenario of a request: an object or a name, with the dotted overrides applied."""
    bad_keys = [k for k in env.overrides if not KEY_RE.match(k)]
    if bad_keys:
        raise BadInputError(
            [
                f"overrides: {short_repr(k)} is not a dotted scenario key (e.g. mass.gross_kg)"
                for k in bad_keys
            ]
        )
    if isinstance(env.scenario, str):
        try:
            entry = library.find(env.scenario, "scenario")
        except ScenarioError as exc:
            raise BadInputError(exc.problems) from None
        if entry is None:
            raise BadInputError(
                [f"scenario: no scenario named {env.scenario!r} (see GET /scenarios)"]
            )
        try:
            data = load_scenario_dict(entry.path)
        except ScenarioError:
            raise BadInputError(
                [f"scenario: the file of {env.scenario!r} cannot be read"]
            ) from None
        data.pop("expect", None)
    else:
        data = dict(env.scenario or {})
    try:
        sc = scenario_from_dict(data)
    except ScenarioError as exc:
        if isinstance(env.scenario, str):
            raise BadInputError(
                [
                    f"scenario: the file of {env.scenario!r} does not validate: {p}"
                    for p in exc.problems
                ]
            ) from None
        raise BadInputError(prefixed("scenario", exc.problems)) from None
    if not env.overrides:
        return sc
    try:
        return derive(sc, dict(env.overrides))
    except ScenarioError as exc:
        raise BadInputError(prefixed("overrides", exc.problems)) from None
