#!/usr/bin/env python3
"""Extensions > Animation > Retarget: svgretarget's Inkscape effect.

Installed by ``svgretarget inkscape install``, which wrote the Python that runs svgretarget into
``PYTHON`` below. Inkscape runs this script with the system's python3 and its bundled inkex; the
script saves the open document, runs ``PYTHON -m svgretarget inkscape effect`` on it, and puts
the frames it gets back into the document as the top-level layer ``retargeted`` (replacing the
one a previous run made). It also runs as a filter: ``python3 svgretarget_retarget.py in.svg >
out.svg`` (with inkex on PYTHONPATH).

Errors are one message through inkex (a dialog in Inkscape). Inkscape opens that dialog for
anything the script writes to stderr, which hangs a headless run (``inkscape --batch-process``)
with no one to close it; there, stderr goes to Inkscape's own stderr instead.
"""

import io
import os
import subprocess
import sys
import tempfile
import warnings

PYTHON = "@SVGRETARGET_PYTHON@"
OUTPUT_LAYER = "retargeted"
NS = "urn:svgretarget:1"


def _batch_inkscape():
    """The pid of the headless Inkscape (``--batch-process``) that runs this script, or None.

    Inkscape starts effects in its own process group (through an intermediate process: the
    parent is init) and reads their stderr through a pipe; its command line says whether it runs
    headless (no environment variable does). Of the Inkscapes in the group, the one holding that
    pipe: two headless runs started from one shell share the group."""
    try:
        group = os.getpgrp()
        pipe = f"pipe:[{os.fstat(2).st_ino}]"
        pids = [int(d) for d in os.listdir("/proc") if d.isdigit()]
    except (OSError, AttributeError):
        return None
    for pid in pids:
        try:
            if pid == os.getpid() or os.getpgid(pid) != group:
                continue
            with open(f"/proc/{pid}/cmdline", "rb") as fh:
                argv = fh.read().split(b"\0")
            if not (argv and os.path.basename(argv[0]).startswith(b"inkscape") and b"--batch-process" in argv):
                continue
            if any(os.readlink(f"/proc/{pid}/fd/{fd}") == pipe for fd in os.listdir(f"/proc/{pid}/fd")):
                return pid
        except OSError:
            continue
    return None


def _stderr_to_inkscape():
    """In a headless run, send this process's stderr to the Inkscape's own (its terminal)."""
    pid = _batch_inkscape()
    if pid is None:
        return
    try:
        fd = os.open(f"/proc/{pid}/fd/2", os.O_WRONLY | os.O_APPEND)
    except OSError:
        fd = os.open(os.devnull, os.O_WRONLY)
    os.dup2(fd, 2)
    os.close(fd)


_stderr_to_inkscape()
warnings.simplefilter("ignore")  # a warning on stderr would open a dialog too

try:
    import inkex
    from lxml import etree  # inkex's own parser
except ImportError as exc:  # pragma: no cover - depends on the system's python3
    if __name__ != "__main__":
        raise
    sys.stderr.write(f"svgretarget: Inkscape's inkex cannot be imported by {sys.executable} ({exc}); "
                     "install Inkscape's Python modules (lxml, cssselect, numpy)\n")
    sys.exit(1)


def _message(stderr: str) -> str:
    """svgretarget's own error lines (``error: ...``) in one line, else the last line it printed."""
    lines = [ln.strip() for ln in (stderr or "").splitlines() if ln.strip()]
    errors = [ln[len("error: "):] for ln in lines if ln.startswith("error: ")]
    if errors:
        return "svgretarget: " + "; ".join(errors)
    return "svgretarget failed: " + (lines[-1] if lines else "no message")


class Retarget(inkex.EffectExtension):
    """Replace the layer ``retargeted`` with the frames svgretarget makes of the input layers."""

    def add_arguments(self, pars):
        pars.add_argument("--method", default="multiscale")
        pars.add_argument("--J", type=int, default=0)
        pars.add_argument("--samples", type=int, default=256)
        pars.add_argument("--fps", type=float, default=12.0)

    def load(self, stream):
        # inkex prints a page on a parse error, then fails with a traceback: say it in one line
        data = stream.read()
        try:
            etree.fromstring(data, parser=etree.XMLParser(huge_tree=True))
        except etree.XMLSyntaxError as exc:
            name = self.options.input_file if isinstance(self.options.input_file, str) else "the document"
            raise inkex.AbortExtension(f"svgretarget: {name}: not a well-formed SVG document ({exc})") from None
        return super().load(io.BytesIO(data))

    def effect(self):
        if not os.path.exists(PYTHON):
            raise inkex.AbortExtension(
                f"svgretarget: the Python it was installed with is gone ({PYTHON}); run "
                "`svgretarget inkscape install` again where svgretarget is installed")
        opts = self.options
        with tempfile.TemporaryDirectory(prefix="svgretarget-inkscape-") as tmp:
            doc = os.path.join(tmp, "document.svg")
            out = os.path.join(tmp, "frames.svg")
            self.document.write(doc)
            cmd = [PYTHON, "-m", "svgretarget", "inkscape", "effect", doc, "--out", out,
                   "--method", str(opts.method), "--J", str(opts.J), "--samples", str(opts.samples),
                   "--fps", repr(float(opts.fps))]
            env = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "PYTHONHOME")}
            try:
                res = subprocess.run(cmd, cwd=tmp, env=env, stdin=subprocess.DEVNULL, capture_output=True,
                                     text=True, errors="replace")
            except OSError as exc:
                raise inkex.AbortExtension(f"svgretarget: cannot run {PYTHON}: {exc.strerror}") from None
            if res.returncode != 0 or not os.path.exists(out):
                raise inkex.AbortExtension(_message(res.stderr))
            frames = [el for el in inkex.load_svg(out).getroot() if isinstance(el, inkex.Layer)]
        if not frames:
            raise inkex.AbortExtension("svgretarget wrote no frames")
        self.replace_layer(frames)

    def replace_layer(self, frames):
        svg = self.svg
        old = [el for el in svg if isinstance(el, inkex.Layer) and el.label == OUTPUT_LAYER]
        # parsed rather than made, so that it declares its own namespace prefix (svgretarget:fps)
        layer = inkex.load_svg(io.BytesIO(
            f'<g xmlns="http://www.w3.org/2000/svg" xmlns:inkscape="http://www.inkscape.org/namespaces/inkscape" '
            f'xmlns:svgretarget="{NS}" inkscape:groupmode="layer" inkscape:label="{OUTPUT_LAYER}" '
            f'svgretarget:fps="{float(self.options.fps)!r}"/>'.encode())).getroot()
        if old:
            old[0].addprevious(layer)
        else:
            svg.append(layer)
        for el in old:
            el.getparent().remove(el)
        taken = set(svg.get_ids())
        for frame in frames:
            layer.append(frame)
            for el in frame.iter():
                old_id = el.get("id")
                if old_id is None:
                    continue
                new_id = f"{OUTPUT_LAYER}-{old_id}"
                if new_id in taken:
                    new_id = svg.get_unique_id(new_id + "-")
                el.set("id", new_id)
                taken.add(new_id)
        layer.set("id", OUTPUT_LAYER if OUTPUT_LAYER not in taken else svg.get_unique_id(OUTPUT_LAYER + "-"))


if __name__ == "__main__":
    try:
        Retarget().run()
    except SystemExit as exc:
        # inkex exits -5 (251) after its one-line message; a filter's failure is status 1
        if exc.code == getattr(inkex.utils, "ABORT_STATUS", -5):
            sys.exit(1)
        raise
