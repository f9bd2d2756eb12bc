"""``StampedUdpTransport``: datagrams left in the socket are read in one call with the kernel's
receive time, so a server needs no receiver thread to know when each arrived."""

from __future__ import annotations

import time

import pytest

from ardrone_gcs.link.transport import StampedUdpTransport, UdpTransport, kernel_stamps

pytestmark = pytest.mark.skipif(not kernel_stamps(), reason="kernel receive stamps: Linux only")


def _wait_for_receive_stamps(server: StampedUdpTransport, client: UdpTransport) -> None:
    """Until the kernel stamps datagrams as they arrive. Linux turns receive stamps on lazily
    (``net_enable_timestamp`` defers it to a work item): a datagram that arrives before gets
    the time it is read instead, an age of ~0 (seen once in CI on a busy machine: the first of
    three datagrams read 0.0001 s old). Probes, 50 ms in the socket, until one reads its age."""
    end = time.monotonic() + 2.0
    while time.monotonic() < end:
        client.send(b"probe", server.local_address)
        time.sleep(0.05)
        probe: list[tuple[bytes, tuple[str, int], float]] = []
        server.drain(probe)
        if probe and probe[-1][2] >= 0.03:
            return
    raise AssertionError("the kernel never stamped a datagram on arrival within 2 s")


def test_drain_hands_over_waiting_datagrams_oldest_first_with_their_age():
    """Three datagrams sent 0.15 s apart and read at once come out in order, each with how long
    ago it arrived (the first ~0.3 s, the last ~0); an empty socket gives nothing, at once."""
    server = StampedUdpTransport(("127.0.0.1", 0))
    client = UdpTransport(("127.0.0.1", 0))
    try:
        got: list[tuple[bytes, tuple[str, int], float]] = []
        start = time.monotonic()
        assert server.drain(got) == 0 and got == [] and time.monotonic() - start < 0.1
        _wait_for_receive_stamps(server, client)
        for i in range(3):
            client.send(b"AT*REF=%d,0\r" % i, server.local_address)
            time.sleep(0.15)
        assert server.drain(got) == 3
        assert [g[0] for g in got] == [b"AT*REF=%d,0\r" % i for i in range(3)]
        assert {g[1] for g in got} == {client.local_address}
        ages = [g[2] for g in got]
        assert ages[0] > ages[1] > ages[2] >= 0.0
        assert 0.25 < ages[0] - ages[2] < 0.6          # 0.3 s apart, on a loaded machine
        assert ages[2] < 0.5
        assert server.drain(got) == 0 and len(got) == 3
        client.send(b"x" * 1400, server.local_address)   # the buffer is reused: no mix-up
        time.sleep(0.05)
        assert server.drain(got) == 1 and got[-1][0] == b"x" * 1400 and got[0][0] == b"AT*REF=0,0\r"
    finally:
        client.close()
        server.close()


def test_drain_after_close_reads_nothing_and_recv_still_works():
    """The transport is still a UdpTransport (recv with a timeout); closed, drain returns 0."""
    server = StampedUdpTransport(("127.0.0.1", 0))
    client = UdpTransport(("127.0.0.1", 0))
    try:
        client.send(b"one", server.local_address)
        assert server.recv(1.0) == (b"one", client.local_address)
        client.send(b"two", server.local_address)
        time.sleep(0.05)
        got: list[tuple[bytes, tuple[str, int], float]] = []
        assert server.drain(got) == 1 and got[0][0] == b"two"
    finally:
        client.close()
        server.close()
    assert server.drain(got) == 0
