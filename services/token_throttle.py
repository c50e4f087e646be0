"""Wrong operator tokens, throttled per client address and logged once a window."""

from __future__ import annotations

import math
import sys
import threading
import time
from collections.abc import Callable

TOKEN_RETRY_S = 1.0
"""After a wrong token, every connection from that address waits this long, s."""
LOG_WINDOW_S = 60.0
"""Wrong tokens from one address are logged once in this window, s (with their count)."""


def _stderr(line: str) -> None:
    print(line, file=sys.stderr, flush=True)


class TokenThrottle:
    """One try per `retry_s` per address after a wrong token; one log line per address and
    window, counting the wrong tokens since the previous line."""

    def __init__(
        self,
        retry_s: float = TOKEN_RETRY_S,
        log_window_s: float = LOG_WINDOW_S,
        log: Callable[[str], None] = _stderr,
        clock: Callable[[], float] = time.monotonic,
    ) -> None:
        self.retry_s = retry_s
        self.log_window_s = log_window_s
        self._log = log
        self._clock = clock
        self._lock = threading.Lock()
        self._last_wrong: dict[str, float] = {}  # address -> time of its last wrong token, s
        self._logged: dict[str, float] = {}  # address -> time of its last log line, s
        self._unlogged: dict[str, int] = {}  # address -> wrong tokens not yet logged

    def wait_s(self, address: str) -> float:
        """How long that address must still wait before another try, s (0: may try now)."""
        with self._lock:
            last = self._last_wrong.get(address, -math.inf)
            return max(0.0, last + self.retry_s - self._clock())

    def wrong(self, address: str, where: str = "stand") -> None:
        """Record a wrong token from that address; log it when its window allows."""
        with self._lock:
            now = self._clock()
            self._last_wrong[address] = now
            self._unlogged[address] = self._unlogged.get(address, 0) + 1
            if now - self._logged.get(address, -math.inf) < self.log_window_s:
                return
            n = self._unlogged.pop(address)
            self._logged[address] = now
            if len(self._last_wrong) > 10_000:  # forget addresses quiet for a window
                old = now - self.log_window_s
                for a in [a for a, t in self._last_wrong.items() if t < old]:
                    self._last_wrong.pop(a, None)
                    self._logged.pop(a, None)
                    self._unlogged.pop(a, None)
        self._log(
            f"{where}: {n} wrong operator token(s) from {address} "
            f"(throttled to one try per {self.retry_s:g} s; logged once per "
            f"{self.log_window_s:g} s)"
        )
