"""What every route of the API shares: the run queue, the campaigns, the scenario library,
the limits and who may change state; the operator check and the request-body reader.

(No `from __future__ import annotations` here: FastAPI reads the operator check's
annotations at run time, and they name the bearer scheme defined below.)
"""

import logging
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Annotated, Any, TypeVar

from fastapi import Depends, HTTPException, Request
from fastapi.security import HTTPAuthorizationCredentials, HTTPBearer
from pydantic import ValidationError

from api.campaigns import CampaignManager
from api.errors import BadInputError, format_request_errors, model_bounds, read_json
from api.requests import RunEnvelope
from api.runs import RunManager
from services.auth import AccessPolicy
from services.library import ScenarioLibrary
from services.limits import ApiLimits
from services.throttle import FailureThrottle

E = TypeVar("E", bound=RunEnvelope)
BEARER = HTTPBearer(auto_error=False, description="the operator token")
LOG = logging.getLogger("takeoff_stand.api")


@dataclass
class ApiContext:
    """The API's state, one per application."""

    runs: RunManager
    campaigns: CampaignManager
    library: ScenarioLibrary
    limits: ApiLimits
    policy: AccessPolicy
    throttle: FailureThrottle = field(default_factory=FailureThrottle)
    """Wrong operator tokens per client address (429 beyond its window's allowance)."""

    def operator_check(self) -> Callable[..., None]:
        """A route dependency refusing a state change the access policy does not allow."""
        policy, throttle = self.policy, self.throttle

        def operator(
            request: Request,
            creds: Annotated[HTTPAuthorizationCredentials | None, Depends(BEARER)],
        ) -> None:
            """Refuse a state change the access policy does not allow (401 / 403 / 429)."""
            if policy.open:
                return
            if policy.read_only:
                raise HTTPException(
                    403,
                    "this server is read-only: it is bound beyond loopback and no operator "
                    "token is configured (STAND_OPERATOR_TOKEN or STAND_OPERATOR_TOKEN_FILE)",
                )
            if creds is None or not creds.credentials:
                raise HTTPException(
                    401,
                    "this call changes state: send the operator token as "
                    "'Authorization: Bearer <token>'",
                    headers={"WWW-Authenticate": "Bearer"},
                )
            address = request.client.host if request.client else "(unknown)"
            wait_s = throttle.retry_after_s(address)
            if wait_s > 0:  # not compared: guessing gets no answer until the window ends
                raise HTTPException(
                    429,
                    f"too many wrong operator tokens from {address} (this server allows "
                    f"{throttle.max_failures} per {throttle.window_s:g} s); retry in "
                    f"{wait_s:.0f} s",
                    headers={"Retry-After": throttle.retry_after_header(address)},
                )
            if not policy.allows(creds.credentials):
                line = throttle.failure(address)
                if line:
                    LOG.warning("API: %s", line)
                raise HTTPException(403, "the operator token was refused")

        return operator

    async def envelope(self, model: type[E], request: Request) -> E:
        """The request's JSON body validated by its model (422 per field, 413 beyond the limit)."""
        raw: Any = await read_json(request, self.limits.max_body_bytes)
        if not isinstance(raw, dict):
            raise BadInputError([f"(body): a JSON object is expected; given {type(raw).__name__}"])
        try:
            env = model.model_validate(raw)
        except ValidationError as err:
            raise BadInputError(
                format_request_errors(list(err.errors()), model_bounds(model))
            ) from None
        most = self.limits.max_overrides
        if len(env.overrides) > most:
            raise BadInputError([f"overrides: {len(env.overrides)} keys (allowed: 0 to {most})"])
        return env
