"""The suite's network guard refuses every address outside loopback before anything is sent."""

from __future__ import annotations

import socket

import pytest

from netguard import OutsideAddressError, _originals, check_address

OUTSIDE = [("192.0.2.1", 5556), ("8.8.8.8", 53), ("10.1.2.3", 1), ("::ffff:192.0.2.1", 9),
           ("2001:db8::1", 9), ("example.com", 80)]


@pytest.mark.parametrize("addr", OUTSIDE)
def test_check_refuses_outside_addresses(addr):
    """Public, private and IPv6 addresses and host names are refused."""
    with pytest.raises(OutsideAddressError):
        check_address(addr)


@pytest.mark.parametrize("addr", [("127.0.0.1", 5556), ("127.3.4.5", 1), ("::1", 9),
                                  ("localhost", 80)])
def test_check_allows_loopback(addr):
    """Every address of 127.0.0.0/8, ::1 and localhost pass."""
    check_address(addr)


def test_guarded_sendto_never_reaches_the_real_send(monkeypatch):
    """A UDP sendto to an outside address raises before the real sendto runs."""
    calls = []
    monkeypatch.setitem(_originals, "sendto", lambda self, data, *a: calls.append(a))
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as sock:
        with pytest.raises(OutsideAddressError):
            sock.sendto(b"AT*REF=1,290717696\r", ("192.0.2.1", 5556))
        with pytest.raises(OutsideAddressError):
            sock.sendto(b"x", 0, ("192.0.2.1", 5556))
        sock.sendto(b"x", ("127.0.0.1", 9))
    assert calls == [(("127.0.0.1", 9),)]


def test_guarded_connect_refuses_outside(monkeypatch):
    """connect() to an outside address raises before the real connect runs."""
    calls = []
    monkeypatch.setitem(_originals, "connect", lambda self, a: calls.append(a))
    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as sock:
        with pytest.raises(OutsideAddressError):
            sock.connect(("192.0.2.1", 5559))
    assert calls == []


def test_guard_is_installed_for_the_whole_suite():
    """conftest installs the guard: every socket of every test goes through it."""
    import netguard

    assert socket.socket.sendto is netguard._guarded_sendto
    assert socket.socket.connect is netguard._guarded_connect
