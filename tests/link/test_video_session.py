"""Unit tests of the video receiver: trigger after silence, address filter, backlog, stats."""

from __future__ import annotations

from dataclasses import dataclass

from ardrone_gcs.errors import VideoError
from ardrone_gcs.link.navdata_session import TRIGGER
from ardrone_gcs.link.video_session import VideoSession

DRONE = ("127.0.0.2", 5555)
OTHER = ("127.0.0.3", 5555)


@dataclass(frozen=True)
class FakePicture:
    frame_number: int
    complete: bool = True


def fake_decode(data: bytes) -> FakePicture:
    """b"<n>" -> picture n; b"<n>!" -> damaged picture n; b"bad" -> VideoError."""
    if data == b"bad":
        raise VideoError("not a picture")
    return FakePicture(int(data.rstrip(b"!")), complete=not data.endswith(b"!"))


def test_trigger_at_start_and_after_each_second_of_silence():
    """01 00 00 00 goes to the drone's video port at once, then after every 1 s without data."""
    s = VideoSession(DRONE, decode=fake_decode)
    assert s.poll(0.0) == [(TRIGGER, DRONE)]
    assert s.poll(0.9) == []
    assert s.poll(1.0) == [(TRIGGER, DRONE)]
    s.on_datagram(b"1", DRONE, 1.5)
    assert s.poll(2.2) == []                      # data arrived at 1.5: not silent for 1 s
    assert s.poll(2.5) == [(TRIGGER, DRONE)]
    assert s.stats(2.5).triggers == 3


def test_pictures_from_other_hosts_are_counted_foreign_and_not_published():
    """Only the drone's host is listened to, singly and in a backlog; foreign data is no data."""
    s = VideoSession(DRONE, decode=fake_decode, trigger_s=1.0)
    s.poll(0.0)
    assert s.on_datagram(b"1", OTHER, 0.5) is None
    assert s.on_datagrams([(b"2", OTHER), (b"3", OTHER)], 0.6) is None
    st = s.stats(0.6)
    assert (st.foreign, st.received, st.decoded) == (3, 0, 0) and s.latest() is None
    assert s.poll(1.0) == [(TRIGGER, DRONE)]      # foreign datagrams do not end the silence


def test_backlog_decodes_the_newest_and_counts_the_skipped_as_dropped():
    """Of a backlog only the newest of the drone's pictures is decoded; the gap counts drops."""
    s = VideoSession(DRONE, decode=fake_decode)
    assert s.on_datagram(b"1", DRONE, 0.0) == FakePicture(1)
    picture = s.on_datagrams([(b"2", DRONE), (b"9", OTHER), (b"3", DRONE), (b"4", DRONE)], 0.1)
    assert picture == FakePicture(4)
    assert s.latest() == (picture, 0.1)
    st = s.stats(0.3)
    assert (st.received, st.decoded, st.dropped, st.foreign) == (4, 2, 2, 1)
    assert abs(st.age_s - 0.2) < 1e-9


def test_damaged_and_malformed_pictures_are_counted_not_published():
    """A partial picture counts as damaged, undecodable bytes as malformed; latest stays."""
    s = VideoSession(DRONE, decode=fake_decode)
    first = s.on_datagram(b"1", DRONE, 0.0)
    assert s.on_datagram(b"2!", DRONE, 0.1) is None
    assert s.on_datagram(b"bad", DRONE, 0.2) is None
    st = s.stats(0.2)
    assert (st.received, st.decoded, st.damaged, st.malformed) == (3, 1, 1, 1)
    assert s.latest() == (first, 0.0)
    assert VideoSession(DRONE, decode=fake_decode).stats(0.0).age_s is None
