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
