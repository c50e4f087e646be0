"""The API's answers to bad input: one message per field (422), the body read within its limit
(413), the error responses documented in the OpenAPI document, the body-size middleware."""

from __future__ import annotations

import json
import re
from typing import Any

from fastapi import HTTPException, Request
from fastapi.responses import JSONResponse
from pydantic import BaseModel, Field
from starlette.requests import ClientDisconnect

from dynamics.scenario_fields import field_range


class BadInputError(Exception):
    """Request input the API refuses with 422; one message per problem, each naming its field."""

    def __init__(self, problems: list[str]) -> None:
        super().__init__("\n".join(problems))
        self.problems = problems


class Problem(BaseModel):
    """One problem of a refused request: the field it is about and the message naming it."""

    field: str = Field(description="the field, dotted (e.g. scenario.mass.gross_kg), or (body)")
    message: str = Field(description="the field, the value given and what is allowed")


class BadInputBody(BaseModel):
    """The 422 answer: one problem per field."""

    detail: list[Problem]


def problem(message: str) -> dict[str, str]:
    """A message as {field, message}: the field is what precedes the first ': '."""
    head, sep, _ = message.partition(": ")
    return {"field": head if sep and " " not in head else "(request)", "message": message}


def bad_input_response(problems: list[str]) -> JSONResponse:
    """The 422 answer: one {field, message} per problem."""
    return JSONResponse(status_code=422, content={"detail": [problem(p) for p in problems]})


def short_repr(v: Any, most: int = 80) -> str:
    """repr(v), cut to at most `most` characters (for echoing what a client sent)."""
    r = repr(v)
    return r if len(r) <= most else r[: most - 3] + "..."


_UNION_TAG = re.compile(r"^(str|int|float|bool|none|(dict|list|literal|function-\w+)\[.*\])$")
"""A union member's tag in a pydantic error location (not a field name)."""


Bounds = dict[str, tuple[Any, Any]]


def _allowed_text(lo: Any, hi: Any) -> str:
    if lo is not None and hi is not None:
        return f" (allowed: {lo} to {hi})"
    if lo is not None:
        return f" (allowed: {lo} or more)"
    return f" (allowed: up to {hi})" if hi is not None else ""


def model_bounds(model: type[BaseModel]) -> Bounds:
    """The declared (low, high) bounds of a model's fields, by field name."""
    out: Bounds = {}
    for name in model.model_fields:
        rng = field_range((name,), root=model)
        if rng is not None:
            out[name] = rng
    return out


def format_request_errors(errors: list[Any], bounds: Bounds | None = None) -> list[str]:
    """One message per field of pydantic / FastAPI errors: the field, the value given, what
    is allowed (declared bounds when known; a union's alternatives joined in one message)."""
    by_field: dict[str, list[str]] = {}
    given: dict[str, str] = {}
    for e in errors:
        loc = [
            str(p)
            for p in e.get("loc", ())
            if p not in ("body", "query", "path", "header") and not _UNION_TAG.match(str(p))
        ]
        name = ".".join(loc) if loc else "(request)"
        ctx = e.get("ctx") or {}
        msg = str(e.get("msg", "invalid")).removeprefix("Value error, ")
        if bounds and name in bounds:
            allowed = _allowed_text(*bounds[name])
        elif any(k in ctx for k in ("ge", "gt", "le", "lt")):
            allowed = _allowed_text(ctx.get("ge", ctx.get("gt")), ctx.get("le", ctx.get("lt")))
        elif "pattern" in ctx:
            allowed = f" (allowed: matching {ctx['pattern']})"
        else:
            allowed = ""
        if e.get("type") == "extra_forbidden":
            msg = "unknown key"
        if e.get("type") != "missing":
            given[name] = f"; given {short_repr(e.get('input'))}"
        msgs = by_field.setdefault(name, [])
        if msg + allowed not in msgs:
            msgs.append(msg + allowed)
    return [f"{k}: {' or '.join(v)}{given.get(k, '')}" for k, v in by_field.items()]


def route_bounds(request: Request) -> Bounds:
    """The declared bounds of the query and path parameters of the request's route."""
    route = request.scope.get("route")
    dep = getattr(route, "dependant", None)
    out: Bounds = {}
    for f in [*getattr(dep, "query_params", []), *getattr(dep, "path_params", [])]:
        lo = hi = None
        for m in getattr(f.field_info, "metadata", []):
            lo = getattr(m, "ge", getattr(m, "gt", lo))
            hi = getattr(m, "le", getattr(m, "lt", hi))
        if lo is not None or hi is not None:
            out[f.alias] = (lo, hi)
    return out


def is_json_type(content_type: str) -> bool:
    """True for application/json or application/<something>+json (parameters ignored)."""
    media = content_type.split(";", 1)[0].strip().lower()
    return media == "application/json" or (
        media.startswith("application/") and media.endswith("+json")
    )


async def read_json(request: Request, max_bytes: int) -> Any:
    """The request body as JSON, read at most max_bytes (413 beyond, 422 when not JSON, 415
    when not declared JSON: a page of another site may send text/plain without asking)."""
    ctype = request.headers.get("content-type", "")
    if not is_json_type(ctype):
        raise HTTPException(
            415,
            f"the body must be sent as application/json (Content-Type given: "
            f"{short_repr(ctype, 60) if ctype else 'none'})",
        )
    chunks, n = [], 0
    try:
        async for chunk in request.stream():
            n += len(chunk)
            if n > max_bytes:
                raise HTTPException(
                    413, f"request body over this server's limit of {max_bytes} bytes"
                )
            chunks.append(chunk)
    except ClientDisconnect:  # gone before the body was complete: nothing to answer
        raise HTTPException(400, "the client disconnected before the body was complete") from None
    raw = b"".join(chunks)
    if not raw.strip():
        raise BadInputError(["(body): empty; a JSON object is expected"])
    try:
        return json.loads(raw)
    except UnicodeDecodeError:
        raise BadInputError(["(body): not UTF-8 text; a JSON object is expected"]) from None
    except json.JSONDecodeError as exc:
        raise BadInputError(
            [f"(body): not valid JSON ({exc.msg} at character {exc.pos})"]
        ) from None
    except RecursionError:
        raise BadInputError(["(body): JSON nested too deeply"]) from None


def error_responses(*codes: int) -> dict[int | str, dict[str, Any]]:
    """The OpenAPI document's description of each error status a route may answer."""
    text = {
        401: "the operator token is needed (server bound beyond loopback)",
        403: "token refused, or the server is read-only",
        404: "not known",
        409: "not finished yet, or failed",
        410: "no longer kept (the retention rule is in the message)",
        413: "request body, or trials, over this server's limit",
        415: "the body is not declared as application/json",
        422: "bad input: one message per field",
        429: "too many runs or campaigns at once, or too many wrong tokens; retry later",
        503: "the results database cannot be used (the message names it and what to do)",
    }
    out: dict[int | str, dict[str, Any]] = {c: {"description": text[c]} for c in codes}
    if 422 in out:
        out[422]["model"] = BadInputBody
    return out


def body_spec(model: type[BaseModel]) -> dict[str, Any]:
    """The OpenAPI request body of a route that reads its JSON itself (within the limit)."""
    return {
        "requestBody": {
            "required": True,
            "content": {
                "application/json": {"schema": {"$ref": f"#/components/schemas/{model.__name__}"}}
            },
        }
    }


class BodySizeLimit:
    """ASGI middleware: a declared Content-Length over the limit is answered 413 at once."""

    def __init__(self, app: Any, max_bytes: int) -> None:
        self.app = app
        self.max_bytes = max_bytes

    async def __call__(self, scope: Any, receive: Any, send: Any) -> None:
        if scope["type"] == "http":
            for k, v in scope.get("headers", ()):
                if k == b"content-length":
                    try:
                        n = int(v)
                    except ValueError:
                        n = -1
                    if n < 0 or n > self.max_bytes:
                        code, msg = (
                            (
                                413,
                                f"request body over this server's limit of {self.max_bytes} bytes",
                            )
                            if n > self.max_bytes
                            else (400, "Content-Length is not a number")
                        )
                        resp = JSONResponse(
                            status_code=code,
                            content={"detail": msg},
                            headers={"Connection": "close"},
                        )
                        await resp(scope, receive, send)
                        return
        await self.app(scope, receive, send)
