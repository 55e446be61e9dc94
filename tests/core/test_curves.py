import numpy as np
import pytest

from svgretarget.core.curves import bezier_points, deviation, evaluate, hermite, segments_for
from svgretarget.core.fourier import contour, descriptors
from svgretarget.testing import blob

Z = 50 * blob([(2, 0.2, 0.3), (3, 0.1, 1.0), (5, 0.04, 0.2)], samples=256)
A = descriptors(Z)


def test_evaluate_hits_the_samples_and_differentiates():
    u = np.arange(256) / 256
    z, dz = evaluate(A, u)
    assert np.allclose(z, Z)
    h = 1e-6
    zp, _ = evaluate(A, u + h)
    zm, _ = evaluate(A, u - h)
    assert np.allclose((zp - zm) / (2 * h), dz, rtol=1e-5, atol=1e-3)


def test_circle_quadrants_by_hand():
    a = descriptors(10 * np.exp(2j * np.pi * np.arange(64) / 64))
    ctrl = hermite(a, 4)
    # end points on the circle, handles along the tangent with length |z'| h / 3 = 2 pi r / 12
    assert np.allclose(ctrl[:, 0], 10 * np.exp(2j * np.pi * np.arange(4) / 4))
    handle = ctrl[0, 1] - ctrl[0, 0]
    assert np.isclose(handle, 1j * 2 * np.pi * 10 / 12)
    # the midpoint of such a quadrant: (P0 + 3 P1 + 3 P2 + P3) / 8, radius 10 (1 + 3 pi / 12) / (2 sqrt 2) ... by value
    mid = np.abs(bezier_points(ctrl, np.array([0.5])))
    expect = abs((10 + 3 * (10 + 1j * 2 * np.pi * 10 / 12) + 3 * (10j + 2 * np.pi * 10 / 12) + 10j) / 8)
    assert np.allclose(mid, expect)


@pytest.mark.parametrize("tol", [1.0, 0.1, 0.01])
def test_segment_count_meets_tolerance(tol):
    s = segments_for(A, tol)
    assert deviation(A, s) <= tol
    dense = contour(A, 4096)
    ctrl = hermite(A, s)
    pts = bezier_points(ctrl, np.linspace(0, 1, 64)).ravel()
    d = np.min(np.abs(pts[:, None] - dense[None, :]), axis=1)
    assert d.max() <= tol + np.abs(np.diff(dense)).max()


def test_batch_shares_one_count():
    batch = np.stack([A, A * 2])
    assert segments_for(batch, 0.1) >= segments_for(A, 0.1)
