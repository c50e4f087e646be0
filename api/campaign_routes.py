"""The API's campaign calls: start (or resume) the statistical test, follow it, read it.

No `from __future__ import annotations`: FastAPI reads the routes' annotations at run time,
and they name this module's limits.
"""

import asyncio
import secrets
from typing import Annotated, Any

from fastapi import APIRouter, Depends, HTTPException, Query, Request
from fastapi import Path as PathParam
from fastapi.responses import JSONResponse

from api.campaigns import CampaignBusyError
from api.context import ApiContext
from api.errors import BadInputError, body_spec, error_responses
from api.requests import CampaignEnvelope, CampaignRequest, prefixed, request_scenario
from dynamics.scenario_input import ScenarioError
from services.output import jsonable
from services.takeoff_run import effective_scenario

CAMPAIGN_ID_RE = r"^[0-9a-f]{4,16}$"
CampaignId = Annotated[
    str, PathParam(pattern=CAMPAIGN_ID_RE, description="campaign id or a unique prefix")
]


def campaign_routes(ctx: ApiContext) -> APIRouter:
    """POST /campaigns, GET /campaigns, /campaigns/{id}, /campaigns/{id}/trials."""
    r = APIRouter()
    campaigns, lim = ctx.campaigns, ctx.limits
    db_name = campaigns.db_path.name

    @r.post(
        "/campaigns",
        status_code=202,
        dependencies=[Depends(ctx.operator_check())],
        openapi_extra=body_spec(CampaignRequest),
        responses=error_responses(401, 403, 413, 415, 422, 429, 503),
        summary="Start (or resume) a statistical campaign",
    )
    async def start_campaign(request: Request) -> JSONResponse:
        """The paper's statistical test on a scenario: random mass and CG, N trials, stored."""
        env = await ctx.envelope(CampaignEnvelope, request)
        if env.trials > lim.max_trials:
            raise HTTPException(
                413,
                f"trials: {env.trials} is over this server's limit of {lim.max_trials} per campaign "
                "(run larger campaigns with `python -m app campaign stats`)",
            )
        sc = request_scenario(ctx.library, env)
        try:
            effective_scenario(sc)  # its coefficients against the defaults file's correction
        except ScenarioError as exc:
            raise BadInputError(prefixed("scenario", exc.problems)) from None
        seed = env.seed if env.seed is not None else secrets.randbelow(2**31 - 1)
        try:
            camp, started = await asyncio.to_thread(campaigns.start, sc, env.options(), seed)
        except CampaignBusyError as exc:
            raise HTTPException(429, str(exc), headers={"Retry-After": "10"}) from None
        body = await asyncio.to_thread(campaigns.status, camp.id) or {"id": camp.id}
        return JSONResponse(
            status_code=202 if started or camp.status != "done" else 200,
            content=body,
            headers={"Location": f"/campaigns/{camp.id}"},
        )

    @r.get(
        "/campaigns",
        responses=error_responses(503),
        summary="Campaigns in the results database, newest first",
    )
    def list_campaigns() -> dict[str, Any]:
        """Every campaign stored (and those starting), with progress and status."""
        return {"campaigns": campaigns.listing(), "db": str(campaigns.db_path)}

    @r.get("/campaigns/{campaign_id}", responses=error_responses(404, 422, 503))
    def get_campaign(campaign_id: CampaignId) -> dict[str, Any]:
        """Status, progress and, once complete, the statistical summary."""
        st = campaigns.status(campaign_id)
        if st is None:
            raise HTTPException(404, f"campaign {campaign_id}: not in {db_name}")
        st["summary"] = campaigns.summary(st["id"]) if st["status"] == "done" else None
        return st

    @r.get("/campaigns/{campaign_id}/trials", responses=error_responses(404, 422, 503))
    def campaign_trials(
        campaign_id: CampaignId,
        offset: Annotated[int, Query(ge=0, le=10_000_000)] = 0,
        limit: Annotated[int, Query(ge=1, le=5000)] = 500,
    ) -> dict[str, Any]:
        """The stored trials (inputs drawn, seed, outputs, status), by index."""
        camp = campaigns.db.campaign(campaign_id)
        if camp is None:
            if campaigns.get(campaign_id) is not None:
                return {"id": campaign_id, "total": 0, "offset": offset, "trials": []}
            raise HTTPException(404, f"campaign {campaign_id}: not in {db_name}")
        rows = campaigns.db.trials(camp.id)
        return {
            "id": camp.id,
            "total": len(rows),
            "offset": offset,
            "trials": jsonable(rows[offset : offset + limit]),
        }

    return r
