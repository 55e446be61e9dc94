"""How the writer uses svgwrite: svgwrite builds each job's templates once (with slots for the
path data, the frame numbers and labels), and every frame only fills the slots. Filled templates
must give, byte for byte, the documents svgwrite builds element by element with the real values
(escaping of labels and styles included)."""

import dataclasses

import numpy as np
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from svgretarget.io.svgout import (INKSCAPE_NS, SODIPODI_NS, OutPart, animation_svg, frame_svg, frames_path_data,
                                   layered_svg, metadata)
from svgretarget.io.svgread import Page

import svgwrite

text = st.text(st.characters(blacklist_categories=("Cs", "Cc"), blacklist_characters="@") | st.sampled_from("&<>\"'\t\n\r"),
               min_size=1, max_size=12)
name = st.sampled_from(["fill", "stroke", "style", "class", "stroke-width", "opacity", "transform"])


def _drawing(page):
    kw = {"size": (page.width, page.height)} if page.width is not None and page.height is not None else {}
    dwg = svgwrite.Drawing(profile="full", debug=False, **kw)
    if page.viewbox:
        dwg.attribs["viewBox"] = page.viewbox
    return dwg


def _path(dwg, p, id_, label=False):
    el = dwg.path(d=p.d, id=id_)
    if label:
        el.attribs["inkscape:label"] = p.label
        if p.nodetypes:
            el.attribs["sodipodi:nodetypes"] = p.nodetypes
    for k, v in p.style:
        el.attribs[k] = v
    return el


def _finish(dwg, meta):
    return dwg.tostring().replace("<defs />", meta or "", 1) + "\n"


def oracle_frame(page, parts, meta):
    dwg = _drawing(page)
    for p in parts:
        dwg.add(_path(dwg, p, p.label))
    return _finish(dwg, meta)


def oracle_layered(page, frames, labels, meta):
    dwg = _drawing(page)
    dwg.attribs["xmlns:inkscape"] = INKSCAPE_NS
    dwg.attribs["xmlns:sodipodi"] = SODIPODI_NS
    for i, (parts, label) in enumerate(zip(frames, labels)):
        g = dwg.g(id=f"frame-{i + 1:04d}")
        g.attribs["inkscape:groupmode"] = "layer"
        g.attribs["inkscape:label"] = label
        if i:
            g.attribs["style"] = "display:none"
        for p in parts:
            g.add(_path(dwg, p, f"{p.label}-{i + 1:04d}", label=True))
        dwg.add(g)
    return _finish(dwg, meta)


def oracle_animation(page, frames, fps, interpolate, meta, times):
    dwg = _drawing(page)
    for j, first in enumerate(frames[0]):
        values = [fr[j].d for fr in frames] + ([frames[0][j].d] if interpolate else [])
        el = _path(dwg, first, first.label)
        anim = dwg.animate(attributeName="d", dur=f"{len(frames) / fps:g}s", repeatCount="indefinite")
        anim.attribs["values"] = ";".join(values)
        anim.attribs["keyTimes"] = times
        anim.attribs["calcMode"] = "linear" if interpolate else "discrete"
        el.add(anim)
        dwg.add(el)
    return _finish(dwg, meta)


@settings(max_examples=60, deadline=None, suppress_health_check=list(HealthCheck))
@given(labels=st.lists(text, min_size=1, max_size=3, unique=True),
       styles=st.lists(st.dictionaries(name, text, max_size=3), min_size=3, max_size=3),
       frame_labels=st.lists(text, min_size=4, max_size=4),
       size=st.booleans(), viewbox=st.booleans(), meta=st.booleans(), interpolate=st.booleans(),
       seed=st.integers(0, 2**16))
def test_filled_templates_match_svgwrite_built_whole(labels, styles, frame_labels, size, viewbox, meta, interpolate, seed):
    rng = np.random.default_rng(seed)
    page = Page("200" if size else None, "100.5" if size else None, "0 0 200 100" if viewbox else None)
    frames = []
    for _ in range(4):
        parts = [OutPart(lab, (rng.normal(size=(5, 4)) * 50 + 1j * rng.normal(size=(5, 4)) * 50,),
                         tuple(styles[i].items())) for i, lab in enumerate(labels)]
        frames.append([dataclasses.replace(p, d=d) for p, d in zip(parts, frames_path_data([parts], 3)[0])])
    m = metadata("0.1.0", "ab" * 8) if meta else None
    assert frame_svg(page, frames[0], 3, m) == oracle_frame(page, frames[0], m)
    assert layered_svg(page, frames, frame_labels, 3, m) == oracle_layered(page, frames, frame_labels, m)
    times = ";".join(f"{i / 4:g}" for i in range(4)) + (";1" if interpolate else "")
    # 4 frames at 12 fps: a duration whose shortest form is the same in both
    assert animation_svg(page, frames, 12.5, 3, interpolate, m) == oracle_animation(page, frames, 12.5, interpolate,
                                                                                     m, times)


@settings(max_examples=200, deadline=None)
@given(st.lists(st.tuples(st.floats(-1e6, 1e6), st.floats(-1e6, 1e6)), min_size=1, max_size=20),
       st.integers(0, 6))
def test_coordinates_are_short_and_exact_to_the_precision(points, precision):
    import re

    from svgretarget.io.svgout import path_data

    z = np.array([complex(x, y) for x, y in points])
    d = path_data([z], precision)
    numbers = re.findall(r"[-+0-9.e]+", d)
    assert len(numbers) == 2 * len(points)
    for text, v in zip(numbers, np.column_stack([z.real, z.imag]).ravel()):
        assert abs(float(text) - v) <= 0.5 * 10.0**-precision * (1 + 1e-9) + 1e-9 * abs(v)
        assert text != "-0" and not re.search(r"\.\d*0$|\.$", text), text


def _reference_path_data(contours, precision, closed=()):
    """Path data a number at a time: ``repr`` of ``np.round``, without ``.0`` and ``-0``."""
    def num(v):
        s = repr(float(np.round(v, precision)) + 0.0)
        return s[:-2] if s.endswith(".0") else s

    out = []
    for i, z in enumerate(contours):
        pts = [z[0, 0]] + list(z[:, 1:].ravel()) if z.ndim == 2 else list(z)
        xy = [f"{num(p.real)},{num(p.imag)}" for p in pts]
        end = "Z" if not closed or closed[i] else ""
        out.append("M" + (xy[0] + "C" + " ".join(xy[1:]) if z.ndim == 2 else " ".join(xy)) + end)
    return "".join(out)


EDGES = [0.0, -0.0, -0.004, 0.004, -0.005, 0.005, 0.0005, -0.0015, 1e-7, -1e-7, 1e-4, 5e-5, 0.00015, 1.5e-4,
         2.9996, -2.9996, 999.9996, -999.9996, 0.5, 1.5, 2.5, -0.5, 100.0, -100.0, 1e14, 1e15, 1e16, -1e17,
         123456789.123456, 0.1 + 0.2, 1 / 3, -2 / 3, 4503599627370497.0, 1e-300, float("inf")]


@settings(max_examples=300, deadline=None)
@given(st.integers(0, 2**32 - 1), st.integers(0, 14), st.booleans(), st.booleans())
def test_path_data_matches_a_number_at_a_time(seed, precision, bezier, closed):
    from svgretarget.io.svgout import path_data

    rng = np.random.default_rng(seed)
    size = 4 * int(rng.integers(1, 6)) if bezier else int(rng.integers(1, 12))
    scale = 10.0 ** rng.uniform(-8, 17 if rng.random() < 0.2 else 4, size=2 * size)
    v = rng.choice([-1.0, 1.0], size=2 * size) * scale
    v = np.where(rng.random(2 * size) < 0.3, rng.choice(EDGES[:-1], size=2 * size), v)
    v = np.where(rng.random(2 * size) < 0.2, np.round(v, precision), v)  # exact decimals, whole numbers
    z = (v[0::2] + 1j * v[1::2]).reshape((-1, 4) if bezier else (-1,))
    contours = [z, z[::-1] * 0.5]
    flags = (closed, True)
    assert path_data(contours, precision, flags) == _reference_path_data(contours, precision, flags)


def test_path_data_edge_values_at_every_precision():
    from svgretarget.io.svgout import path_data

    v = np.array(EDGES + [-x for x in EDGES])
    z = np.empty(v.size // 2, dtype=complex)
    z.real, z.imag = v[0::2], v[1::2]
    for precision in range(0, 17):
        for c in (z, z[:32].reshape(-1, 4), z[np.abs(z) < 1e14]):
            assert path_data([c], precision) == _reference_path_data([c], precision), precision


def test_frames_path_data_formats_each_part_as_alone():
    rng = np.random.default_rng(5)
    bez = rng.normal(size=(6, 4)) * 300 + 1j * rng.normal(size=(6, 4))
    poly = rng.normal(size=9) * 0.01 + 1j * rng.normal(size=9)
    parts = [OutPart("a", (bez, poly), closed=(True, False)), OutPart("b", (poly,)),
             OutPart("c", (bez[::-1, ::-1], bez[:2]), closed=(False, True))]
    for precision in (0, 2, 3, 6):
        for p, d in zip(parts, frames_path_data([parts], precision)[0]):
            assert d == _reference_path_data(p.contours, precision, p.closed)

    # a batch of frames at once: each frame's parts as alone, a frame of tiny values among them
    frames = [parts, parts[1:], [OutPart("d", (poly * 1e-9,))], parts[:1]]
    for precision in (0, 3, 6):
        got = frames_path_data(frames, precision)
        assert [len(ds) for ds in got] == [len(f) for f in frames]
        assert got == [[_reference_path_data(p.contours, precision, p.closed) for p in f] for f in frames]


@settings(max_examples=200, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(st.integers(0, 2**32 - 1), st.integers(0, 9))
def test_path_data_by_arithmetic_matches_a_number_at_a_time(monkeypatch, seed, precision):
    from svgretarget.io import svgout

    def refused(*args):
        raise AssertionError("took the number-at-a-time path")

    monkeypatch.setattr(svgout, "_repr_path_data", refused)  # values it writes by arithmetic
    rng = np.random.default_rng(seed)
    v = rng.choice([-1.0, 1.0], size=64) * 10.0 ** rng.uniform(-1, 5, size=64)
    v = np.where(rng.random(64) < 0.3, np.round(v, int(rng.integers(0, precision + 1))), v)
    z = v[0::2] + 1j * v[1::2]
    contours = [z.reshape(-1, 4), z[::-1]]
    assert svgout.path_data(contours, precision, (True, False)) == _reference_path_data(contours, precision,
                                                                                        (True, False))
