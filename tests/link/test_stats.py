"""The rate meter behind every rate the link and the runtime show (time is an argument)."""

from __future__ import annotations

import pytest

from ardrone_gcs.link.stats import RateMeter
from ardrone_gcs.runtime.meters import RateMeter as RuntimeRateMeter


def test_a_steady_stream_reads_its_rate():
    m = RateMeter()
    for i in range(150):                      # 10 s at 15 Hz
        m.mark(i / 15.0)
    assert m.rate(149 / 15.0) == pytest.approx(15.0, abs=0.6)
    assert m.total == 150 and m.age(10.0) == pytest.approx(10.0 - 149 / 15.0)


def test_a_starting_burst_does_not_read_as_hundreds_per_second():
    """Ten pictures decoded in 10 ms as the decoder starts: at most 10 / 0.5 s."""
    m = RateMeter()
    for i in range(10):
        m.mark(0.001 * i)
    assert m.rate(0.01) <= 20.0
    for i in range(1, 16):                    # then 15 Hz
        m.mark(0.01 + i / 15.0)
    assert 12.0 <= m.rate(1.01) <= 26.0       # the burst still in the window, not 1000 Hz


def test_silence_empties_the_window():
    m = RateMeter()
    assert m.rate(0.0) == 0.0 and m.age(0.0) is None
    for i in range(30):
        m.mark(i / 15.0)
    assert m.rate(29 / 15.0 + 2.1) == 0.0
    assert m.age(29 / 15.0 + 2.1) == pytest.approx(2.1)


def test_the_runtime_shows_rates_with_the_same_meter():
    assert RuntimeRateMeter is RateMeter
