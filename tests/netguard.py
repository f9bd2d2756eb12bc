"""The network guard: refuses, before anything is sent, any address outside 127.0.0.0/8.

Kept in its own uniquely named module (not in a conftest) so that tests can import it.
"""

from __future__ import annotations

import ipaddress
import socket


class OutsideAddressError(AssertionError):
    """A test tried to reach an address outside the loopback range."""


def check_address(address: object) -> None:
    """Raise OutsideAddressError unless ``address`` is on loopback (or a local UNIX socket)."""
    if isinstance(address, (str, bytes)) or address is None:     # AF_UNIX path
        return
    if not isinstance(address, tuple) or not address:
        raise OutsideAddressError(f"unrecognised socket address {address!r}")
    host = address[0]
    if isinstance(host, bytes):
        host = host.decode("ascii", "replace")
    if host == "localhost":
        return
    try:
        ip = ipaddress.ip_address(host)
    except ValueError:
        raise OutsideAddressError(f"refused: host name {host!r} is not a loopback address") from None
    if ip.version == 4 and ip in ipaddress.ip_network("127.0.0.0/8"):
        return
    if ip.version == 6 and ip == ipaddress.ip_address("::1"):
        return
    raise OutsideAddressError(f"refused: {host} is outside 127.0.0.0/8; tests talk to loopback only")


_originals = {
    "connect": socket.socket.connect,
    "connect_ex": socket.socket.connect_ex,
    "sendto": socket.socket.sendto,
    "sendmsg": socket.socket.sendmsg,
}


def _guarded_connect(self, address):
    check_address(address)
    return _originals["connect"](self, address)


def _guarded_connect_ex(self, address):
    check_address(address)
    return _originals["connect_ex"](self, address)


def _guarded_sendto(self, data, *args):
    check_address(args[-1])            # sendto(data, address) or sendto(data, flags, address)
    return _originals["sendto"](self, data, *args)


def _guarded_sendmsg(self, buffers, ancdata=(), flags=0, address=None):
    if address is not None:
        check_address(address)
        return _originals["sendmsg"](self, buffers, ancdata, flags, address)
    return _originals["sendmsg"](self, buffers, ancdata, flags)


def install() -> None:
    """Wrap the socket methods that send or connect."""
    socket.socket.connect = _guarded_connect
    socket.socket.connect_ex = _guarded_connect_ex
    socket.socket.sendto = _guarded_sendto
    socket.socket.sendmsg = _guarded_sendmsg


def uninstall() -> None:
    """Put the original socket methods back."""
    for name, original in _originals.items():
        setattr(socket.socket, name, original)
