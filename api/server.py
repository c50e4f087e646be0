"""The API served by uvicorn in a thread of the stand's process (beside the browser stand)."""

from __future__ import annotations

import threading
import time

import uvicorn
from fastapi import FastAPI

from services.net import bind_socket


class ApiServer:
    """The API on uvicorn in a thread of this process; stop() ends it."""

    def __init__(self, app: FastAPI, host: str, port: int, log_level: str = "warning") -> None:
        self.host = host
        self.sock = bind_socket(host, port, "--api-port")
        self.sock.set_inheritable(True)
        self.port = int(self.sock.getsockname()[1])
        cfg = uvicorn.Config(
            app,
            log_level=log_level,
            access_log=False,
            timeout_graceful_shutdown=5,
            lifespan="on",
        )
        self.server = uvicorn.Server(cfg)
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
