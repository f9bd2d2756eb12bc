"""The SDK's exact integer inverse DCT (spec 5.10), batched over many blocks, and a matching FDCT."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

C0298, C0390, C0541, C0765 = 2446, 3196, 4433, 6270
C0899, C1175, C1501, C1847 = 7373, 9633, 12299, 15137
C1961, C2053, C2562, C3072 = 16069, 16819, 20995, 25172


def _kernel(x: Sequence[np.ndarray]) -> list[np.ndarray]:
    """The 1-D LL&M kernel K of spec 5.10 on x[0..7] (each an int32 array), 32-bit wrapping."""
    x0, x1, x2, x3, x4, x5, x6, x7 = x
    z1 = (x2 + x6) * C0541
    t2 = z1 - x6 * C1847
    t3 = z1 + x2 * C0765
    t0 = (x0 + x4) << 13
    t1 = (x0 - x4) << 13
    t10 = t0 + t3
    t13 = t0 - t3
    t11 = t1 + t2
    t12 = t1 - t2
    a0, a1, a2, a3 = x7, x5, x3, x1
    z1 = a0 + a3
    z2 = a1 + a2
    z3 = a0 + a2
    z4 = a1 + a3
    z5 = (z3 + z4) * C1175
    a0 = a0 * C0298
    a1 = a1 * C2053
    a2 = a2 * C3072
    a3 = a3 * C1501
    z1 = z1 * -C0899
    z2 = z2 * -C2562
    z3 = z3 * -C1961 + z5
    z4 = z4 * -C0390 + z5
    a0 = a0 + z1 + z3
    a1 = a1 + z2 + z4
    a2 = a2 + z2 + z3
    a3 = a3 + z1 + z4
    return [t10 + a3, t11 + a2, t12 + a1, t13 + a0, t13 - a0, t12 - a1, t11 - a2, t10 - a3]


def _kernel_matrix() -> np.ndarray:
    """K as an exact integer matrix: K is linear (adds, constant products, << 13)."""
    cols = [_kernel([np.array([int(i == j)], dtype=np.int64) for i in range(8)]) for j in range(8)]
    return np.array([[int(cols[j][i][0]) for j in range(8)] for i in range(8)], dtype=np.float64)


#: y = K(x) = _K @ x. Products of int16 inputs stay below 2**53, so a float64 matrix product
#: (BLAS) is exact; wrapping its result to int32 then equals the SDK's int32 arithmetic,
#: which is arithmetic modulo 2**32 up to the shifts that separate the passes.
_K = _kernel_matrix()
_KT = np.ascontiguousarray(_K.T)


def _wrap32(y: np.ndarray) -> np.ndarray:
    return y.astype(np.int64).astype(np.int32)


def idct_blocks(coef: np.ndarray) -> np.ndarray:
    """Integer IDCT of n blocks: coef (n, 64) raster order, int16 values (int or float64).

    Returns (n, 8, 8) int32 samples before clamping: pass 1 runs K on the columns with
    (y + 2048) >> 12, pass 2 on the rows with y >> 17 (spec 5.10). The SDK's all-zero-AC
    column shortcut (x0 << 1) is exactly what K gives for such a column, so it needs no case.
    """
    n = coef.shape[0]
    if n <= CHUNK:
        return _idct_chunk(coef)
    out = np.empty((n, 8, 8), dtype=np.int32)
    for i in range(0, n, CHUNK):                         # cache-sized pieces are faster
        out[i:i + CHUNK] = _idct_chunk(coef[i:i + CHUNK])
    return out


CHUNK = 256


def _idct_chunk(coef: np.ndarray) -> np.ndarray:
    n = coef.shape[0]
    f = coef.reshape(n, 8, 8).transpose(1, 0, 2).astype(np.float64).reshape(8, n * 8)
    w: np.ndarray = (_wrap32(_K @ f) + 2048) >> 12                   # (8 rows, n blocks x 8 columns)
    w = w.reshape(8, n, 8).transpose(1, 0, 2).astype(np.float64).reshape(n * 8, 8)
    return (_wrap32(w @ _KT) >> 17).reshape(n, 8, 8)     # rows of every block times K^T


def idct_blocks_reference(coef: np.ndarray) -> np.ndarray:
    """The same IDCT computed step by step with int32 numpy arithmetic (slow; for tests)."""
    n = coef.shape[0]
    f = np.ascontiguousarray(coef.reshape(n, 8, 8).transpose(1, 0, 2)).reshape(8, n * 8)
    ys = _kernel(list(f.astype(np.int32)))
    w = np.empty((8, n, 8), dtype=np.int32)
    for k in range(8):
        w[k] = ((ys[k] + 2048) >> 12).reshape(n, 8)
    g = np.ascontiguousarray(w.transpose(2, 1, 0)).reshape(8, n * 8)
    ys = _kernel(list(g))
    out = np.empty((n, 8, 8), dtype=np.int32)
    for k in range(8):
        out[:, :, k] = (ys[k] >> 17).reshape(n, 8)
    return out


def _dct_matrix() -> np.ndarray:
    u = np.arange(8)[:, None]
    x = np.arange(8)[None, :]
    c = np.where(u == 0, 1.0 / np.sqrt(2.0), 1.0)
    return (0.5 * c * np.cos((2 * x + 1) * u * np.pi / 16)).astype(np.float32)


_D = _dct_matrix()
_DT = np.ascontiguousarray(_D.T)


def fdct_rows(x: np.ndarray) -> np.ndarray:
    """Float forward DCT of n blocks laid side by side: ``x`` (8, 8 n) float32, row k of block
    b at columns 8 b .. 8 b + 7. Returns (8, n, 8) float32: [u, b, v] is block b's F(u, v).

    Two matrix products over all blocks at once (the columns, then the rows of every block),
    not n small ones: ~5x faster on a QCIF picture (594 blocks). ``fdct_blocks`` lays its blocks
    out the same way, so both give the same floats for the same blocks.
    """
    f = _D @ x
    return (f.reshape(-1, 8) @ _DT).reshape(8, -1, 8)


def fdct_rows_into(x: np.ndarray, work: np.ndarray) -> np.ndarray:
    """``fdct_rows(x)`` written over ``x`` itself (its samples are gone after), with ``work``
    (the shape and type of ``x``) for the first pass: the same two products (``np.matmul`` with
    ``out=``: the same BLAS calls, the same floats), no new array. Returns the (8, n, 8) view of
    ``x``. (A simulator picture's DCT then touches two 150 kB buffers instead of three.)"""
    np.matmul(_D, x, out=work)
    np.matmul(work.reshape(-1, 8), _DT, out=x.reshape(-1, 8))
    return x.reshape(8, -1, 8)


def fdct_blocks(blocks: np.ndarray) -> np.ndarray:
    """Float forward DCT matching the IDCT's scale: (n, 8, 8) samples -> (n, 8, 8) float32.

    F(u, v) = 1/4 C(u) C(v) sum f(x, y) cos((2x+1)u pi/16) cos((2y+1)v pi/16), so DC = 8 x mean,
    the scale of the SDK's integer FDCT (spec 5.10).
    """
    b = np.asarray(blocks)
    x = np.empty((8, b.shape[0], 8), np.float32)
    x[...] = b.transpose(1, 0, 2)
    return np.ascontiguousarray(fdct_rows(x.reshape(8, -1)).transpose(1, 0, 2))
