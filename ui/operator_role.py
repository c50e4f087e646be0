"""The browser stand's operator role: which browser may change the stand, and how one takes it.

One browser at a time operates (starts runs, edits the draft, starts campaigns); the others see
the same stand with a read-only panel. On loopback the first browser in operates; beyond
loopback only the operator token grants control (services/auth.py), and a browser that gave a
wrong token waits a moment before another try.
"""

from __future__ import annotations

import math
import time
from collections.abc import Mapping
from contextlib import AbstractContextManager
from typing import Any, Protocol

from services.auth import AccessPolicy

TOKEN_RETRY_S = 1.0
"""A browser that gave a wrong operator token waits this long before another try, s."""


class Panel(Protocol):
    """A browser's panel as the role sees it: editable for the operator, read-only otherwise."""

    def set_editable(self, on: bool) -> None:
        """Operator's panel (on) or a read-only one."""


class OperatorRole:
    """Who holds the operator's role among the connected browsers, under the access policy."""

    def __init__(
        self,
        access: AccessPolicy,
        lock: AbstractContextManager[Any],
        panels: Mapping[int, Panel],
    ) -> None:
        self.access = access
        self.holder: int | None = None  # the operating browser's client id
        self._lock = lock  # the stand's lock, which also guards `panels`
        self._panels = panels  # the connected browsers' panels by client id (the stand's own)
        self._token_refused: dict[int, float] = {}  # browser -> time of its last wrong token

    def arrive(self, client_id: int) -> None:
        """A browser connected: on loopback it operates when nobody connected does."""
        with self._lock:
            if self.access.open and (self.holder is None or self.holder not in self._panels):
                self.holder = client_id

    def leave(self, client_id: int) -> None:
        """A browser disconnected: when it operated, another browser may take control."""
        with self._lock:
            if self.holder == client_id:
                self.holder = None

    def take(self, client_id: int, token: str | None = None) -> str:
        """Give the operator's role to a browser if nobody holds it and the access policy
        allows it (beyond loopback: the operator token); a message on refusal."""
        if self.access.read_only:
            return f"read-only: {self.access.describe()}"
        if not self.access.open:
            now = time.monotonic()
            if now - self._token_refused.get(client_id, -math.inf) < TOKEN_RETRY_S:
                return f"wait {TOKEN_RETRY_S:g} s after a wrong token before trying again"
            if not token:
                return "enter the operator token to take control"
            if not self.access.allows(token):
                self._token_refused[client_id] = now
                return "wrong operator token: control not granted"
        with self._lock:
            if self.holder is not None and self.holder in self._panels:
                if self.holder == client_id:
                    return ""
                return "another browser is the operator: it must release control first"
            self.holder = client_id
        self.refresh()
        return ""

    def release(self, client_id: int) -> None:
        """The operator gives up the role."""
        with self._lock:
            if self.holder == client_id:
                self.holder = None
        self.refresh()

    def is_operator(self, client_id: int | None) -> bool:
        """True when that browser holds the operator's role."""
        return client_id is not None and client_id == self.holder

    def refresh(self) -> None:
        """Enable the operator's panel, make the others read-only."""
        for client_id, panel in list(self._panels.items()):
            panel.set_editable(self.is_operator(client_id))
