import numpy as np
import pytest

from svgretarget.core.contour import resample
from svgretarget.core.fourier import contour, descriptors
from svgretarget.core.register import register_keys
from svgretarget.testing import blob, limbs_outline


@pytest.mark.parametrize("emphasis", [0.0, 2.0])
@pytest.mark.parametrize("roll", [0, 17, 200, 255])
def test_a_rolled_copy_is_shifted_back(emphasis, roll):
    z = resample(blob([(2, 0.2, 0.3), (3, 0.1, 1.0)]), 256)
    keys = descriptors(np.stack([z, np.roll(z, roll), np.roll(0.9 * z, -roll)]))
    reg, m = register_keys(keys, 0, emphasis)
    for k in (1, 2):
        assert np.allclose(contour(reg[k]) / contour(reg[k])[0], contour(reg[0]) / contour(reg[0])[0], atol=1e-6)
    assert m[0] == 0


def test_coarse_emphasis_keeps_the_correspondence_of_limbs():
    # two poses whose limbs differ in length, drawn from the same point: the coarse shape keeps
    # the start points together, the plain correlation lets the long limb pull them apart
    angles = np.radians([40, 140, 250, 290])
    a = resample(limbs_outline(angles, [0.8, 0.5, 0.6, 0.6]), 256)
    b = resample(limbs_outline(angles, [0.3, 0.9, 0.7, 0.2]), 256)
    keys = descriptors(np.stack([a, b]))
    plain = abs(register_keys(keys, 0, 0.0)[1][1])
    coarse = abs(register_keys(keys, 0, 2.0)[1][1])
    assert coarse < plain
