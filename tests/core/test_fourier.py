import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from svgretarget.core.fourier import best_shift, contour, descriptors, frequencies, shift
from svgretarget.testing import blob

Z = blob([(2, 0.2, 0.3), (3, 0.1, 1.0)], samples=128)


def test_descriptors_roundtrip():
    a = descriptors(Z)
    assert np.allclose(contour(a), Z)
    assert np.isclose(a[0], Z.mean())


def test_shift_sign_matches_roll():
    # starting m samples later is np.roll(z, -m): the convention every other module relies on
    a = descriptors(Z)
    for m in (1, 5, -7, 40):
        assert np.allclose(contour(shift(a, m)), np.roll(Z, -m))


def test_fractional_shift_composes():
    a = descriptors(Z)
    assert np.allclose(shift(shift(a, 0.3), 0.7), shift(a, 1.0))


@settings(max_examples=40, deadline=None)
@given(m=st.floats(-60, 60))
def test_best_shift_recovers_known_shift(m):
    a = descriptors(Z)
    b = shift(a, m)
    a0, b0 = a.copy(), b.copy()
    a0[0] = b0[0] = 0
    found, _ = best_shift(np.conj(b0) * a0, mode="real")
    assert abs(found - m) < 1e-6


def test_zero_padded_contour_is_the_same_series():
    a = descriptors(Z)
    dense = contour(a, 512)
    assert np.allclose(dense[::4], Z, atol=1e-9)


def test_frequencies_signed():
    assert list(frequencies(4)) == [0, 1, -2, -1]
    with pytest.raises(ValueError):
        contour(descriptors(Z), 64)
