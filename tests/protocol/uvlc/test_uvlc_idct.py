"""The batched integer IDCT against a scalar transcription of spec 5.10 (with the pass-1 shortcut)."""

from __future__ import annotations

import numpy as np

from ardrone_gcs.protocol.uvlc.idct import fdct_blocks, idct_blocks


def _wrap32(v: int) -> int:
    return (v + (1 << 31)) % (1 << 32) - (1 << 31)


def _kernel(x: list[int]) -> list[int]:
    x0, x1, x2, x3, x4, x5, x6, x7 = x
    z1 = _wrap32((x2 + x6) * 4433)
    t2 = _wrap32(z1 - x6 * 15137)
    t3 = _wrap32(z1 + x2 * 6270)
    t0, t1 = _wrap32((x0 + x4) << 13), _wrap32((x0 - x4) << 13)
    t10, t13, t11, t12 = t0 + t3, t0 - t3, t1 + t2, t1 - t2
    a0, a1, a2, a3 = x7, x5, x3, x1
    z1, z2, z3, z4 = a0 + a3, a1 + a2, a0 + a2, a1 + a3
    z5 = _wrap32((z3 + z4) * 9633)
    a0, a1, a2, a3 = (_wrap32(a0 * 2446), _wrap32(a1 * 16819), _wrap32(a2 * 25172),
                      _wrap32(a3 * 12299))
    z1, z2 = _wrap32(-z1 * 7373), _wrap32(-z2 * 20995)
    z3, z4 = _wrap32(-z3 * 16069 + z5), _wrap32(-z4 * 3196 + z5)
    a0, a1, a2, a3 = (_wrap32(a0 + z1 + z3), _wrap32(a1 + z2 + z4), _wrap32(a2 + z2 + z3),
                      _wrap32(a3 + z1 + z4))
    return [_wrap32(v) for v in (t10 + a3, t11 + a2, t12 + a1, t13 + a0, t13 - a0, t12 - a1,
                                 t11 - a2, t10 - a3)]


def scalar_idct(f: list[int]) -> list[int]:
    """Spec 5.10 word for word: columns with the all-zero-AC shortcut, then rows."""
    w = [0] * 64
    for c in range(8):
        col = [f[k * 8 + c] for k in range(8)]
        if not any(col[1:]):
            for k in range(8):
                w[k * 8 + c] = _wrap32(col[0] << 1)
            continue
        for k, y in enumerate(_kernel(col)):
            w[k * 8 + c] = _wrap32(y + 2048) >> 12
    out = [0] * 64
    for r in range(8):
        for k, y in enumerate(_kernel(w[r * 8:r * 8 + 8])):
            out[r * 8 + k] = y >> 17
    return out


def test_batched_idct_equals_the_scalar_definition():
    """Random sparse and dense int16 blocks (realistic and extreme) give identical samples."""
    rng = np.random.default_rng(5)
    blocks = []
    for i in range(300):
        scale = [60, 600, 32767][i % 3]
        b = rng.integers(-scale, scale + 1, 64)
        b[rng.random(64) < [0.9, 0.5, 0.1][i % 3]] = 0
        b[0] = abs(b[0])
        blocks.append(b)
    blocks.append(np.zeros(64, dtype=np.int64))
    dc_only = np.zeros(64, dtype=np.int64)
    dc_only[0] = 2040
    blocks.append(dc_only)
    coef = np.array(blocks, dtype=np.int32)
    got = idct_blocks(coef).reshape(len(blocks), 64)
    for i, b in enumerate(blocks):
        assert got[i].tolist() == scalar_idct([int(v) for v in b]), f"block {i}"


def test_dc_only_block_is_floor_of_dc_over_8():
    """A DC-only block gives every pixel floor(F00 / 8) (spec 5.10)."""
    coef = np.zeros((3, 64), dtype=np.int32)
    coef[:, 0] = [799, 800, 807]
    got = idct_blocks(coef)
    assert [int(got[i].min()) for i in range(3)] == [99, 100, 100]
    assert [int(got[i].max()) for i in range(3)] == [99, 100, 100]


def test_fdct_scale_matches_the_idct():
    """The float FDCT gives DC = 8 x mean; IDCT(round(FDCT(x))) is within 2 of x, floored on average.

    Pass 2 of the SDK's IDCT floors (>> 17 without rounding), so the reconstruction sits about
    half a level below the input.
    """
    rng = np.random.default_rng(6)
    x = rng.integers(0, 256, (50, 8, 8))
    f = fdct_blocks(x)
    assert np.allclose(f[:, 0, 0], 8 * x.mean(axis=(1, 2)), atol=1e-2)
    back = idct_blocks(np.rint(f).reshape(50, 64).astype(np.int32))
    assert np.abs(back - x).max() <= 2
    assert -1.0 < float((back - x).mean()) < 0.0


def test_fdct_rows_into_gives_fdct_rows_floats_in_place():
    """``fdct_rows_into`` (the encoder's DCT over its own blocks, one kept buffer) gives the
    very floats of ``fdct_rows`` (the same two products), in ``x``'s memory."""
    from ardrone_gcs.protocol.uvlc.idct import fdct_rows, fdct_rows_into

    rng = np.random.default_rng(5)
    for n in (1, 6, 594):
        x = rng.integers(0, 256, (8, 8 * n)).astype(np.float32)
        want = fdct_rows(x.copy())
        work = np.empty_like(x)
        got = fdct_rows_into(x, work)
        assert got.shape == (8, n, 8) and np.shares_memory(got, x)
        assert np.array_equal(got, want)


def test_encoders_in_two_threads_give_the_sequential_bytes():
    """Two threads encoding at once (two simulators in one process) each get the bytes of
    encoding alone: the DCT works over its own blocks and a buffer of its own call (a buffer
    shared between calls fails this: checked)."""
    import threading

    from ardrone_gcs.protocol.uvlc.encoder import encode_picture

    rng = np.random.default_rng(9)
    pictures = [(rng.integers(0, 256, (144, 176), dtype=np.uint8),
                 rng.integers(0, 256, (72, 88), dtype=np.uint8),
                 rng.integers(0, 256, (72, 88), dtype=np.uint8)) for _ in range(2)]
    want = [encode_picture(*p, 1, quant=8) for p in pictures]
    got: list[list[bytes]] = [[], []]

    def run(k: int) -> None:
        for _ in range(150):
            got[k].append(encode_picture(*pictures[k], 1, quant=8))

    threads = [threading.Thread(target=run, args=(k,)) for k in (0, 1)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert all(g == want[k] for k in (0, 1) for g in got[k])
