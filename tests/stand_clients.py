"""Real websocket clients of the stand's viser port, as the browser's page would be (for tests)."""

from __future__ import annotations

import asyncio
import random
import socket

import msgspec
import viser
from viser._messages import ViewerCameraMessage
from websockets.asyncio.client import ClientConnection, connect
from websockets.typing import Origin, Subprotocol

SUBPROTOCOLS = [Subprotocol(f"viser-v{viser.__version__}")]
# viser counts a client as connected once its first camera pose arrives
CAMERA = msgspec.msgpack.encode(
    ViewerCameraMessage(
        wxyz=(1.0, 0.0, 0.0, 0.0),
        position=(0.0, -50.0, 10.0),
        fov=1.0,
        near=0.01,
        far=1000.0,
        image_height=600,
        image_width=800,
        look_at=(0.0, 0.0, 0.0),
        up_direction=(0.0, 0.0, 1.0),
    ).as_serializable_dict()
)


async def open_client(
    port: int, origin: str | None = None, camera: bool = True
) -> ClientConnection:
    """A websocket to the stand, announced by a camera pose as the page does."""
    ws = await connect(
        f"ws://127.0.0.1:{port}/",
        subprotocols=SUBPROTOCOLS,
        origin=Origin(origin) if origin else None,
        open_timeout=60,
    )
    if camera:
        await ws.send(CAMERA)
    return ws


async def churn(port: int, n: int, span_s: float, seed: int = 1) -> int:
    """`n` clients connecting within `span_s` and aborting (no close handshake) at once or
    after up to 0.2 s; how many connected."""
    rng = random.Random(seed)

    async def one(delay_s: float, hold_s: float) -> bool:
        await asyncio.sleep(delay_s)
        ws = await open_client(port)
        await asyncio.sleep(hold_s)
        ws.transport.abort()
        return True

    jobs = [one(rng.uniform(0.0, span_s - 0.3), rng.uniform(0.0, 0.2)) for _ in range(n)]
    done = await asyncio.gather(*jobs, return_exceptions=True)
    return sum(1 for d in done if d is True)


def http_status(port: int, host_header: str, origin: str | None = None, path: str = "/") -> int:
    """The status code of a plain GET of the stand's page with these headers."""
    head = f"GET {path} HTTP/1.1\r\nHost: {host_header}\r\n"
    if origin:
        head += f"Origin: {origin}\r\n"
    head += "Connection: close\r\n\r\n"
    with socket.create_connection(("127.0.0.1", port), timeout=10) as s:
        s.sendall(head.encode())
        first = s.recv(64).decode(errors="replace")
    return int(first.split()[1])
