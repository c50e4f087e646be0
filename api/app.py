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
token configured the API is read-only (403). The token is never logged or echoed. Wrong
tokens are throttled per client address (`services.throttle`: ApiLimits.token_failures_per_
window per token_window_s, beyond: 429 with Retry-After) and logged once a window.

Which pages and names (`services.auth.OriginPolicy`): a request whose Host is not a name of
this server (DNS rebinding; bound to loopback: 127.0.0.1, localhost, ::1) or whose Origin is
neither the server's own nor an allowed one (a page of another site) is refused with 403;
a body not declared application/json is refused with 415 (a page may send text/plain
without the browser asking the server first).

Runs persist in the results database (`services.run_store`); a database that cannot be used
answers 503 with the file and what to do, never 500.
"""

from __future__ import annotations

import asyncio
import sqlite3
from collections.abc import AsyncIterator, Iterable, Iterator
from contextlib import asynccontextmanager
from dataclasses import asdict
from pathlib import Path
from typing import Any

from fastapi import FastAPI, Request
from fastapi.exception_handlers import http_exception_handler
from fastapi.exceptions import RequestValidationError
from fastapi.openapi.utils import get_openapi
from fastapi.responses import JSONResponse, RedirectResponse
from starlette.exceptions import HTTPException as StarletteHTTPException
from starlette.routing import BaseRoute, Match
from starlette.types import ASGIApp, Receive, Scope, Send

from api.campaign_routes import campaign_routes
from api.campaigns import CampaignManager
from api.context import ApiContext
from api.errors import (
    BadInputError,
    BodySizeLimit,
    bad_input_response,
    format_request_errors,
    route_bounds,
)
from api.requests import CampaignRequest, RunRequest
from api.run_routes import run_routes
from api.runs import RunManager, retention_text
from api.scenario_routes import scenario_routes
from services.auth import AccessPolicy, OriginPolicy
from services.library import SCENARIOS_DIR, USER_SCENARIOS_DIR, ScenarioLibrary
from services.limits import ApiLimits
from services.results import ResultsDatabaseError, database_error
from services.run_store import RunStore
from services.throttle import FailureThrottle

API_VERSION = "1"


def leaf_routes(routes: Iterable[BaseRoute]) -> Iterator[BaseRoute]:
    """The routes of an application, those of its included routers (no prefixes) opened."""
    for r in routes:
        inner = getattr(r, "original_router", None)  # an included router (FastAPI >= 0.16x)
        if inner is not None:
            yield from leaf_routes(inner.routes)
        else:
            yield r


class OriginGuard:
    """ASGI middleware: a foreign Host or Origin is answered 403 before any route runs."""

    def __init__(self, app: ASGIApp, policy: OriginPolicy) -> None:
        self.app = app
        self.policy = policy

    async def __call__(self, scope: Scope, receive: Receive, send: Send) -> None:
        if scope["type"] in ("http", "websocket"):
            headers = {k.lower(): v for k, v in scope.get("headers", ())}
            host, origin = headers.get(b"host"), headers.get(b"origin")
            secure = scope.get("scheme") in ("https", "wss")
            why = self.policy.refusal(
                host.decode("latin-1") if host is not None else None,
                origin.decode("latin-1") if origin is not None else None,
                "https" if secure else "http",
            )
            if why:
                if scope["type"] == "websocket":
                    await send({"type": "websocket.close", "code": 1008, "reason": why[:120]})
                    return
                resp = JSONResponse(status_code=403, content={"detail": why})
                await resp(scope, receive, send)
                return
        await self.app(scope, receive, send)


def create_app(
    db_path: Path,
    access: AccessPolicy | None = None,
    limits: ApiLimits | None = None,
    shipped_dir: Path | None = None,
    user_dir: Path | None = None,
    origins: OriginPolicy | None = None,
) -> FastAPI:
    """The API application: runs, campaigns (stored in db_path) and scenarios."""
    lim = limits or ApiLimits()
    policy = access or AccessPolicy("127.0.0.1", None)
    ctx = ApiContext(
        runs=RunManager(lim, RunStore(db_path)),
        campaigns=CampaignManager(db_path, lim),
        library=ScenarioLibrary(shipped_dir or SCENARIOS_DIR, user_dir or USER_SCENARIOS_DIR),
        limits=lim,
        policy=policy,
        throttle=FailureThrottle(lim.token_failures_per_window, lim.token_window_s),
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
    app.add_middleware(OriginGuard, policy=origins or OriginPolicy(policy.host))

    @app.exception_handler(StarletteHTTPException)
    async def _http(request: Request, exc: StarletteHTTPException) -> Any:
        if exc.status_code == 405:  # every method of the path, not only the first route's
            allowed: set[str] = set()
            for route in leaf_routes(app.router.routes):
                match, _ = route.matches(request.scope)
                if match != Match.NONE:
                    allowed |= set(getattr(route, "methods", None) or ())
            exc.headers = {**(exc.headers or {}), "Allow": ", ".join(sorted(allowed))}
        return await http_exception_handler(request, exc)

    @app.exception_handler(sqlite3.Error)
    async def _db(_: Request, exc: sqlite3.Error) -> JSONResponse:
        return JSONResponse(status_code=503, content={"detail": str(database_error(db_path, exc))})

    @app.exception_handler(BadInputError)
    async def _bad(_: Request, exc: BadInputError) -> JSONResponse:
        return bad_input_response(exc.problems)

    @app.exception_handler(ResultsDatabaseError)
    async def _no_db(_: Request, exc: ResultsDatabaseError) -> JSONResponse:
        return JSONResponse(status_code=503, content={"detail": str(exc)})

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
            "retention": retention_text(lim),
            "database": ctx.runs.store.problem or "ok",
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
