"""Random and mutated inputs to the three entry points: only the project's own errors may escape.

``SVGRETARGET_FUZZ=10000 pytest tests/test_fuzz.py`` is the long fuzz run (10,000 inputs each).
"""

import os

from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from svgretarget.config import load_job
from svgretarget.errors import SvgRetargetError
from svgretarget.io.geometry import path_to_polylines
from svgretarget.io.svgread import FrameSource, read_drawing, read_layers

N = int(os.environ.get("SVGRETARGET_FUZZ", "150"))
FUZZ = settings(max_examples=N, deadline=None, suppress_health_check=list(HealthCheck))

VALID_D = "M10,10 C20,0 30,0 40,10 A5 5 30 1 0 50,20 q5,5 10,0 L40,40 h-5 v-5 s1,2 3,4 t2,2 Z m1,1 l2,2 z"
VALID_SVG = (b'<?xml version="1.0"?>\n<svg xmlns="http://www.w3.org/2000/svg" '
             b'xmlns:inkscape="http://www.inkscape.org/namespaces/inkscape" xmlns:xlink="http://www.w3.org/1999/xlink" '
             b'viewBox="0 0 100 100"><defs><circle id="c" r="3"/></defs>'
             b'<g inkscape:groupmode="layer" inkscape:label="a" transform="rotate(10 5 5) scale(2)">'
             b'<rect x="1" y="1" width="5" height="4" rx="1"/><use xlink:href="#c" x="3"/>'
             b'<path style="fill:red" d="' + VALID_D.encode() + b'"/></g>'
             b'<g inkscape:groupmode="layer" inkscape:label="b"><ellipse cx="5" cy="5" rx="2" ry="1"/>'
             b'<polygon points="0,0 3,0 3,3"/></g></svg>')
VALID_YAML = ("source:\n  keys: k.svg\n  frames: f/*.svg\n  driver: body\ntarget: {keys: t.svg}\n"
              "output: {frames: out, animation: a.svg, fps: 24}\npipeline:\n  - load\n"
              "  - {use: sample, with: {samples: 128}}\n  - register\n  - bbox\n"
              "  - {use: multiscale, with: {J: 2, bands: [1, 2, 8], nonneg: true}}\n  - retarget\n  - write\n")


def mutations(seed: bytes):
    """Byte strings made from ``seed`` by deleting, inserting, replacing and duplicating runs."""
    op = st.tuples(st.sampled_from(["del", "ins", "rep", "dup"]), st.integers(0, len(seed)),
                   st.integers(0, 40), st.binary(min_size=1, max_size=12))

    def apply(ops):
        data = bytearray(seed)
        for kind, pos, length, chunk in ops:
            pos = min(pos, len(data))
            if kind == "del":
                del data[pos:pos + length]
            elif kind == "ins":
                data[pos:pos] = chunk
            elif kind == "rep":
                data[pos:pos + len(chunk)] = chunk
            else:
                data[pos:pos] = data[pos:pos + length]
        return bytes(data)

    return st.lists(op, min_size=1, max_size=6).map(apply)


PATH_ALPHABET = st.sampled_from(list("MmLlHhVvCcSsQqTtAaZz0123456789.,-+eE \n") + ["nan", "inf", "1e308"])


@FUZZ
@given(st.one_of(st.lists(PATH_ALPHABET, max_size=60).map("".join),
                 mutations(VALID_D.encode()).map(lambda b: b.decode("latin-1"))))
def test_path_data_parser(d):
    try:
        for z, closed in path_to_polylines(d):
            assert z.dtype.kind == "c" and z.ndim == 1 and isinstance(closed, bool)
    except SvgRetargetError:
        pass


@FUZZ
@given(st.one_of(mutations(VALID_SVG), st.binary(max_size=200)))
def test_svg_reader(tmp_path_factory, data):
    f = tmp_path_factory.mktemp("fz") / "x.svg"
    f.write_bytes(data)
    for reader in (read_layers, read_drawing, lambda p: list(FrameSource(p, tolerant=True))):
        try:
            reader(str(f))
        except SvgRetargetError:
            pass


@FUZZ
@given(st.one_of(mutations(VALID_YAML.encode()), st.text(max_size=200).map(str.encode)))
def test_yaml_loader(tmp_path_factory, data):
    f = tmp_path_factory.mktemp("fz") / "job.yaml"
    f.write_bytes(data)
    try:
        load_job(str(f))
    except SvgRetargetError:
        pass
