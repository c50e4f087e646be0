"""The browser stand's operator role: which browser may change the stand, and how one takes it.

One browser at a time operates (starts runs, edits the draft, starts campaigns); the others see
the same stand with a read-only panel. On loopback the first browser in operates; beyond
loopback only the operator token grants control (services/auth.py), and wrong tokens are
throttled per client address as on the API (services/throttle.py: a few per window, then every
connection from that address waits for the window's end).

The role is held only by an open connection. Connects and disconnects may reach the role in
any order (viser reports them from several threads): a browser that left is remembered (client
ids are never reused), so its late "arrive" cannot make it the operator again.
"""

from __future__ import annotations

import math
import sys
from collections.abc import Callable, Mapping
from contextlib import AbstractContextManager
from typing import Any, Protocol

from services.auth import AccessPolicy
from services.throttle import FailureThrottle

MAX_REMEMBERED = 100_000
"""Closed connections remembered (viser numbers them upwards; a late connect report comes
within moments, never 50,000 connections later)."""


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
        throttle: FailureThrottle | None = None,
        address_of: Callable[[int], str | None] | None = None,
    ) -> None:
        self.access = access
        self.holder: int | None = None  # the operating browser's client id
        self._lock = lock  # guards the role's state (held briefly, never while building)
        self._panels = panels  # the built panels by client id (the stand's own)
        self._open: set[int] = set()  # connected and not yet gone
        self._closed: set[int] = set()  # gone: a late arrive of theirs is ignored
        self.throttle = throttle if throttle is not None else FailureThrottle()
        self._address_of = address_of  # a browser's client address (throttling by address)

    def arrive(self, client_id: int) -> bool:
        """A browser connected: on loopback it operates when nobody connected does; True when
        that changed the holder."""
        with self._lock:
            if client_id in self._closed:
                return False
            self._open.add(client_id)
            if self.access.open and (self.holder is None or self.holder not in self._open):
                self.holder = client_id
                return True
            return False

    def leave(self, client_id: int) -> None:
        """A browser disconnected: when it operated, another browser may take control."""
        with self._lock:
            self._open.discard(client_id)
            self._closed.add(client_id)
            if len(self._closed) > MAX_REMEMBERED:  # ids grow: keep the newest half
                keep = sorted(self._closed)[len(self._closed) // 2 :]
                self._closed = set(keep)
            if self.holder == client_id:
                self.holder = None

    def connected(self) -> set[int]:
        """The browsers connected now (by client id)."""
        with self._lock:
            return set(self._open)

    def address(self, client_id: int) -> str:
        """The address a browser connects from (its client id when unknown)."""
        a = self._address_of(client_id) if self._address_of is not None else None
        return a if a else f"client {client_id}"

    def take(self, client_id: int, token: str | None = None) -> str:
        """Give the operator's role to a browser if nobody holds it and the access policy
        allows it (beyond loopback: the operator token); a message on refusal."""
        if self.access.read_only:
            return f"read-only: {self.access.describe()}"
        if not self.access.open:
            address = self.address(client_id)
            wait_s = self.throttle.retry_after_s(address)
            if wait_s > 0:
                return (
                    f"too many wrong tokens from this address: wait {math.ceil(wait_s)} s "
                    "before trying again"
                )
            if not token:
                return "enter the operator token to take control"
            if not self.access.allows(token):
                line = self.throttle.failure(address)
                if line:  # once a window, never the token
                    print(f"stand: {line}", file=sys.stderr, flush=True)
                return "wrong operator token: control not granted"
        with self._lock:
            if client_id not in self._open:
                return "this browser is not connected"
            if self.holder is not None and self.holder in self._open:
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
