"""What the reader made of a file: a text listing, and a plain SVG of every part read.

The plain SVG has the source's page (width, height, viewBox) and one black filled path per part
with the part's fill rule, so that it can be laid over the original (or over Inkscape's drawing of
it) to see what was read and what was not.
"""

from __future__ import annotations

import xml.etree.ElementTree as ET

import numpy as np

from . import leftout
from .svgread import Document, Drawing, Page, read_drawing, read_layers
from .xmlsafe import iterparse, local

SVG_NS = "http://www.w3.org/2000/svg"


def _has_layers(path: str) -> bool:
    """Whether the root has an Inkscape layer among its children (stops at the first one)."""
    depth = 0
    for event, el in iterparse(path):
        if event == "start":
            depth += 1
            if depth == 2 and local(el.tag) == "g" and el.get(
                    "{http://www.inkscape.org/namespaces/inkscape}groupmode") == "layer":
                return True
        else:
            depth -= 1
    return False


def read_for_inspection(path: str) -> Document:
    """A file as the project would read it: its layers when it has Inkscape layers (keys or
    frames), else the whole file as one drawing (a frame of a folder). A layer or file with
    nothing drawable is a drawing of no parts here: inspecting says what was left out of it."""
    if _has_layers(path):
        return read_layers(path, empty_ok=True)
    drawing, page = read_drawing(path, empty_ok=True)
    return Document(path, page, (drawing,), drawing.left_out)


def _style(part) -> str:
    # the fill rule has its own place on the line
    rest = "; ".join(f"{k}:{v}" for k, v in part.style if k != "fill-rule")
    return rest or ("no other style" if dict(part.style).get("fill-rule") else "no style")


def listing(doc: Document) -> list[str]:
    """Lines: per layer or frame, each part with its subpaths (closed or open), fill rule and
    style, and what the layer left out."""
    kind = "layer" if len(doc.layers) > 1 or doc.layers[0].label != _stem(doc.path) else "drawing"
    out = [f"{doc.path}: {len(doc.layers)} {kind}{'s' if len(doc.layers) != 1 else ''}"
           f" (page width={doc.page.width} height={doc.page.height} viewBox={doc.page.viewbox})"]
    for d in doc.layers:
        out.append(f"{kind} {d.label!r}: {len(d.parts)} part{'s' if len(d.parts) != 1 else ''}")
        for p in d.parts:
            shut = ", ".join("closed" if c else "open" for c in p.closed)
            rule = dict(p.style).get("fill-rule", "nonzero")
            out.append(f"  {p.label!r}: {len(p.contours)} subpath{'s' if len(p.contours) != 1 else ''} "
                       f"({shut}), fill-rule {rule}; {_style(p)}")
        if d.left_out:
            out.append(f"  {leftout.line(d.left_out)}")
    if not any(d.parts for d in doc.layers):
        out.append("nothing drawable was read (svgretarget reads filled or stroked paths and basic shapes)")
    return out


def _stem(path: str) -> str:
    import os

    return os.path.splitext(os.path.basename(path))[0]


def path_data(contours, precision: int = 3) -> str:
    """Closed polygons of the contours as path data (a fill closes open subpaths too)."""
    out = []
    for z in contours:
        xy = np.round(np.column_stack([z.real, z.imag]), precision) + 0.0  # no "-0"
        pts = " ".join(f"{x:.{precision}f},{y:.{precision}f}".replace(f".{'0' * precision}", "")
                       for x, y in xy)
        out.append(f"M{pts}Z")
    return "".join(out)


def plain_svg(page: Page, drawings: list[Drawing], precision: int = 3) -> str:
    """Every part of ``drawings`` as one black filled path with its fill rule, on ``page``."""
    attrs = {"xmlns": SVG_NS}
    for name, value in (("width", page.width), ("height", page.height), ("viewBox", page.viewbox)):
        if value is not None:
            attrs[name] = value
    root = ET.Element("svg", attrs)
    for d in drawings:
        g = ET.SubElement(root, "g", {"id": d.label})
        for p in d.parts:
            rule = dict(p.style).get("fill-rule", "nonzero")
            ET.SubElement(g, "path", {"d": path_data(p.contours, precision), "fill": "#000",
                                      "fill-rule": "evenodd" if rule == "evenodd" else "nonzero"})
    return ET.tostring(root, encoding="unicode") + "\n"
