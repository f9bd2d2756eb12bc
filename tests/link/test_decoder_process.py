"""ProcessDecoder: decode_picture in a child process, same results and errors, robust to death."""

from __future__ import annotations

import threading

import numpy as np
import pytest

from ardrone_gcs.errors import LinkError, VideoError
from ardrone_gcs.link.decoder_process import ProcessDecoder
from ardrone_gcs.protocol.uvlc import decode_picture, encode_bgr

pytestmark = pytest.mark.timeout(30)


@pytest.fixture(scope="module")
def picture_bytes() -> bytes:
    rng = np.random.default_rng(5)
    bgr = (rng.random((144, 176, 3)) * 255).astype(np.uint8)
    return encode_bgr(bgr, frame_number=42)


@pytest.fixture
def decoder():
    d = ProcessDecoder()
    d.start()
    yield d
    d.close()


def test_same_picture_as_the_in_process_decoder(decoder, picture_bytes):
    """The child's Picture equals decode_picture's, plane by plane."""
    here = decode_picture(picture_bytes)
    there = decoder(picture_bytes)
    assert there.frame_number == 42 and there.complete == here.complete
    for plane in ("y", "cb", "cr"):
        np.testing.assert_array_equal(getattr(there, plane), getattr(here, plane))


def test_video_error_crosses_the_process_boundary(decoder, picture_bytes):
    """Undecodable bytes raise VideoError in the caller; the child keeps serving."""
    with pytest.raises(VideoError):
        decoder(b"\x00\x01garbage")
    assert decoder(picture_bytes).frame_number == 42


def test_a_dead_child_is_replaced(decoder, picture_bytes):
    """If the child dies, the next call starts a new one."""
    decoder(picture_bytes)
    decoder._proc.kill()
    decoder._proc.join(2.0)
    assert decoder(picture_bytes).frame_number == 42
    assert decoder.restarts == 1


def test_closed_decoder_refuses_calls_and_stops_its_child(picture_bytes):
    """After close() the child is gone and a call raises LinkError instead of hanging."""
    d = ProcessDecoder()
    d.start()
    d(picture_bytes)
    proc = d._proc
    d.close()
    assert not proc.is_alive()
    with pytest.raises(LinkError):
        d(picture_bytes)


def test_calls_from_two_threads_are_serialised(decoder):
    """Concurrent callers each get the answer to their own datagram."""
    blank = np.zeros((144, 176, 3), np.uint8)
    data = {n: encode_bgr(blank, frame_number=n) for n in (7, 8)}
    results: dict[int, list[int]] = {7: [], 8: []}

    def worker(n: int):
        for _ in range(10):
            results[n].append(decoder(data[n]).frame_number)

    threads = [threading.Thread(target=worker, args=(n,)) for n in (7, 8)]
    for t in threads:
        t.start()
    for t in threads:
        t.join(10.0)
    assert results == {7: [7] * 10, 8: [8] * 10}


def _damaged(data: bytes) -> bytes:
    """``data`` with a run of bytes in its middle zeroed: a picture with GOBs lost."""
    mid = len(data) // 2
    return data[:mid] + bytes(40) + data[mid + 40:]


def test_the_picture_crosses_as_raw_planes_with_every_field(picture_bytes):
    """``pack_picture`` / ``unpack_picture`` (what crosses the pipe) keep every plane and header
    field: clean QCIF and QVGA pictures and a damaged one (GOBs lost, complete False); the planes
    arrive read-only (views of the message)."""
    from ardrone_gcs.link.decoder_process import pack_picture, unpack_picture

    qvga = encode_bgr(np.random.default_rng(2).integers(0, 256, (240, 320, 3), np.uint8), 9, quant=8)
    pictures = [decode_picture(d) for d in (picture_bytes, qvga, _damaged(picture_bytes))]
    assert not pictures[2].complete and not all(pictures[2].gobs)
    for here in pictures:
        there = unpack_picture(pack_picture(here))
        assert there.header() == here.header() and there.gobs == here.gobs
        assert there.gob_quants == here.gob_quants
        for plane in ("y", "cb", "cr"):
            a, b = getattr(there, plane), getattr(here, plane)
            assert a.shape == b.shape and a.dtype == np.uint8 and not a.flags.writeable
            np.testing.assert_array_equal(a, b)
    with pytest.raises(ValueError):
        unpack_picture(pack_picture(pictures[0])[:-1])


def test_a_damaged_picture_from_the_child(decoder, picture_bytes):
    """A damaged datagram's partial picture comes back with its GOB flags, as decode_picture's."""
    data = _damaged(picture_bytes)
    here, there = decode_picture(data), decoder(data)
    assert there.header() == here.header() and not there.complete
    np.testing.assert_array_equal(there.y, here.y)
