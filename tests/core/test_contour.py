import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from svgretarget.core.contour import (arc_fraction, degenerate_reason, orient, perimeter, resample, resample_at,
                                      signed_area)


def test_signed_area_and_orient():
    sq = np.array([0, 1, 1 + 1j, 1j])
    assert np.isclose(signed_area(sq), 1.0)
    rev = sq[::-1]
    assert np.isclose(signed_area(rev), -1.0)
    fixed = orient(rev)
    assert np.isclose(signed_area(fixed), 1.0)
    assert fixed[0] == rev[0]  # the start point is kept


@settings(max_examples=30, deadline=None)
@given(n=st.integers(8, 300), r=st.floats(0.1, 100))
def test_resample_is_equally_spaced_on_a_circle(n, r):
    t = np.linspace(0, 2 * np.pi, 2000, endpoint=False)
    z = resample(r * np.exp(1j * t), n)
    steps = np.abs(np.diff(np.append(z, z[0])))
    assert np.ptp(steps) < 1e-3 * r
    assert np.isclose(perimeter(z), 2 * np.pi * r, rtol=2 / n)


def test_arc_fraction():
    sq = np.array([0, 1, 1 + 1j, 1j])
    assert np.allclose(arc_fraction(sq), [0, 0.25, 0.5, 0.75])


def test_degenerate_reasons():
    assert "single point" in degenerate_reason(np.array([1 + 1j, 1 + 1j]))
    assert "line" in degenerate_reason(np.array([0, 1, 2, 3]) * (1 + 1j))
    assert "NaN" in degenerate_reason(np.array([0, np.nan, 1j]))
    assert degenerate_reason(np.array([0, 1, 1j])) is None


def _reference_resample_at(points, fractions):
    """resample_at as first written (np.append, np.diff, np.concatenate), for its bits."""
    closed = np.append(points, points[:1])
    cum = np.concatenate([[0.0], np.cumsum(np.abs(np.diff(closed)))])
    s = np.mod(np.asarray(fractions, dtype=float), 1.0) * cum[-1]
    return np.interp(s, cum, closed.real) + 1j * np.interp(s, cum, closed.imag)


@settings(max_examples=40, deadline=None)
@given(m=st.integers(3, 400), n=st.integers(1, 300), seed=st.integers(0, 2**32 - 1))
def test_resample_keeps_the_bits_of_the_plain_formula(m, n, seed):
    rng = np.random.default_rng(seed)
    z = rng.normal(size=m) * 50 + 1j * rng.normal(size=m) * 50
    z[rng.integers(0, m)] = -0.0 + 0j  # signed zeros survive the way they did
    assert resample(z, n).tobytes() == _reference_resample_at(z, np.arange(n) / n).tobytes()
    f = rng.uniform(-2, 3, size=n)
    assert resample_at(z, f).tobytes() == _reference_resample_at(z, f).tobytes()


def test_resample_of_nothing_has_zero_length_and_its_output_is_its_own():
    with pytest.raises(ValueError, match="zero length"):
        resample(np.zeros(0, dtype=complex), 8)
    with pytest.raises(ValueError, match="zero length"):
        resample(np.array([1 + 1j]), 8)
    a = resample(np.array([0, 1, 1j]), 8)
    a[0] = 5  # the shared turns are read-only; the samples are not
    assert resample(np.array([0, 1, 1j]), 8)[0] == 0


def test_degenerate_reasons_of_infinities_and_overflow():
    assert "NaN" in degenerate_reason(np.array([np.inf, 1, 1j]))
    assert "NaN" in degenerate_reason(np.array([0, 1, complex(1, np.inf)]))
    assert "NaN" in degenerate_reason(np.array([np.nan, np.nan]))
    with np.errstate(all="ignore"):  # finite points whose distances overflow: not refused (as before)
        assert degenerate_reason(np.array([-1e308, 1e308, 1e308j])) is None
    assert degenerate_reason(np.zeros(0)) == "it has no points"
