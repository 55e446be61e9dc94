import numpy as np
import pytest

from svgretarget.core.rowwise import matmul

RNG = np.random.default_rng(21)


def _draw(shape, complex_):
    x = RNG.standard_normal(shape)
    return x + 1j * RNG.standard_normal(shape) if complex_ else x


@pytest.mark.same_bytes
@pytest.mark.parametrize("ca, cb", [(False, False), (False, True), (True, False), (True, True)])
@pytest.mark.parametrize("real", [False, True])
def test_each_row_has_the_same_bits_however_many_rows_share_the_product(ca, cb, real):
    # the sizes of the capture's products: rows per frame and start, 256 coefficients, 8 bands x 6 keys
    a, b = _draw((300, 256), ca), _draw((256, 48), cb)
    whole = matmul(a, b, real)
    want = (a @ b).real if real else a @ b
    assert whole.dtype == want.dtype and np.allclose(whole, want, rtol=1e-12, atol=1e-12)
    for start, rows in ((0, 1), (0, 2), (5, 3), (7, 16), (1, 128), (130, 170)):
        assert np.array_equal(matmul(a[start:start + rows], b, real), whole[start:start + rows])
    assert np.array_equal(matmul(a[::3], b, real), whole[::3])  # rows of a larger array
    assert np.array_equal(matmul(np.asfortranarray(a), b, real), whole)
    assert np.array_equal(matmul(a.reshape(3, 100, 256), b, real), whole.reshape(3, 100, 48))


def test_no_rows_and_one_vector():
    b = _draw((4, 3), True)
    assert matmul(np.zeros((0, 4)), b).shape == (0, 3)
    v = _draw(4, False)
    assert np.allclose(matmul(v, b), v @ b)
