"""The Inkscape effect (issue 14): the document split into keyframe files, the install, the
effect's script run as a filter with the system's python3 and Inkscape's inkex, and run by
Inkscape itself headless (``xvfb-run -a inkscape -g --batch-process``), on the hop example.

The Inkscape tests need inkscape, xvfb-run and the system python3's lxml and cssselect
(``.ci/run`` installs them); outside CI a missing one skips them, in CI it fails them.
"""

import os
import shutil
import signal
import subprocess
import sys
import time
import uuid
import xml.etree.ElementTree as ET

import pytest
from typer.testing import CliRunner

from svgretarget import inkscape
from svgretarget.cli import app
from svgretarget.errors import InputError
from svgretarget.io.svgread import read_layers

SVG = "{http://www.w3.org/2000/svg}"
LABEL = "{http://www.inkscape.org/namespaces/inkscape}label"
GROUPMODE = "{http://www.inkscape.org/namespaces/inkscape}groupmode"
INKEX = "/usr/share/inkscape/extensions"
SYSTEM_PYTHON = "/usr/bin/python3"
runner = CliRunner()


@pytest.fixture
def document(hop, tmp_path):
    """The hop example's three files as the three input layers of one document."""
    return inkscape.combine_files(str(hop / "source_keys.svg"), str(hop / "source_frames.svg"),
                                  str(hop / "target_keys.svg"), str(tmp_path / "doc.svg"))


@pytest.fixture(scope="module")
def expected(tmp_path_factory, root):
    """The path data of every frame ``svgretarget retarget`` writes for hop, default pipeline."""
    out = tmp_path_factory.mktemp("expected") / "frames"
    hop = os.path.join(root, "examples", "hop")
    res = runner.invoke(app, ["retarget", f"{hop}/source_keys.svg", f"{hop}/target_keys.svg",
                              f"{hop}/source_frames.svg", "-o", str(out), "-q"])
    assert res.exit_code == 0, res.output
    files = sorted(os.listdir(out))
    files = [f for f in files if f.startswith("frame-")]
    return [[p.get("d") for p in ET.parse(out / f).getroot().iter(f"{SVG}path")] for f in files]


@pytest.fixture
def broken(document, tmp_path):
    """The document without a 'target keys' layer (relabelled)."""
    path = tmp_path / "broken.svg"
    path.write_text(open(document).read().replace('inkscape:label="target keys"', 'inkscape:label="targets"'))
    return str(path)


def retargeted(path):
    """The ``retargeted`` layers of a document, and its input layers' labels."""
    root = ET.parse(path).getroot()
    layers = [g for g in root if g.tag == f"{SVG}g" and g.get(GROUPMODE) == "layer"]
    return [g for g in layers if g.get(LABEL) == "retargeted"], [g.get(LABEL) for g in layers]


def check_frames(path, expected):
    """One ``retargeted`` layer with a sublayer per frame, the first shown and the rest hidden,
    whose paths are those of ``svgretarget retarget``; the input layers kept."""
    found, labels = retargeted(path)
    assert len(found) == 1
    assert labels == ["source keys", "source frames", "target keys", "retargeted"]
    subs = list(found[0])
    assert all(g.get(GROUPMODE) == "layer" for g in subs)
    assert len(subs) == len(expected) == 24
    assert [g.get(LABEL) for g in subs] == [f"frame {i:02d}" for i in range(1, 25)]
    assert "display:none" not in (subs[0].get("style") or "")
    assert all("display:none" in (g.get("style") or "") for g in subs[1:])
    assert [[p.get("d") for p in g.iter(f"{SVG}path")] for g in subs] == expected
    ids = [el.get("id") for el in ET.parse(path).getroot().iter() if el.get("id")]
    assert len(ids) == len(set(ids))


# -- the library and the commands --------------------------------------------------------------


def test_split_document_gives_each_input_layer_its_own_keyframe_file(document, hop, tmp_path):
    files = inkscape.split_document(document, str(tmp_path / "split"))
    for name, original in (("source keys", "source_keys.svg"), ("source frames", "source_frames.svg"),
                           ("target keys", "target_keys.svg")):
        got, want = read_layers(files[name]), read_layers(str(hop / original))
        assert [d.label for d in got.layers] == [d.label for d in want.layers]
        assert [p.label for d in got.layers for p in d.parts] == [p.label for d in want.layers for p in d.parts]
        for a, b in zip(got.layers, want.layers):
            for pa, pb in zip(a.parts, b.parts):
                assert all((za == zb).all() for za, zb in zip(pa.contours, pb.contours))


def test_split_document_hands_the_layer_transform_and_style_down(tmp_path):
    def layer(label, body, extra=""):
        return f'<g inkscape:groupmode="layer" inkscape:label="{label}" {extra}>{body}</g>'

    pose = layer("p", '<path d="M0,0 L10,0 L10,10 Z"/>', 'transform="scale(2)"')
    doc = tmp_path / "d.svg"
    doc.write_text('<svg xmlns="http://www.w3.org/2000/svg" xmlns:inkscape="http://www.inkscape.org/namespaces/'
                   'inkscape" viewBox="0 0 100 100">'
                   + layer("source keys", pose, 'transform="translate(5,0)" style="display:none;fill:#f00"')
                   + layer("source frames", pose) + layer("target keys", pose) + "</svg>")
    files = inkscape.split_document(str(doc), str(tmp_path / "s"))
    part = read_layers(files["source keys"]).layers[0].parts[0]
    z = part.contours[0]
    assert (z.real.min(), z.real.max(), z.imag.max()) == pytest.approx((5.0, 25.0, 20.0))  # translate(5,0) scale(2)
    assert dict(part.style).get("fill") in ("#f00", "#ff0000")
    assert read_layers(files["target keys"]).layers[0].parts[0].contours[0].real.max() == pytest.approx(20.0)


@pytest.mark.parametrize("edit, said", [
    (lambda t: t.replace('inkscape:label="target keys"', 'inkscape:label="targets"'),
     "no top-level layer labelled 'target keys'"),
    (lambda t: t.replace('inkscape:label="target keys"', 'inkscape:label="source keys"'),
     "2 top-level layers labelled 'source keys'"),
])
def test_a_document_without_its_input_layers_is_one_readable_error(document, tmp_path, edit, said):
    bad = tmp_path / "bad.svg"
    bad.write_text(edit(open(document).read()))
    with pytest.raises(InputError, match=said) as info:
        inkscape.split_document(str(bad), str(tmp_path / "s"))
    assert "top-level layers found: 'source keys', 'source frames'" in str(info.value)
    res = runner.invoke(app, ["inkscape", "effect", str(bad), "-o", str(tmp_path / "o.svg")])
    assert res.exit_code == 1
    assert said in res.output and "Traceback" not in res.output


def test_a_layer_without_sublayers_is_named(tmp_path):
    doc = tmp_path / "d.svg"
    doc.write_text('<svg xmlns="http://www.w3.org/2000/svg" xmlns:inkscape="http://www.inkscape.org/namespaces/'
                   'inkscape"><g inkscape:groupmode="layer" inkscape:label="source keys"><path d="M0,0 L1,1 L1,0Z"/></g>'
                   '<g inkscape:groupmode="layer" inkscape:label="source frames"/>'
                   '<g inkscape:groupmode="layer" inkscape:label="target keys"/></svg>')
    with pytest.raises(InputError, match="layer 'source frames' has no sublayers: expected one sublayer per frame"):
        inkscape.split_document(str(doc), str(tmp_path / "s"))


def test_effect_command_writes_the_frames_of_retarget(document, tmp_path, expected):
    out = tmp_path / "frames.svg"
    res = runner.invoke(app, ["inkscape", "effect", document, "-o", str(out)])
    assert res.exit_code == 0, res.output
    layers = [g for g in ET.parse(out).getroot() if g.get(GROUPMODE) == "layer"]
    assert [[p.get("d") for p in g.iter(f"{SVG}path")] for g in layers] == expected


def test_effect_options_reach_the_pipeline(document, tmp_path):
    spec = inkscape.effect_job(document, str(tmp_path / "o.svg"), str(tmp_path / "s"), "single", 2, 128, 24.0)
    steps = {s.use: s.config for s in spec.pipeline}
    assert steps["single"].J == 2 and steps["sample"].samples == 128 and spec.output.fps == 24.0
    spec = inkscape.effect_job(document, str(tmp_path / "o.svg"), str(tmp_path / "s"), "nearest", 2)
    assert "nearest" in {s.use for s in spec.pipeline}
    with pytest.raises(InputError, match="method 'best'"):
        inkscape.effect_job(document, str(tmp_path / "o.svg"), str(tmp_path / "s"), "best")


def test_install_writes_the_inx_and_the_script_with_this_python(tmp_path, monkeypatch):
    res = runner.invoke(app, ["inkscape", "install", "--dir", str(tmp_path / "ext")])
    assert res.exit_code == 0, res.output
    inx = ET.parse(tmp_path / "ext" / inkscape.INX).getroot()
    ns = "{http://www.inkscape.org/namespace/inkscape/extension}"
    assert inx.find(f"{ns}id").text == "org.svgretarget.retarget"
    assert inx.find(f"{ns}name").text == "Retarget"
    assert inx.find(f".//{ns}effects-menu/{ns}submenu").get("name") == "Animation"
    assert {p.get("name") for p in inx.iter(f"{ns}param")} == {"method", "J", "samples", "fps"}
    script = (tmp_path / "ext" / inkscape.SCRIPT).read_text()
    assert f'PYTHON = "{os.path.abspath(sys.executable)}"' in script
    assert inkscape.PYTHON_SLOT not in script
    monkeypatch.setenv("INKSCAPE_PROFILE_DIR", str(tmp_path / "profile"))
    assert inkscape.extensions_dir() == str(tmp_path / "profile" / "extensions")
    res = runner.invoke(app, ["inkscape", "install"])
    assert res.exit_code == 0, res.output
    assert (tmp_path / "profile" / "extensions" / inkscape.SCRIPT).exists()


# -- the effect's script with the system's python3 and inkex ---------------------------------


def _system_inkex(need):
    need("python3 with Inkscape's inkex", SYSTEM_PYTHON if os.path.exists(INKEX) else None)
    ok = subprocess.run([SYSTEM_PYTHON, "-c", "import inkex"], env={**os.environ, "PYTHONPATH": INKEX},
                        capture_output=True)
    if ok.returncode != 0:
        need("the system python3's lxml and cssselect (python3-lxml, python3-cssselect)", None)


@pytest.fixture
def installed(need, tmp_path):
    _system_inkex(need)
    profile = tmp_path / "profile"
    inkscape.install(str(profile / "extensions"))
    return profile


def _filter(profile, doc, out, *args):
    with open(out, "wb") as fh:
        return subprocess.run([SYSTEM_PYTHON, str(profile / "extensions" / inkscape.SCRIPT), *args, doc], stdout=fh,
                              stderr=subprocess.PIPE, text=True, timeout=300,
                              env={**os.environ, "PYTHONPATH": INKEX})


def test_script_as_a_filter_adds_the_retargeted_layer_and_replaces_it(installed, document, tmp_path, expected):
    first, second = tmp_path / "once.svg", tmp_path / "twice.svg"
    res = _filter(installed, document, first)
    assert res.returncode == 0 and res.stderr == "", res.stderr
    check_frames(first, expected)
    assert retargeted(first)[0][0].get("{urn:svgretarget:1}fps") == "12.0"
    # inkex writes nothing when the document is unchanged, so the second run changes the fps
    res = _filter(installed, str(first), second, "--fps=24")
    assert res.returncode == 0 and res.stderr == "", res.stderr
    check_frames(second, expected)
    assert retargeted(second)[0][0].get("{urn:svgretarget:1}fps") == "24.0"


def test_script_as_a_filter_says_one_readable_error(installed, broken, tmp_path):
    res = _filter(installed, broken, tmp_path / "out.svg")
    assert res.returncode == 1  # not inkex's abort status, -5 (251)
    lines = res.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("svgretarget: no top-level layer labelled 'target keys'")


def test_script_as_a_filter_says_when_the_document_is_not_xml(installed, tmp_path):
    bad = tmp_path / "bad.svg"
    bad.write_text("<svg><g>")
    res = _filter(installed, str(bad), tmp_path / "out.svg")
    assert res.returncode == 1 and "Traceback" not in res.stderr
    lines = res.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith(f"svgretarget: {bad}: not a well-formed SVG document ("), lines


def test_script_as_a_filter_keeps_its_error_beside_another_headless_inkscape(installed, broken, tmp_path):
    # a headless Inkscape in the same process group (another test run from the same shell) is not
    # the one running the script: the message stays on the script's own stderr
    other = subprocess.Popen(["inkscape", "-c", "import sys; sys.stdin.read()", "--batch-process"],
                             executable=SYSTEM_PYTHON, stdin=subprocess.PIPE, stderr=subprocess.PIPE)
    try:
        res = _filter(installed, broken, tmp_path / "out.svg")
    finally:
        _, other_err = other.communicate(b"", timeout=60)
    assert res.returncode != 0 and "no top-level layer labelled 'target keys'" in res.stderr
    assert other_err == b""


def test_script_says_when_its_python_is_gone(need, document, tmp_path):
    _system_inkex(need)
    inkscape.install(str(tmp_path / "extensions"), python=str(tmp_path / "gone" / "python"))
    res = _filter(tmp_path, document, tmp_path / "o.svg")
    assert res.returncode != 0 and "Traceback" not in res.stderr
    assert "svgretarget inkscape install" in res.stderr and len(res.stderr.strip().splitlines()) == 1


# -- Inkscape itself, headless ---------------------------------------------------------------------


@pytest.fixture
def headless(need, installed):
    need("inkscape", shutil.which("inkscape"))
    need("xvfb-run (xvfb)", shutil.which("xvfb-run"))
    return installed


def run_inkscape(profile, doc, out, timeout=120, wrap=()):
    """The effect's headless form (after the command ``wrap``); ``(completed process, seconds)``.
    A hang fails on the timeout (an effect writing to stderr opens a modal dialog there). Each run
    has its own application id: on one D-Bus session, ``inkscape -g`` otherwise hands its work to
    the Inkscape already running there."""
    t0 = time.perf_counter()
    args = [*wrap, "xvfb-run", "-a", "inkscape", "-g", f"--app-id-tag=svgretarget_{uuid.uuid4().hex}", "--batch-process",
            f"--actions={inkscape.EFFECT_ID}.noprefs;export-filename:{out};export-do", doc]
    proc = subprocess.Popen(args, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, stdin=subprocess.DEVNULL,
                            env={**os.environ, "INKSCAPE_PROFILE_DIR": str(profile)}, start_new_session=True)
    try:
        stdout, stderr = proc.communicate(timeout=timeout)
    except subprocess.TimeoutExpired:
        os.killpg(proc.pid, signal.SIGKILL)  # Inkscape and Xvfb too, not xvfb-run alone
        proc.communicate()
        raise
    return subprocess.CompletedProcess(args, proc.returncode, stdout, stderr), time.perf_counter() - t0


#: Takes Inkscape's own application id on the session bus, as a running Inkscape does, then runs
#: the command it is given (a private bus: ``dbus-run-session -- python3 -c OWNER command...``).
OWNER = """
import subprocess, sys
from gi.repository import Gio, GLib
bus = Gio.bus_get_sync(Gio.BusType.SESSION, None)
got = bus.call_sync("org.freedesktop.DBus", "/org/freedesktop/DBus", "org.freedesktop.DBus", "RequestName",
                    GLib.Variant("(su)", ("org.inkscape.Inkscape", 4)), None, Gio.DBusCallFlags.NONE, -1, None)
assert got.unpack() == (1,), got
sys.exit(subprocess.run(sys.argv[1:]).returncode)
"""


def test_inkscape_runs_the_effect_headless_and_a_second_run_replaces_the_layer(headless, document, tmp_path,
                                                                               expected):
    first, second = tmp_path / "once.svg", tmp_path / "twice.svg"
    res, seconds = run_inkscape(headless, document, first)
    assert res.returncode == 0, res.stderr
    assert "svgretarget" not in res.stderr, res.stderr
    check_frames(first, expected)
    res, _ = run_inkscape(headless, str(first), second)
    assert res.returncode == 0, res.stderr
    check_frames(second, expected)
    print(f"effect in Inkscape: {seconds:.2f} s")


def test_inkscape_headless_with_a_broken_document_says_why_and_does_not_hang(headless, broken, tmp_path):
    out = tmp_path / "out.svg"
    res, seconds = run_inkscape(headless, broken, out, timeout=60)
    assert "svgretarget: no top-level layer labelled 'target keys'" in res.stderr
    assert "Traceback" not in res.stderr
    assert retargeted(out)[0] == []  # the document is left as it was


def test_inkscape_headless_beside_another_inkscape_on_the_session_bus_does_its_own_work(headless, document,
                                                                                        tmp_path, need):
    # a desktop's Inkscape (or another test run's) holds org.inkscape.Inkscape: an inkscape -g
    # without an id of its own fails to register there ("Object does not exist"), writing nothing
    need("dbus-run-session (dbus-daemon)", shutil.which("dbus-run-session"))
    if subprocess.run([SYSTEM_PYTHON, "-c", "from gi.repository import Gio"], capture_output=True).returncode:
        need("the system python3's GObject bindings (python3-gi)", None)
    out = tmp_path / "out.svg"
    res, _ = run_inkscape(headless, document, out, wrap=("dbus-run-session", "--", SYSTEM_PYTHON, "-c", OWNER))
    assert res.returncode == 0, res.stderr
    found, _ = retargeted(out)
    assert len(found) == 1 and len(list(found[0])) == 24
