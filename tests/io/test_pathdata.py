"""How the path-data reader uses svgpathtools: its segments sampled in numpy must lie on the curves
svgpathtools itself evaluates (``Segment.point``), on random valid path data; and what svgpathtools
reads (or refuses) comes out as our subpaths and our one-line errors."""

import numpy as np
import pytest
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
    ref = oracle(d)  # first: it rejects what svgpathtools cannot read (we refuse it too)
    ours = polylines(d)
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


def test_arc_flags_without_separators():
    # issue 12, fault 1: "1090 0" is large-arc 1, sweep 0, then x=90, y=0 (Adwaita writes it)
    (z, closed), = polylines("M10 50a40 40 0 1090 0z")
    assert closed
    (segs, _), = parse("M10 50a40 40 0 1090 0z")
    assert segs[0][0] == "A" and segs[0][1][1] == complex(100, 50)
    assert segs[0][1][2][3:] == (True, False)
    # the large arc of a 45-radius circle (radii scaled up to reach the end, F.6.6) runs below
    assert np.isclose(z.imag.max(), 95, atol=0.05) and np.isclose(z.imag.min(), 50)


@pytest.mark.parametrize("d, sizes", [
    # a subpath that starts where the last one ended is a subpath of its own
    ("M0,0 L10,0 L10,10 Z M0,0 L-10,0 L-10,-10 Z", [(3, True), (3, True)]),
    # commands after a Z start a new subpath at the closed one's start; a lone moveto draws nothing
    ("M0,0 L10,0 L10,10 Z L5,5 L0,5 Z m1,1 M3,3 l1,0 l0,1z", [(3, True), (3, True), (3, True)]),
    # a relative moveto after a Z is relative to the closed subpath's start
    ("M1,1 m1,1 l1,0 l0,1 z m1,1 l1,1", [(3, True), (2, False)]),
])
def test_subpaths(d, sizes):
    got = polylines(d)
    assert [(len(z), c) for z, c in got] == sizes
    if d.startswith("M1,1"):
        assert got[0][0][0] == complex(2, 2) and np.allclose(got[1][0], [3 + 3j, 4 + 4j])


@pytest.mark.parametrize("d, says", [
    ("M0,0 L1_0,2", "unexpected '_'"),  # svgpathtools would skip the _ and read 1, 0, 2
    ("M0,0 Lx", "unexpected 'x'"),
    ("M0,0 L1", "expects 2 values"),
    ("10,10 L1,1", "does not begin with a moveto"),
    ("ZVM", "does not begin with a moveto"),  # svgpathtools: AttributeError on a None position
    ("M0,0 VM", "could not convert"),  # svgpathtools takes the M for V's number
])
def test_errors_are_one_line_input_errors(d, says):
    from svgretarget.errors import InputError

    with pytest.raises(InputError) as info:
        polylines(d)
    assert says in str(info.value) and "\n" not in str(info.value)


@pytest.mark.parametrize("arc", ["A5,5 0 1 0 10,0", "a5,5 0 1 0 0,0", "A5,5 0 0 1 10,10 A5,5 0 1 0 10,10"])
def test_an_arc_whose_ends_coincide_is_omitted(arc):
    # SVG 1.1 F.6.2: the same drawing as without it (svgpathtools' Arc refuses one)
    import svgpathtools

    plain = "M0,0 L10,0 L10,10 Z"
    got = polylines(plain.replace("L10,0", "L10,0 " + arc))
    want = polylines(plain.replace("L10,0", "L10,0 " + arc.rpartition(" A")[0] if arc.count("A") > 1 else "L10,0"))
    assert len(got) == len(want) == 1 and got[0][1] and want[0][1]
    assert np.array_equal(np.unique(got[0][0]), np.unique(want[0][0]))
    assert svgpathtools.path.Arc is svgpathtools.Arc  # put back


def test_a_zero_radius_arc_is_a_line_and_warns_nothing():
    import warnings

    with warnings.catch_warnings():
        warnings.simplefilter("error")
        (z, closed), = polylines("M0,0 A0,5 0 0 1 10,0")
    assert not closed and np.allclose(z, [0, 10])


def test_svgpathtools_is_imported_without_holding_scipy_integrate_back_afterwards():
    # the reader keeps svgpathtools from importing scipy.integrate (0.32 s a process, for arc
    # lengths it never asks for); anything imported later still gets scipy.integrate whole
    import subprocess
    import sys

    code = ("import sys, svgretarget.io.pathdata as p; assert 'scipy.integrate' not in sys.modules; "
            "import scipy.integrate; assert abs(scipy.integrate.quad(lambda x: x, 0, 2)[0] - 2) < 1e-12; "
            "print(len(p.polylines('M0,0 C1,1 2,1 3,0 A1,1 0 0 1 5,0 Z')))")
    res = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert res.returncode == 0, res.stderr
