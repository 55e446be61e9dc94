import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from svgretarget.core.contour import arc_fraction, degenerate_reason, orient, perimeter, resample, signed_area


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
