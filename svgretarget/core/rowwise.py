"""Matrix products whose rows do not depend on how many rows share them.

``a @ b`` goes to BLAS, and the last bits of a row of the product there depend on the whole
call: how many rows ``a`` has (OpenBLAS cuts a product into tiles, the rows at a tile's edge
take other kernels), how many threads share it, and which kernels OpenBLAS picked for the CPU
(``OPENBLAS_CORETYPE``). The capture's products have a row per frame and start, so a frame fitted
in a batch of 128 and in the whole job, or with one BLAS thread and with two, came out apart in
the last bits. :func:`matmul` computes each row with numpy's own loops (``np.einsum`` without
``optimize``: no BLAS, no threads), from that row of ``a`` and from ``b`` alone.

Complex products are taken as real ones on interleaved parts (numpy has no vector loop for
complex sums of products): ``Re(a @ b)`` of two complex matrices is one real product of half
the work, which the fit often needs alone (``real=True``).

Examples
--------
>>> a = np.arange(6.0).reshape(3, 2)
>>> b = np.array([[1.0, 2.0], [3.0, 4.0]])
>>> bool(np.array_equal(matmul(a, b), a @ b)) and bool(np.array_equal(matmul(a[:1], b), matmul(a, b)[:1]))
True
"""

from __future__ import annotations

import numpy as np


def _rows(a: np.ndarray, bt: np.ndarray) -> np.ndarray:
    """``a @ bt.T`` for real a (R, M), bt (N, M), contiguous along M (the inner loop of each
    output is one whole row of each: its order of sums never changes)."""
    return np.einsum("rm,nm->rn", np.ascontiguousarray(a, dtype=float), bt)


def matmul(a: np.ndarray, b: np.ndarray, real: bool = False) -> np.ndarray:
    """``a @ b`` (``Re(a @ b)`` with ``real``), each row computed from that row of ``a`` and
    from ``b`` alone.

    Parameters
    ----------
    a : ndarray, shape (..., M), real or complex
    b : ndarray, shape (M, N), real or complex
    real : bool
        Only the real part (the imaginary part is not computed).

    Returns
    -------
    ndarray, shape (..., N)
        Real when both are real or with ``real``, else complex.
    """
    a, b = np.asarray(a), np.asarray(b)
    m, n = b.shape
    if a.ndim != 2:
        return matmul(a.reshape(-1, m), b, real).reshape(a.shape[:-1] + (n,))
    ca, cb = np.iscomplexobj(a), np.iscomplexobj(b)
    if not cb or (real and not ca):  # real b, or only the real part of a real a times b
        bt = np.ascontiguousarray(b.real.T, dtype=float)
        if not ca or real:
            return _rows(a.real, bt)
        out = np.stack([_rows(a.real, bt), _rows(a.imag, bt)], axis=-1)
    elif not ca:  # real a, complex b: each column's real and imaginary parts, interleaved
        bt = np.empty((n, 2, m))
        bt[:, 0], bt[:, 1] = b.real.T, b.imag.T
        out = _rows(a, bt.reshape(2 * n, m)).reshape(-1, n, 2)
    else:  # (x + iy)(u + iv): the real part is (x, y) . (u, -v), the imaginary (x, y) . (v, u)
        bt = np.empty((n, 2, m, 2))
        bt[:, 0, :, 0], bt[:, 0, :, 1] = b.real.T, -b.imag.T
        bt[:, 1, :, 0], bt[:, 1, :, 1] = b.imag.T, b.real.T
        xy = np.ascontiguousarray(a, dtype=complex).view(float)  # (R, 2M): x0, y0, x1, y1, ...
        if real:
            return _rows(xy, np.ascontiguousarray(bt[:, 0]).reshape(n, 2 * m))
        out = _rows(xy, bt.reshape(2 * n, 2 * m)).reshape(-1, n, 2)
    return np.ascontiguousarray(out).view(complex)[..., 0]
