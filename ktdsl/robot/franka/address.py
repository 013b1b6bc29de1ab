"""``franka://HOST[:PORT]``: where a Franka's control interface (FCI) listens."""

from __future__ import annotations

import socket
from dataclasses import dataclass
from urllib.parse import urlsplit

from ktdsl.errors import KtError, RobotError

FCI_PORT = 1337
"""libfranka always connects to this TCP port; an arm (or a franky-sim server) is told apart by its address."""
REACH_TIMEOUT = 3.0
"""s to wait for the arm's command port to answer before calling the host unreachable."""


class AddressError(KtError):
    """A ``--connect`` value that is not a ``franka://`` address (a usage error)."""


@dataclass(frozen=True)
class FrankaAddress:
    host: str
    port: int = FCI_PORT

    def __str__(self) -> str:
        return f"franka://{self.host}" + ("" if self.port == FCI_PORT else f":{self.port}")


def parse_address(text: str) -> FrankaAddress:
    """Read ``franka://HOST`` or ``franka://HOST:1337``; anything else raises :class:`AddressError`."""
    example = "e.g. franka://172.16.0.2 for a lab arm, franka://127.0.0.1 for franky-sim"
    parts = urlsplit(text)
    if parts.scheme != "franka":
        raise AddressError(f"--connect {text!r}: expected a franka://HOST[:PORT] address ({example})")
    if parts.path not in ("", "/") or parts.query or parts.fragment or parts.username:
        raise AddressError(f"--connect {text!r}: only a host and a port may follow franka:// ({example})")
    try:
        port = parts.port
    except ValueError:
        raise AddressError(f"--connect {text!r}: the port is not a number from 0 to 65535 ({example})") from None
    if not parts.hostname:
        raise AddressError(f"--connect {text!r}: no host ({example})")
    if port is not None and port != FCI_PORT:
        raise AddressError(
            f"--connect {text!r}: libfranka always connects to port {FCI_PORT}; a second arm or simulator "
            f"needs its own address (franky-sim binds 127.0.0.1, then 127.0.0.2, ...)"
        )
    return FrankaAddress(parts.hostname)


def check_reachable(address: FrankaAddress, timeout: float = REACH_TIMEOUT) -> None:
    """Raise a :class:`RobotError` unless the arm's command port accepts a connection within ``timeout`` s.

    libfranka itself waits much longer for a host that does not answer; this says why at once.
    """
    try:
        with socket.create_connection((address.host, address.port), timeout=timeout):
            pass
    except OSError as error:
        reason = "no answer" if isinstance(error, TimeoutError) else (error.strerror or str(error))
        raise RobotError(
            f"cannot reach the Franka at {address} (port {address.port}: {reason}); is the arm on, FCI "
            "activated in Desk, and the host right? For franky-sim, start `franky-sim` and use the address it prints"
        ) from None
