"""The Inkscape effect (Extensions > Animation > Retarget): its installation, and the work it asks
of this package.

Inkscape runs an effect with the system's ``python3`` and its own ``inkex``, where svgretarget is
usually not installed. So ``svgretarget inkscape install`` writes the effect (``.inx`` and a small
inkex script) into Inkscape's user extensions folder with the path of *this* Python written into
the script; the script saves the open document, runs ``python -m svgretarget inkscape effect`` on
it with that Python, and puts the frames it gets back into the document as a layer.

The document holds the inputs as top-level layers labelled ``source keys``, ``source frames`` and
``target keys``, each with one sublayer per pose or frame; :func:`split_document` turns them into
the three keyframe files a job reads.
"""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
import tempfile

from .errors import InputError, SvgRetargetError
from .io.xmlsafe import local, parse_svg

EFFECT_ID = "org.svgretarget.retarget"
INPUT_LAYERS = ("source keys", "source frames", "target keys")
OUTPUT_LAYER = "retargeted"
METHODS = ("multiscale", "single", "nearest")
#: The installed files' names (in the extensions folder).
SCRIPT = "svgretarget_retarget.py"
INX = "svgretarget_retarget.inx"
#: The placeholder in the script template that install replaces with the Python to run.
PYTHON_SLOT = "@SVGRETARGET_PYTHON@"

INKSCAPE_NS = "http://www.inkscape.org/namespaces/inkscape"
_GROUPMODE = f"{{{INKSCAPE_NS}}}groupmode"
_LABEL = f"{{{INKSCAPE_NS}}}label"
#: Style properties of a top-level layer not handed down to its sublayers when they move to the
#: top: whether it is shown (a hidden input layer is still an input) and what does not inherit.
_NOT_HANDED_DOWN = {"display", "visibility", "opacity", "filter", "mask", "clip-path"}


def _is_layer(el) -> bool:
    return local(el.tag) == "g" and el.get(_GROUPMODE) == "layer"


def _label(el) -> str:
    return (el.get(_LABEL) or el.get("id") or "").strip()


def _style_handed_down(style: str | None) -> str:
    keep = []
    for decl in (style or "").split(";"):
        name, _, value = decl.partition(":")
        if value.strip() and name.strip().lower() not in _NOT_HANDED_DOWN:
            keep.append(f"{name.strip()}:{value.strip()}")
    return ";".join(keep)


def split_document(path: str, folder: str) -> dict[str, str]:
    """Write the document's three input layers as three keyframe files in ``folder``.

    Each file is the document without its top-level layers (so ``<defs>``, ``<style>``, the page
    and the viewBox stay) plus the input layer's sublayers moved to the top, in document order.
    A sublayer moved up keeps the layer's transform (prepended to its own) and the layer's
    inherited style (before its own).

    Returns
    -------
    dict
        ``{"source keys": path, "source frames": path, "target keys": path}``.

    Raises
    ------
    InputError
        Naming the layer missing, doubled or without sublayers, and the top-level layers found.
    """
    import xml.etree.ElementTree as ET

    root = parse_svg(path)
    tops = [el for el in root if _is_layer(el)]
    found = ", ".join(repr(_label(el)) for el in tops) or "none"
    by_label: dict[str, list] = {}
    for el in tops:
        by_label.setdefault(_label(el).lower(), []).append(el)
    problems = []
    for name in INPUT_LAYERS:
        layers = by_label.get(name, [])
        if not layers:
            problems.append(f"no top-level layer labelled {name!r}")
        elif len(layers) > 1:
            problems.append(f"{len(layers)} top-level layers labelled {name!r}, expected one")
        elif not any(_is_layer(el) for el in layers[0]):
            what = "frame" if name == "source frames" else "pose"
            problems.append(f"layer {name!r} has no sublayers: expected one sublayer per {what}")
    if problems:
        raise InputError(f"{'; '.join(problems)} (top-level layers found: {found}). The effect reads "
                         f"layers labelled {', '.join(repr(n) for n in INPUT_LAYERS)}, each with one "
                         "sublayer per pose or frame")
    for el in tops:
        root.remove(el)
    os.makedirs(folder, exist_ok=True)
    out = {}
    for name in INPUT_LAYERS:
        layer = by_label[name][0]
        moved = []
        for child in layer:
            if not _is_layer(child):
                continue
            transform = " ".join(t for t in (layer.get("transform"), child.get("transform")) if t)
            if transform:
                child.set("transform", transform)
            style = ";".join(s for s in (_style_handed_down(layer.get("style")), child.get("style")) if s)
            if style:
                child.set("style", style)
            moved.append(child)
        root.extend(moved)
        file = os.path.join(folder, name.replace(" ", "_") + ".svg")
        ET.ElementTree(root).write(file, encoding="utf-8", xml_declaration=True)
        for child in moved:
            root.remove(child)
        out[name] = file
    return out


_PREFIX = {"source keys": "sk-", "source frames": "sf-", "target keys": "tk-"}


def _prefix_ids(elements, prefix: str) -> None:
    """Prefix every id under ``elements`` (and the ``#id`` references to them), so that three
    files' ids do not clash in one document; an element named only by its id is labelled with it,
    so that it reads as before."""
    import re

    ids = {el.get("id") for top in elements for el in top.iter() if el.get("id")}
    if not ids:
        return
    ref = re.compile(r"#([^\s\)'\"]+)")

    def sub(text: str) -> str:
        return ref.sub(lambda m: f"#{prefix}{m.group(1)}" if m.group(1) in ids else m.group(0), text)

    for top in elements:
        for el in top.iter():
            for name, value in list(el.attrib.items()):
                if name == "id":
                    if _LABEL not in el.attrib:
                        el.set(_LABEL, value)
                    el.set("id", prefix + value)
                elif "#" in value and (local(name) == "href" or "url(" in value):
                    el.set(name, sub(value))


def combine_files(source_keys: str, source_frames: str, target_keys: str, out: str, force: bool = False) -> str:
    """One document for the effect from three keyframe files: the page of ``source_frames``,
    and per file a top-level layer (``source keys``, ``source frames``, ``target keys``) holding
    that file's layers (or top-level groups) as sublayers, with its ``<defs>`` and styles. Ids
    are prefixed per file (``sk-``, ``sf-``, ``tk-``). Written under the overwrite rule
    (:func:`svgretarget.io.manifest.write_file`; ``force`` overrides it). Returns ``out``."""
    import xml.etree.ElementTree as ET

    from .io import manifest

    manifest.check([out], force)

    ET.register_namespace("", "http://www.w3.org/2000/svg")
    ET.register_namespace("inkscape", INKSCAPE_NS)
    ET.register_namespace("sodipodi", "http://sodipodi.sourceforge.net/DTD/sodipodi-0.dtd")
    ET.register_namespace("xlink", "http://www.w3.org/1999/xlink")
    page = parse_svg(source_frames)
    doc = ET.Element(page.tag, {k: v for k, v in page.attrib.items() if local(k) in ("width", "height", "viewBox")})
    layers = []
    for name, path in zip(INPUT_LAYERS, (source_keys, source_frames, target_keys)):
        root = parse_svg(path)
        poses = [el for el in root if _is_layer(el)] or [el for el in root if local(el.tag) == "g"]
        if not poses:
            raise InputError(f"{path}: no layers or top-level groups: expected one per pose or frame")
        rest = [el for el in root if el not in poses and local(el.tag) in ("defs", "style")]
        _prefix_ids(poses + rest, _PREFIX[name])
        doc.extend(rest)
        layer = ET.Element("{http://www.w3.org/2000/svg}g", {"id": name.replace(" ", "-"), _GROUPMODE: "layer",
                                                               _LABEL: name})
        for el in poses:
            el.set(_GROUPMODE, "layer")
        layer.extend(poses)
        layers.append(layer)
    doc.extend(layers)
    manifest.write_file(out, ET.tostring(doc, encoding="unicode", xml_declaration=True) + "\n", force, seal=True)
    return out


def effect_job(document: str, out: str, folder: str, method: str = "multiscale", J: int | None = None,
               samples: int = 256, fps: float = 12.0):
    """The job the effect runs: the default pipeline on the document's three input layers (split
    into ``folder``), with the dialog's method, J and samples, writing the layered file ``out``."""
    from .config import parse_job

    if method not in METHODS:
        raise InputError(f"method {method!r}: expected one of {', '.join(METHODS)}")
    files = split_document(document, folder)
    weights = {"use": method}
    if J and method != "nearest":
        weights["with"] = {"J": J}
    data = {"source": {"keys": files["source keys"], "frames": files["source frames"]},
            "target": {"keys": files["target keys"]},
            "output": {"layered": out, "fps": fps},
            "pipeline": ["load", {"use": "sample", "with": {"samples": samples}}, "register", "fourier", weights,
                         "retarget", "write"]}
    return parse_job(data, folder, "the effect's options")


def run_effect(document: str, out: str, method: str = "multiscale", J: int | None = None, samples: int = 256,
               fps: float = 12.0, force: bool = False):
    """Retarget the document's input layers; write the frames to ``out`` as a layered file (a
    layer per frame, all hidden but the first), which the effect puts into the document. ``out``
    is written under the overwrite rule (checked before the work; ``force`` overrides it)."""
    import dataclasses

    from .io import manifest
    from .pipeline import run

    manifest.check([out], force)
    folder = tempfile.mkdtemp(prefix="svgretarget-effect-")
    try:
        spec = effect_job(document, os.path.join(folder, "out", "layered.svg"), folder, method, J, samples, fps)
        job = run(dataclasses.replace(spec, force=True))  # a fresh temporary folder: nothing of the user's
        with open(spec.output.layered, "rb") as fh:
            manifest.write_file(out, fh.read(), force)  # already sealed by the write stage
        return job
    finally:
        shutil.rmtree(folder, ignore_errors=True)


def extensions_dir(inkscape: str | None = None) -> str:
    """Inkscape's user extensions folder: ``$INKSCAPE_PROFILE_DIR/extensions`` when that is set
    (Inkscape reads it too), else ``inkscape --user-data-directory``/extensions."""
    profile = os.environ.get("INKSCAPE_PROFILE_DIR")
    if profile:
        return os.path.join(profile, "extensions")
    exe = inkscape or shutil.which("inkscape")
    if not exe:
        raise SvgRetargetError("inkscape is not on PATH: give the extensions folder with --dir "
                               "(Edit > Preferences > System > User extensions in Inkscape)")
    try:
        res = subprocess.run([exe, "--user-data-directory"], capture_output=True, text=True, timeout=60,
                             stdin=subprocess.DEVNULL)
    except (OSError, subprocess.TimeoutExpired) as exc:
        raise SvgRetargetError(f"{exe} --user-data-directory failed ({exc}): give the folder with --dir") from None
    lines = [ln.strip() for ln in res.stdout.splitlines() if ln.strip()]
    if res.returncode != 0 or not lines:
        raise SvgRetargetError(f"{exe} --user-data-directory printed no folder: give the folder with --dir")
    return os.path.join(lines[-1], "extensions")


def _template(name: str) -> str:
    from importlib import resources

    return resources.files("svgretarget").joinpath("inkext", name).read_text(encoding="utf-8")


def install(folder: str | None = None, python: str | None = None, force: bool = False) -> list[str]:
    """Install the effect into ``folder`` (default: :func:`extensions_dir`); the script runs
    svgretarget with ``python`` (default: the Python running this, as it is named, so that a
    virtual environment's stays itself). Files of the same names that svgretarget did not write
    are refused unless ``force``. Returns the files written."""
    from .io import manifest

    folder = os.path.abspath(folder or extensions_dir())
    python = os.path.abspath(python or sys.executable)
    script = _template(SCRIPT)
    if PYTHON_SLOT not in script:  # pragma: no cover - the template ships with it
        raise SvgRetargetError(f"the effect's script template has no {PYTHON_SLOT}")
    script = script.replace(PYTHON_SLOT, python.replace("\\", "\\\\").replace('"', '\\"'))
    files = ((INX, _template(INX)), (SCRIPT, script))
    manifest.check([os.path.join(folder, name) for name, _ in files], force)
    written = []
    for name, text in files:
        path = os.path.join(folder, name)
        manifest.write_file(path, text, force)
        written.append(path)
    return written
