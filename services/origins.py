"""Which web pages may talk to a server: the `Host` and `Origin` checks of every request.

A browser sends `Origin` with every websocket handshake and every cross-site request; a page of
another site (or of another server on this machine) therefore shows itself by an `Origin` that
is not the server's own. DNS rebinding (a foreign name resolved to this machine) shows itself by
the `Host` header: only IP literals, `localhost`, this machine's names and the names of the
allowed origins are accepted. Extra origins are settable (`STAND_ALLOWED_ORIGINS`, comma
separated, e.g. `http://stand.example:8080`).
"""

from __future__ import annotations

import ipaddress
import os
import socket
from collections.abc import Iterable, Mapping
from dataclasses import dataclass, field
from urllib.parse import urlsplit

ORIGINS_ENV = "STAND_ALLOWED_ORIGINS"


def normal_origin(origin: str) -> str:
    """An origin as compared: lower case, no trailing slash, no default port."""
    o = origin.strip().lower().rstrip("/")
    for scheme, port in (("http://", ":80"), ("https://", ":443")):
        if o.startswith(scheme) and o.endswith(port):
            o = o[: -len(port)]
    return o


def load_allowed_origins(environ: Mapping[str, str] | None = None) -> tuple[str, ...]:
    """The extra allowed origins from `STAND_ALLOWED_ORIGINS` (comma separated); () when unset."""
    env = os.environ if environ is None else environ
    return tuple(normal_origin(o) for o in env.get(ORIGINS_ENV, "").split(",") if o.strip())


def _hostname(host_header: str) -> str:
    """The name part of a `Host` header ("[::1]:8080" -> "::1", "a.b:80" -> "a.b")."""
    h = host_header.strip().lower()
    if h.startswith("["):
        return h[1:].partition("]")[0]
    if h.count(":") == 1:
        return h.partition(":")[0]
    return h


def _is_ip(name: str) -> bool:
    try:
        ipaddress.ip_address(name)
    except ValueError:
        return False
    return True


def _machine_names() -> set[str]:
    """This machine's own names (a stand bound beyond loopback is reached by them)."""
    return {socket.gethostname().lower()}  # no DNS lookup (getfqdn may wait seconds)


@dataclass(frozen=True)
class OriginPolicy:
    """The `Host` and `Origin` a request must carry to reach a server on `port`."""

    port: int
    allowed_origins: tuple[str, ...] = ()
    names: frozenset[str] = field(default_factory=lambda: frozenset(_machine_names()))

    @classmethod
    def of(cls, port: int, allowed_origins: Iterable[str] = ()) -> OriginPolicy:
        """The policy of a server on `port` with extra allowed origins."""
        return cls(port, tuple(normal_origin(o) for o in allowed_origins))

    def host_allowed(self, host_header: str | None) -> bool:
        """True when `Host` names this machine: an IP literal, localhost, its name, or an
        allowed origin's name (any other name is a foreign site resolved here)."""
        if not host_header:
            return False
        name = _hostname(host_header)
        if _is_ip(name) or name == "localhost" or name in self.names:
            return True
        return any(urlsplit(o).hostname == name for o in self.allowed_origins)

    def refusal(self, host_header: str | None, origin: str | None) -> str:
        """Why a request with these headers is refused ("" when allowed)."""
        if not self.host_allowed(host_header):
            return f"forbidden: Host {host_header!r} is not this stand"
        if origin is None:  # not sent by a browser for a cross-site request: a local program
            return ""
        o = normal_origin(origin)
        if o in self.allowed_origins:
            return ""
        same = {normal_origin(f"{s}://{(host_header or '').strip()}") for s in ("http", "https")}
        if o in same:
            return ""
        return (
            f"forbidden: Origin {origin!r} is another site "
            f"(allowed: this stand's own pages; more with {ORIGINS_ENV})"
        )
