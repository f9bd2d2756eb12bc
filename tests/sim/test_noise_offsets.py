"""The noise windows' offsets drawn by ``optics.bounded_pair`` (numpy's Lemire method on the bit
generator's 32-bit draws) are ``Generator.integers(0, high, size=2)``'s values, and the
generator is left in the same state: the pictures' noise is the one numpy's method drew."""

from __future__ import annotations

import numpy as np
import pytest

from ardrone_gcs.sim.optics import NOISE_BANK, CameraEffects, RealCamera, bounded_pair


@pytest.mark.parametrize("high", [1, 2, 3, 1000, NOISE_BANK - 76_032 + 1, NOISE_BANK + 1,
                                  2**31 + 1, 3 * 2**30, 2**32 - 5, 2**32])
def test_bounded_pair_draws_what_generator_integers_draws(high):
    """Ranges with frequent redraws (2**31 + 1: nearly half the draws rejected), one value
    (no draw), the largest range, and other draws of the same generator in between (doubles,
    32-bit and 64-bit integers: the 32-bit buffer of the bit generator shared with them)."""
    for seed in range(3):
        want, got = np.random.default_rng(seed), np.random.default_rng(seed)
        interface, lock = got.bit_generator.ctypes, got.bit_generator.lock
        for i in range(400):
            assert bounded_pair(interface.next_uint32, interface.state, lock, high) == tuple(
                want.integers(0, high, size=2).tolist())
            if i % 5 == 0:
                assert want.random() == got.random()
            if i % 7 == 0:
                assert want.integers(0, 1000) == got.integers(0, 1000)
            if i % 11 == 0:
                assert np.array_equal(want.integers(0, 2**40, size=3), got.integers(0, 2**40, size=3))
        assert want.bit_generator.state == got.bit_generator.state


def test_the_camera_takes_the_same_windows_from_any_generator():
    """The camera's windows are those of the offsets ``Generator.integers`` draws, for the
    camera's generator and for one passed per picture, whichever comes first (its bit
    generator's interface is kept per generator)."""
    cam = RealCamera(CameraEffects(), seed=4)
    shape = (144, 176, 3)
    n = 144 * 176 * 3
    a_bank, b_bank = cam.noise_banks()
    gens = [np.random.default_rng(9), np.random.default_rng(10)]
    twins = [np.random.default_rng(9), np.random.default_rng(10)]
    for i in range(30):
        k = (i // 3) % 2
        a, b = cam._noise_windows(gens[k], shape)
        o1, o2 = twins[k].integers(0, NOISE_BANK - n + 1, size=2).tolist()
        assert np.shares_memory(a, a_bank) and np.array_equal(a.ravel(), a_bank[o1:o1 + n])
        assert np.array_equal(b.ravel(), b_bank[o2:o2 + n])
