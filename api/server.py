"""The API served by uvicorn in a thread of the stand's process (beside the browser stand).

Held connections are bounded (`services.limits.ApiLimits`): a client has header_timeout_s
from connecting (or from its last answer) to send a request's complete headers, else the
connection is closed (408 when part of a request came); one client address holds at most
max_connections_per_address connections, beyond which a new one is answered 503 and closed
at once. Running out of file descriptors ("too many open files" at accept) is logged once a
window (LOG_WINDOW_S) with a count, not once per attempt.
"""

from __future__ import annotations

import asyncio
import errno
import logging
import socket
import threading
import time
from typing import Any, ClassVar

import uvicorn
from fastapi import FastAPI
from uvicorn.protocols.http.h11_impl import H11Protocol

from services.limits import ApiLimits
from services.net import bind_socket

LOG = logging.getLogger("takeoff_stand.api")
LOG_WINDOW_S = 10.0
"""At most one log line per window for connection trouble (refusals, descriptors), s."""
RESOURCE_ERRNOS = (errno.EMFILE, errno.ENFILE, errno.ENOBUFS, errno.ENOMEM)


class WindowLog:
    """A warning logged at most once per window, with how many times it happened."""

    def __init__(self, window_s: float = LOG_WINDOW_S) -> None:
        self.window_s = window_s
        self.count = 0
        self.total = 0
        self._last_s = -float("inf")

    def note(self, message: str) -> bool:
        """Count one occurrence; log it when the window since the last line is over."""
        self.count += 1
        self.total += 1
        now = time.monotonic()
        if now - self._last_s < self.window_s:
            return False
        LOG.warning(
            "%s (%d time(s) since the last such line; next line in %g s at the earliest)",
            message,
            self.count,
            self.window_s,
        )
        self._last_s, self.count = now, 0
        return True


class ConnectionGuard:
    """Connections held per client address, and the header timeout (the event loop's only)."""

    def __init__(self, max_per_address: int, header_timeout_s: float) -> None:
        self.max_per_address = max_per_address
        self.header_timeout_s = header_timeout_s
        self.held: dict[str, int] = {}
        self.refused = WindowLog()
        self.timed_out = 0

    def admit(self, address: str) -> bool:
        """Count a new connection of an address; False (not counted) when it is at its cap."""
        n = self.held.get(address, 0)
        if n >= self.max_per_address:
            self.refused.note(
                f"connection from {address} refused: it holds {n} (this server's cap per "
                "address, --api-max-connections-per-address)"
            )
            return False
        self.held[address] = n + 1
        return True

    def release(self, address: str) -> None:
        """A counted connection of an address closed."""
        n = self.held.get(address, 0) - 1
        if n > 0:
            self.held[address] = n
        else:
            self.held.pop(address, None)


def _plain(status: str, text: str, extra: str = "") -> bytes:
    body = text.encode()
    head = (
        f"HTTP/1.1 {status}\r\ncontent-type: text/plain; charset=utf-8\r\n"
        f"content-length: {len(body)}\r\nconnection: close\r\n{extra}\r\n"
    )
    return head.encode() + body


class GuardedH11Protocol(H11Protocol):
    """uvicorn's h11 protocol with the per-address cap and the header timeout."""

    guard: ClassVar[ConnectionGuard]

    def connection_made(self, transport: asyncio.Transport) -> None:  # type: ignore[override]
        """Count the connection (or refuse it beyond its address's cap) and start its clock."""
        super().connection_made(transport)
        self._address = self.client[0] if self.client else ""
        self._timer: asyncio.TimerHandle | None = None
        self._admitted = self.guard.admit(self._address)
        if not self._admitted:
            transport.write(
                _plain(
                    "503 Service Unavailable",
                    f"too many connections from {self._address} "
                    f"(this server's cap: {self.guard.max_per_address} per address)\n",
                    "retry-after: 5\r\n",
                )
            )
            transport.close()
            return
        self._arm()

    def _arm(self) -> None:
        self._disarm()
        self._cycle_at_arm = self.cycle
        self._got_data = False
        self._timer = self.loop.call_later(self.guard.header_timeout_s, self._headers_late)

    def _disarm(self) -> None:
        if self._timer is not None:
            self._timer.cancel()
            self._timer = None

    def _headers_late(self) -> None:
        self._timer = None
        if self.cycle is not self._cycle_at_arm or self.transport.is_closing():
            return  # a request's headers came in time
        self.guard.timed_out += 1
        if self._got_data:
            self.transport.write(
                _plain(
                    "408 Request Timeout",
                    f"the request's headers did not come within {self.guard.header_timeout_s:g} s\n",
                )
            )
        self.transport.close()

    def data_received(self, data: bytes) -> None:
        """Note that a request began (for the 408), then parse as uvicorn does."""
        self._got_data = True
        super().data_received(data)

    def on_response_complete(self) -> None:
        """An answer sent: the next request's headers have their own timeout."""
        super().on_response_complete()
        if not self.transport.is_closing():
            self._arm()

    def connection_lost(self, exc: Exception | None) -> None:
        """Stop the clock and uncount the connection."""
        self._disarm()
        if self._admitted:
            self._admitted = False
            self.guard.release(self._address)
        super().connection_lost(exc)


def guarded_protocol(guard: ConnectionGuard) -> type[GuardedH11Protocol]:
    """A protocol class of its own for one server's guard."""
    return type("ServerGuardedH11Protocol", (GuardedH11Protocol,), {"guard": guard})


class _Server(uvicorn.Server):
    """uvicorn's server whose event loop logs running out of descriptors once a window."""

    def __init__(self, config: uvicorn.Config) -> None:
        super().__init__(config)
        self.resource_log = WindowLog()

    async def serve(self, sockets: list[socket.socket] | None = None) -> None:
        """Serve, with the event loop's error handler in front of asyncio's default."""
        loop = asyncio.get_running_loop()

        def handler(lp: asyncio.AbstractEventLoop, context: dict[str, Any]) -> None:
            exc = context.get("exception")
            if isinstance(exc, OSError) and exc.errno in RESOURCE_ERRNOS:
                self.resource_log.note(
                    f"API: {context.get('message', 'out of resources')}: {exc.strerror} "
                    "(connections wait in the backlog until descriptors are free)"
                )
                return
            lp.default_exception_handler(context)

        loop.set_exception_handler(handler)
        await super().serve(sockets)


class ApiServer:
    """The API on uvicorn in a thread of this process; stop() ends it."""

    def __init__(self, app: FastAPI, host: str, port: int, log_level: str = "warning") -> None:
        self.host = host
        ctx = getattr(app.state, "ctx", None)
        limits: ApiLimits = ctx.limits if ctx is not None else ApiLimits()
        self.guard = ConnectionGuard(limits.max_connections_per_address, limits.header_timeout_s)
        self.sock = bind_socket(host, port, "--api-port")
        self.sock.set_inheritable(True)
        self.port = int(self.sock.getsockname()[1])
        cfg = uvicorn.Config(
            app,
            http=guarded_protocol(self.guard),
            log_level=log_level,
            access_log=False,
            timeout_graceful_shutdown=5,
            lifespan="on",
        )
        self.server = _Server(cfg)
        self.thread = threading.Thread(
            target=self.server.run, kwargs={"sockets": [self.sock]}, name="api", daemon=True
        )

    @property
    def url(self) -> str:
        """The address to open (loopback shown for a wildcard bind)."""
        h = "127.0.0.1" if self.host in ("0.0.0.0", "") else self.host
        h = f"[{h}]" if ":" in h else h
        return f"http://{h}:{self.port}/"

    def start(self, timeout_s: float = 20.0) -> None:
        """Start serving; returns once uvicorn listens (RuntimeError if it does not)."""
        self.thread.start()
        t_end = time.monotonic() + timeout_s
        while not self.server.started:
            if not self.thread.is_alive() or time.monotonic() > t_end:
                raise RuntimeError("the API server did not start")
            time.sleep(0.02)

    def stop(self, timeout_s: float = 30.0) -> None:
        """Ask uvicorn to exit, wait for it (runs and campaigns stopped by its shutdown)."""
        self.server.should_exit = True
        if self.thread.is_alive():
            self.thread.join(timeout_s)
        self.sock.close()
