"""The servers' listening sockets: one bind, one port check, a clear message when taken."""

from __future__ import annotations

import errno
import socket


class PortBusyError(OSError):
    """The requested port is taken: a server does not move to another one."""


def bind_socket(host: str, port: int, flag: str = "--port") -> socket.socket:
    """A socket bound to host:port, ready to listen; PortBusyError naming the flag when taken.

    SO_REUSEADDR lets a port left in TIME_WAIT by a stopped server be used again at once
    (a port another program listens on stays refused). IPPROTO_TCP named: asyncio then sets
    TCP_NODELAY on each connection (no 40 ms stalls of Nagle against delayed ACKs).
    """
    s = socket.socket(
        socket.AF_INET6 if ":" in host else socket.AF_INET, socket.SOCK_STREAM, socket.IPPROTO_TCP
    )
    s.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
    s.setsockopt(socket.IPPROTO_TCP, socket.TCP_NODELAY, 1)
    try:
        s.bind((host, port))
    except OSError as exc:
        s.close()
        if exc.errno in (errno.EADDRINUSE, errno.EACCES):
            raise PortBusyError(
                exc.errno,
                f"port {port} on {host} is busy (another program is listening there); "
                f"stop it or choose another with {flag}",
            ) from None
        raise
    return s


def check_port_free(host: str, port: int, flag: str = "--port") -> None:
    """PortBusyError naming the flag when host:port cannot be bound (port 0: always free)."""
    if port != 0:
        bind_socket(host, port, flag).close()
