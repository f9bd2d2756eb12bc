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


def test_interval_meter_p99_jitter_over_its_window():
    """The cadence's mean and p99 deviation are those of the last ``keep`` intervals, also once
    older ones have left the window (the deviations are kept sorted as they come)."""
    import random

    from ardrone_gcs.link.stats import IntervalMeter, percentile
    meter = IntervalMeter(0.03, keep=50)
    assert meter.p99_jitter_ms() is None and meter.mean_ms() is None
    rng = random.Random(1)
    t, times = 0.0, [0.0]
    meter.mark(t)
    for i in range(400):
        t += 0.03 + (rng.uniform(-0.01, 0.05) if i % 7 == 0 else rng.gauss(0.0, 0.001))
        meter.mark(t)
        times.append(t)
        window = [b - a for a, b in zip(times, times[1:])][-50:]
        assert meter.intervals() == window
        assert meter.p99_jitter_ms() == 1000.0 * percentile([abs(w - 0.03) for w in window], 99.0)
        assert meter.mean_ms() == 1000.0 * sum(window) / len(window)
