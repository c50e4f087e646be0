"""Wrong-token throttling per client address: a fixed window, pure apart from its clock.

Each address may fail `max_failures` times in a window of `window_s` seconds that opens at
its first failure; beyond that it is refused (429, Retry-After: the seconds left in the
window) without its token being compared. Only the first failure of each window is worth a
log line (with the count of the window before), never one per attempt. The HTTP API uses it;
the browser stand can use the same object.
"""

from __future__ import annotations

import math
import threading
import time
from collections.abc import Callable
from dataclasses import dataclass


@dataclass
class _Window:
    start_s: float
    failures: int = 0


class FailureThrottle:
    """Failures per key (a client address) in fixed windows; thread-safe, bounded in memory."""

    def __init__(
        self,
        max_failures: int = 5,
        window_s: float = 60.0,
        clock: Callable[[], float] = time.monotonic,
        max_keys: int = 10_000,
    ) -> None:
        self.max_failures = max_failures
        self.window_s = window_s
        self.clock = clock
        self.max_keys = max_keys
        self._lock = threading.Lock()
        self._windows: dict[str, _Window] = {}
        self._previous: dict[str, int] = {}

    def _current(self, key: str, now_s: float) -> _Window | None:
        w = self._windows.get(key)
        if w is not None and now_s - w.start_s >= self.window_s:
            self._previous[key] = w.failures
            del self._windows[key]
            return None
        return w

    def retry_after_s(self, key: str) -> float:
        """Seconds until `key` may try again (0.0: it may try now)."""
        with self._lock:
            now = self.clock()
            w = self._current(key, now)
            if w is None or w.failures < self.max_failures:
                return 0.0
            return max(0.0, w.start_s + self.window_s - now)

    def retry_after_header(self, key: str) -> str:
        """The Retry-After value for `key`: whole seconds, at least 1."""
        return str(max(1, math.ceil(self.retry_after_s(key))))

    def failure(self, key: str) -> str:
        """Count a failure of `key`; a log line for the first one of a window, else ""."""
        with self._lock:
            now = self.clock()
            w = self._current(key, now)
            first = w is None
            if w is None:
                if len(self._windows) >= self.max_keys:
                    self._prune(now)
                w = self._windows[key] = _Window(now)
            w.failures += 1
            if not first:
                return ""
            before = self._previous.pop(key, 0)
            return (
                f"wrong operator token from {key}; further failures from it in the next "
                f"{self.window_s:g} s are not logged, beyond {self.max_failures} it is refused "
                f"(429)" + (f"; {before} failure(s) in its previous window" if before else "")
            )

    def _prune(self, now_s: float) -> None:
        for k in [k for k, w in self._windows.items() if now_s - w.start_s >= self.window_s]:
            del self._windows[k]
        self._previous.clear()
        while len(self._windows) >= self.max_keys:  # all fresh: forget the oldest
            del self._windows[min(self._windows, key=lambda k: self._windows[k].start_s)]
