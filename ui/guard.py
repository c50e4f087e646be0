"""The browser port's handshake check: a foreign `Origin` or `Host` refused with 403.

viser 1.1.1 (pinned) gives the application neither the request headers nor the peer address:
its websocket server (viser/infra/_infra.py) calls `websockets.asyncio.server.serve(...,
process_request=viser_http_server, ...)`, and that hook sees every request on the port (the
page, its files and the websocket handshake). `install()` wraps that one call, for viser's
module only: the `websockets` name in viser's infra module becomes a thin stand-in whose
`asyncio.server.serve` adds our check in front of viser's own `process_request`; every other
name is websockets' own. The check applies from the first request: a port with no stand
registered yet (the moment between viser's bind and `register`) answers 503.

A connection's address (for throttling wrong tokens by address) is read from viser's table of
live connections (`_live_connections`, client id -> websockets connection), which viser also
empties before it reports a disconnect: `peer_address` is None for a connection already gone.
tests/test_stand_network.py checks both against the pinned viser.
"""

from __future__ import annotations

import http
import threading
from typing import Any

import viser
import websockets
import websockets.asyncio
import websockets.asyncio.server as ws_server
from viser.infra import _infra
from websockets.http11 import Request, Response

from services.auth import OriginPolicy

_guards: dict[int, OriginPolicy] = {}  # port -> the policy of the stand serving it
_guards_lock = threading.Lock()


def register(port: int, policy: OriginPolicy) -> None:
    """Check every request on that port against the policy from now on."""
    with _guards_lock:
        _guards[port] = policy


def unregister(port: int) -> None:
    """Forget the port's policy (its stand stopped)."""
    with _guards_lock:
        _guards.pop(port, None)


def check_request(connection: ws_server.ServerConnection, request: Request) -> Response | None:
    """403 for a foreign Host or Origin, 503 before the port's stand registered; None: pass."""
    try:
        port = int(connection.local_address[1])
    except (OSError, TypeError, IndexError, ValueError):
        port = -1
    with _guards_lock:
        policy = _guards.get(port)
    if policy is None:
        return connection.respond(http.HTTPStatus.SERVICE_UNAVAILABLE, "the stand is starting\n")
    why = policy.refusal(request.headers.get("Host"), request.headers.get("Origin"))
    if why:
        return connection.respond(http.HTTPStatus.FORBIDDEN, why + "\n")
    return None


def _guarded(inner: Any) -> Any:
    """viser's process_request with our check in front."""

    def process_request(
        connection: ws_server.ServerConnection, request: Request
    ) -> Response | None:
        refused = check_request(connection, request)
        if refused is not None:
            return refused
        return inner(connection, request) if inner is not None else None

    return process_request


def _serve(*args: Any, **kwargs: Any) -> Any:
    kwargs["process_request"] = _guarded(kwargs.get("process_request"))
    return ws_server.serve(*args, **kwargs)


class _ModuleStandIn:
    """A module stand-in: one name replaced, every other one the module's own."""

    def __init__(self, module: Any, **replaced: Any) -> None:
        self._module = module
        self.__dict__.update(replaced)

    def __getattr__(self, name: str) -> Any:
        return getattr(self._module, name)


def install() -> None:
    """Put the check in front of every viser server started from now on (idempotent)."""
    if isinstance(_infra.websockets, _ModuleStandIn):
        return
    server_mod = _ModuleStandIn(ws_server, serve=_serve)
    asyncio_mod = _ModuleStandIn(websockets.asyncio, server=server_mod)
    _infra.websockets = _ModuleStandIn(websockets, asyncio=asyncio_mod)  # type: ignore[assignment]


def installed() -> bool:
    """True when viser's servers are started through the check."""
    return isinstance(_infra.websockets, _ModuleStandIn)


def peer_address(server: viser.ViserServer, client_id: int) -> str | None:
    """The IP address a connected browser connects from; None once its connection is gone."""
    live: dict[int, Any] = server._websock_server._live_connections
    conn = live.get(client_id)
    if conn is None:
        return None
    try:
        return str(conn.remote_address[0])
    except (OSError, TypeError, IndexError):
        return None


def is_live(server: viser.ViserServer, client_id: int) -> bool:
    """True while a browser's websocket is open (viser drops it before reporting the close)."""
    live: dict[int, Any] = server._websock_server._live_connections
    return client_id in live
