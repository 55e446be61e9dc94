import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from svgretarget.core.fourier import (best_shift, contour, descriptors, frequencies, shift, shift_by,
                                      shift_candidates, shift_phasors, shift_searches, trig_series)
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


@settings(max_examples=40, deadline=None)
@given(m=st.floats(-60, 60), turn=st.floats(-3, 3))
def test_one_step_candidates_recover_shift_and_scale(m, turn):
    # one Newton step from the best integer shift (derivatives scored by inverse FFTs) and the
    # cross-correlation at the refined shift from its Taylor series: both near the exact values
    a = descriptors(Z)
    a[0] = 0
    s = 1.3 * np.exp(1j * turn)
    p = np.conj(s * shift(a, m)) * a  # c(m') = conj(<shift(a, m'), s shift(a, m)>)
    found, c = shift_candidates(p, 2, mode="abs", iterations=1)
    exact, c_exact = shift_candidates(p, 2, mode="abs", iterations=4)
    assert abs(found[0] - m) < 0.005
    assert abs(exact[0] - m) < 1e-6
    assert abs(c[0] - trig_series(p, found[0])) < 1e-5 * abs(c_exact[0])  # second order, |step| <= 1/2
    assert abs(abs(c[0]) - abs(c_exact[0])) < 1e-4 * abs(c_exact[0])


@pytest.mark.parametrize("rows", [3, 700])  # small arrays, and ones numpy multiplies into a temporary in place
def test_shift_by_is_shift_bit_for_bit(rows):
    rng = np.random.default_rng(rows)
    a = rng.normal(size=(rows, 1, 64)) + 1j * rng.normal(size=(rows, 1, 64))
    m = np.concatenate([[[0.0]], rng.normal(0, 20, (rows - 1, 1))])
    e = shift_phasors(m, 64)
    assert np.array_equal(shift_by(a, e).view(float), shift(a, m).view(float))
    assert np.array_equal(shift_by(a, e, back=True).view(float), shift(a, -m).view(float))


def test_shift_searches_are_the_searches_alone():
    # sharing the inverse FFTs changes nothing, to the last bit
    rng = np.random.default_rng(3)
    p = rng.normal(size=(5, 4, 64)) + 1j * rng.normal(size=(5, 4, 64))
    for iterations in (0, 1, 3):
        both = shift_searches(p, [(3, "abs"), (1, "real")], iterations)
        for (m, c), (count, mode) in zip(both, [(3, "abs"), (1, "real")]):
            m1, c1 = shift_candidates(p, count, mode, iterations)
            assert np.array_equal(m, m1) and np.array_equal(c, c1)


def test_peak_shifts_are_the_best_cyclic_maxima_best_first():
    from svgretarget.core.fourier import _peak_shifts

    rng = np.random.default_rng(3)
    n = 32
    key = rng.normal(size=(40, n))
    key[0] = np.cos(2 * np.pi * (np.arange(n) - 5) / n)  # one peak: it is repeated
    key[1] = np.cos(4 * np.pi * np.arange(n) / n)  # two, at 0 and n/2
    for count in (1, 2, 3, 5):
        got = _peak_shifts(key, count)
        for row, shifts in zip(key, got):
            peaks = [i for i in range(n) if row[i] >= row[i - 1] and row[i] >= row[(i + 1) % n]]
            best = sorted(peaks, key=lambda i: -row[i])[:count]
            assert list(shifts) == best + [best[0]] * (count - len(best))
    assert list(_peak_shifts(key, 3)[0]) == [5, 5, 5]
    assert sorted(_peak_shifts(key, 3)[1][:2]) == [0, n // 2]
