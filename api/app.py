"""The HTTP API: runs and statistical campaigns over the scenario model, on uvicorn (FastAPI).

A run is submitted as JSON (a full scenario object, or a shipped / user scenario name plus
dotted overrides), answered at once with its id (202), and flown by a bounded pool of worker
processes (real JSBSim, the same run as `python -m app run`). Campaigns run in their own
process (`services.campaign_job`) and store their trials in the results database, as
`campaign stats` does.

Limits (`services.limits.ApiLimits`, one place, with defaults): request body size (413),
trials per campaign (413: the request is well formed, it is too large for this server), runs
queued or running and campaigns running (429). Bad input gets 422 with one message per field
(the scenario model's own: field, value given, allowed range).

Who may do what (`services.auth.AccessPolicy`): bound to loopback everyone on the machine may
change state; bound to any other address every state-changing call needs
`Authorization: Bearer <operator token>` (401 without it, 403 with a wrong one), and with no
token configured the API is read-only (403). The token is never logged or echoed.
"""

from __future__ import annotations

import asyncio
from collections.abc import AsyncIterator
from contextlib import asynccontextmanager
from dataclasses import asdict
from pathlib import Path
from typing import Any

from fastapi import FastAPI, Request
from fastapi.exceptions import RequestValidationError
from fastapi.openapi.utils import get_openapi
from fastapi.responses import JSONResponse, RedirectResponse

from api.campaign_routes import campaign_routes
from api.campaigns import CampaignManager
from api.context import ApiContext
from api.errors import (
    BadInputError,
    BodySizeLimit,
    bad_input_response,
    format_request_errors,
    problem,
    route_bounds,
)
from api.requests import CampaignRequest, RunRequest
from api.run_routes import run_routes
from api.runs import RunManager
from api.scenario_routes import scenario_routes
from services.auth import AccessPolicy
from services.library import SCENARIOS_DIR, USER_SCENARIOS_DIR, ScenarioLibrary
from services.limits import ApiLimits
from services.results import ResultsDatabaseError

API_VERSION = "1"


def create_app(
    db_path: Path,
    access: AccessPolicy | None = None,
    limits: ApiLimits | None = None,
    shipped_dir: Path | None = None,
    user_dir: Path | None = None,
) -> FastAPI:
    """The API application: runs, campaigns (stored in db_path) and scenarios."""
    lim = limits or ApiLimits()
    policy = access or AccessPolicy("127.0.0.1", None)
    ctx = ApiContext(
        runs=RunManager(lim),
        campaigns=CampaignManager(db_path, lim),
        library=ScenarioLibrary(shipped_dir or SCENARIOS_DIR, user_dir or USER_SCENARIOS_DIR),
        limits=lim,
        policy=policy,
    )

    @asynccontextmanager
    async def lifespan(_: FastAPI) -> AsyncIterator[None]:
        yield
        await asyncio.to_thread(ctx.runs.close)
        await asyncio.to_thread(ctx.campaigns.close)

    app = FastAPI(
        title="Takeoff test stand API",
        version=API_VERSION,
        description=(
            "Runs and statistical campaigns of the takeoff stand over its scenario model. "
            "State-changing calls need `Authorization: Bearer <operator token>` when the "
            "server is bound beyond loopback."
        ),
        lifespan=lifespan,
        redirect_slashes=False,
    )
    app.state.ctx = ctx
    app.add_middleware(BodySizeLimit, max_bytes=lim.max_body_bytes)

    @app.exception_handler(BadInputError)
    async def _bad(_: Request, exc: BadInputError) -> JSONResponse:
        return bad_input_response(exc.problems)

    @app.exception_handler(ResultsDatabaseError)
    async def _no_db(_: Request, exc: ResultsDatabaseError) -> JSONResponse:
        return JSONResponse(status_code=503, content={"detail": [problem(str(exc))]})

    @app.exception_handler(RequestValidationError)
    async def _invalid(request: Request, exc: RequestValidationError) -> JSONResponse:
        return bad_input_response(format_request_errors(list(exc.errors()), route_bounds(request)))

    app.include_router(run_routes(ctx))
    app.include_router(campaign_routes(ctx))
    app.include_router(scenario_routes(ctx))

    @app.get("/", include_in_schema=False)
    def root_redirect() -> RedirectResponse:
        """The printed URL leads to the browsable API document."""
        return RedirectResponse("/docs")

    @app.get("/health", summary="Liveness and load")
    def health() -> dict[str, Any]:
        """The server answers: runs per status, the access mode, the limits."""
        return {
            "status": "ok",
            "runs": ctx.runs.counts(),
            "access": "open" if policy.open else ("read-only" if policy.read_only else "token"),
            "limits": asdict(lim),
        }

    def openapi() -> dict[str, Any]:
        if app.openapi_schema:
            return app.openapi_schema
        doc = get_openapi(
            title=app.title, version=app.version, description=app.description, routes=app.routes
        )
        comps = doc.setdefault("components", {}).setdefault("schemas", {})
        for m in (RunRequest, CampaignRequest):
            s = m.model_json_schema(ref_template="#/components/schemas/{model}")
            comps.update(s.pop("$defs", {}))
            comps[m.__name__] = s
        app.openapi_schema = doc
        return doc

    app.openapi = openapi  # type: ignore[method-assign]
    return app
