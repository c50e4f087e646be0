"""Who may change state: the operator token for a stand or API bound beyond loopback.

The token comes from the environment (`STAND_OPERATOR_TOKEN`) or from a file named by
`STAND_OPERATOR_TOKEN_FILE`, never from the command line, and it is never logged or echoed.
On a loopback address no token is needed; on any other address everything that changes
state needs it, and without one configured the server is read-only.
"""

from __future__ import annotations

import hmac
import ipaddress
import os
from dataclasses import dataclass
from pathlib import Path

TOKEN_ENV = "STAND_OPERATOR_TOKEN"
TOKEN_FILE_ENV = "STAND_OPERATOR_TOKEN_FILE"
MIN_TOKEN_CHARS = 12


class TokenError(ValueError):
    """The configured token cannot be used (file missing, too short); the message says why."""


def is_loopback(host: str) -> bool:
    """True when the bind address is reachable from this machine only."""
    if host == "localhost":
        return True
    try:
        return ipaddress.ip_address(host).is_loopback
    except ValueError:
        return False


def load_operator_token(environ: dict[str, str] | None = None) -> str | None:
    """The operator token from the environment or its file; None when none is configured."""
    env = os.environ if environ is None else environ
    token = env.get(TOKEN_ENV, "")
    path = env.get(TOKEN_FILE_ENV, "")
    if not token and path:
        p = Path(path)
        try:
            token = p.read_text(encoding="utf-8").strip()
        except OSError as exc:
            raise TokenError(
                f"{TOKEN_FILE_ENV}: cannot read the token file {p} ({exc.strerror or exc})"
            ) from None
    token = token.strip()
    if not token:
        return None
    if len(token) < MIN_TOKEN_CHARS:
        raise TokenError(
            f"the operator token is too short ({len(token)} characters; "
            f"at least {MIN_TOKEN_CHARS} are required)"
        )
    return token


@dataclass(frozen=True)
class AccessPolicy:
    """Whether a caller may change state, given the bind address and the configured token."""

    host: str
    token: str | None

    @property
    def open(self) -> bool:
        """True on loopback: everyone on this machine may operate without a token."""
        return is_loopback(self.host)

    @property
    def read_only(self) -> bool:
        """True beyond loopback with no token configured: nobody may change state."""
        return not self.open and self.token is None

    def allows(self, given: str | None) -> bool:
        """True when a caller presenting `given` (None: nothing) may change state."""
        if self.open:
            return True
        if self.token is None or not given:
            return False
        return hmac.compare_digest(given.encode("utf-8"), self.token.encode("utf-8"))

    def describe(self) -> str:
        """One line for the start-up banner (never the token itself)."""
        if self.open:
            return "bound to loopback: no operator token needed"
        if self.token is None:
            return (
                f"bound to {self.host} with no operator token: read-only "
                f"(set {TOKEN_ENV} or {TOKEN_FILE_ENV} to allow changes)"
            )
        return f"bound to {self.host}: changes need the operator token"


LOOPBACK_NAMES = ("127.0.0.1", "localhost", "::1")
"""The names a browser on this machine uses for a loopback server."""


def normal_origin(origin: str) -> str:
    """An origin as compared: lower case, no trailing slash, no default port."""
    o = origin.strip().lower().rstrip("/")
    for scheme, port in (("http://", ":80"), ("https://", ":443")):
        if o.startswith(scheme) and o.endswith(port):
            o = o[: -len(port)]
    return o


def host_name(host_header: str) -> str:
    """The name part of a Host header or an origin's authority ('[::1]:8081' -> '::1')."""
    h = host_header.strip().lower()
    if h.startswith("["):
        return h[1:].split("]", 1)[0]
    return h.rsplit(":", 1)[0] if h.count(":") == 1 else h


@dataclass(frozen=True)
class OriginPolicy:
    """Which Host and Origin headers a server answers (DNS rebinding, cross-site requests).

    allowed_hosts: the names a request's Host may carry (port ignored); empty: bound to
    loopback, the loopback names only; "*": any (the default beyond loopback, where the
    operator token guards every change). allowed_origins: origins other than the server's own
    (scheme://name:port, exactly) whose pages may call it; a request without Origin (a
    program, not a browser page) passes; one from the server's own origin passes.
    """

    bind_host: str
    allowed_hosts: tuple[str, ...] = ()
    allowed_origins: tuple[str, ...] = ()

    def hosts(self) -> tuple[str, ...]:
        """The Host names answered ("*": any); an allowed origin's name always."""
        if self.allowed_hosts:
            names = tuple(h.lower() for h in self.allowed_hosts)
        else:
            names = LOOPBACK_NAMES if is_loopback(self.bind_host) else ("*",)
        of_origins = tuple(host_name(o.split("://", 1)[-1]) for o in self.allowed_origins)
        return names + tuple(n for n in of_origins if n not in names)

    def refusal(self, host_header: str | None, origin: str | None, scheme: str = "http") -> str:
        """Why a request with these headers is refused (403), or "" when it is answered."""
        hosts = self.hosts()
        host = host_header or ""
        if "*" not in hosts and host_name(host) not in hosts:
            return (
                f"Host {host[:80]!r} is not a name of this server (allowed: {', '.join(hosts)}; "
                "set --allowed-hosts to add one)"
            )
        if origin is None:
            return ""
        o = normal_origin(origin)
        if o == normal_origin(f"{scheme}://{host}") or o in (
            normal_origin(x) for x in self.allowed_origins
        ):
            return ""
        return (
            f"Origin {origin[:80]!r} is not allowed to call this server (a page of another site; "
            "set --allowed-origins to allow one)"
        )
