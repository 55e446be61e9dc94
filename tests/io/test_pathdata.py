"""The path-data reader against svgpathtools as an oracle, on random valid path data."""

import numpy as np
from hypothesis import HealthCheck, example, given, reject, settings
from hypothesis import strategies as st

from svgretarget.core.metrics import chamfer
from svgretarget.io.pathdata import parse, polylines

num = st.integers(-50, 50).map(float)
pos = st.integers(1, 30).map(float)


@st.composite
def path_data(draw):
    parts = [f"M{draw(num)},{draw(num)}"]
    for _ in range(draw(st.integers(1, 8))):
        c = draw(st.sampled_from("LlHhVvCcSsQqTtAa"))
        if c in "Ll":
            parts.append(f"{c}{draw(num)},{draw(num)}")
        elif c in "HhVv":
            parts.append(f"{c}{draw(num)}")
        elif c in "Cc":
            parts.append(f"{c}" + " ".join(f"{draw(num)},{draw(num)}" for _ in range(3)))
        elif c in "SsQq":
            parts.append(f"{c}" + " ".join(f"{draw(num)},{draw(num)}" for _ in range(2)))
        elif c in "Tt":
            parts.append(f"{c}{draw(num)},{draw(num)}")
        else:
            parts.append(f"{c}{draw(pos)},{draw(pos)} {draw(st.integers(0, 90))} {draw(st.integers(0, 1))} "
                         f"{draw(st.integers(0, 1))} {draw(num)},{draw(num)}")
    if draw(st.booleans()):
        parts.append("Z")
    return " ".join(parts)


def oracle(d):
    import warnings

    from svgpathtools import parse_path

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        out = []
        try:
            path = parse_path(d)
        except AssertionError:  # svgpathtools asserts on an arc whose ends coincide (SVG omits it)
            reject()
        for sub in path.continuous_subpaths():
            pts = np.concatenate([np.asarray(seg.point(np.linspace(0, 1, 200))) for seg in sub])
            out.append(pts)
        return out


@settings(max_examples=150, deadline=None, suppress_health_check=list(HealthCheck))
@given(path_data())
# an arc whose ends are a unit apart but that runs almost a whole ellipse: its samples must follow
# its length, not its chord
@example("M0.0,0.0 H0.0 C0.0,0.0 18.0,0.0 0.0,0.0 S0.0,0.0 0.0,0.0 L-12.0,12.0 A6.0,2.0 0 1 0 -12.0,11.0 L11.0,0.0")
def test_matches_svgpathtools(d):
    ours = polylines(d)
    ref = oracle(d)
    ours = [z for z, _ in ours if np.ptp(np.abs(z - z[0])) > 1e-9]
    ref = [z for z in ref if np.ptp(np.abs(z - z[0])) > 1e-9]
    assert len(ours) == len(ref)
    for a, b in zip(ours, ref):
        size = max(1.0, float(np.ptp(b.real) + np.ptp(b.imag)))
        # both sampled densely; only the sampling may differ
        assert chamfer(np.concatenate([a, a[:1]]), b, 512) < 2e-3 * size


def test_smooth_commands_reflect_the_previous_control_point():
    (segs, closed), = parse("M0,0 C0,10 10,10 10,0 S20,-10 20,0")
    assert not closed
    assert segs[1][1][1] == complex(10, -10)  # reflection of (10, 10) about (10, 0)
    (segs, _), = parse("M0,0 Q5,5 10,0 T20,0")
    assert segs[1][1][1] == complex(15, -5)


@settings(max_examples=100, deadline=None, suppress_health_check=list(HealthCheck))
@given(st.lists(st.tuples(num, num, num, num, num, num), min_size=1, max_size=10), num, num,
       st.booleans(), st.booleans(), st.booleans(), st.booleans())
def test_fast_cubic_path_equals_the_general_reader(segs, x, y, relative, repeat, close, compact):
    import svgretarget.io.pathdata as P

    c = "c" if relative else "C"
    body = (" " if repeat else f" {c}").join(" ".join(f"{v:g}" for v in s) for s in segs)
    if compact:  # "1-2": no separator before a minus sign, as minifiers write
        body = body.replace(" -", "-")
    d = f"{'m' if relative else 'M'}{x:g},{y:g} {c}{body}{' Z' if close else ''}"
    assert P._cubic_only(d) is not None
    fast = P.polylines(d)
    saved = P._cubic_only
    try:
        P._cubic_only = lambda _: None
        general = P.polylines(d)
    finally:
        P._cubic_only = saved
    assert len(fast) == len(general)
    for (a, ca), (b, cb) in zip(fast, general):
        assert ca == cb and np.allclose(a, b, atol=1e-9)
