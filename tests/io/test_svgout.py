"""How the writer uses svgwrite: svgwrite builds each job's templates once (with slots for the
path data, the frame numbers and labels), and every frame only fills the slots. Filled templates
must give, byte for byte, the documents svgwrite builds element by element with the real values
(escaping of labels and styles included)."""

import numpy as np
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from svgretarget.io.svgout import (INKSCAPE_NS, SODIPODI_NS, OutPart, animation_svg, frame_svg, layered_svg,
                                   metadata, with_path_data)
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
        frames.append(with_path_data(parts, 3))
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
