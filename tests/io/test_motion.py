import json

import numpy as np
import pytest

from svgretarget.core.weights import Fit
from svgretarget.errors import InputError
from svgretarget.io import motion
from svgretarget.io.svgread import Page


def _motion(per_key=False):
    rng = np.random.default_rng(0)
    f, b, k = 5, 3, 4
    w = rng.dirichlet(np.ones(k), (f, b))
    s = rng.normal(size=(f, 1)) + 1j * rng.normal(size=(f, 1))
    s = np.repeat(s, k, 1) if not per_key else rng.normal(size=(f, k)) + 1j * rng.normal(size=(f, k))
    t = np.repeat(rng.normal(size=(f, 1)) * 100 + 1j, k, 1)
    fit = Fit(w, (1, 2, 128), s, t, np.zeros((f, k)), rng.random(f))
    return motion.Motion(fit, ("a", "b", "c", "d"), tuple(f"fr {i}" for i in range(f)), (1, 2, 4, 5, 6),
                         Page("10", "20", "0 0 10 20"), "sha256:x", 256)


@pytest.mark.parametrize("per_key", [False, True])
def test_round_trip_is_exact(tmp_path, per_key):
    m = _motion(per_key)
    path = tmp_path / "m.json"
    motion.save(str(path), m)
    back = motion.load(str(path))
    assert np.array_equal(back.fit.weights, m.fit.weights)
    assert np.array_equal(back.fit.scale, m.fit.scale)
    assert np.array_equal(back.fit.translation, m.fit.translation)
    assert back.fit.band_edges == m.fit.band_edges
    assert back.frame_numbers == m.frame_numbers and back.frame_labels == m.frame_labels
    assert back.page == m.page and back.keys == m.keys and back.samples == 256
    assert motion.to_json(back) == path.read_text()


@pytest.mark.parametrize("frames", [0, 1, 5])
def test_streamed_text_is_the_documents_json(frames):
    # written a frame at a time, the file is still exactly json.dumps(document, indent=1)
    m = _motion()
    fit = m.fit.take(slice(0, frames))
    m = motion.Motion(fit, m.keys, m.frame_labels[:frames], m.frame_numbers[:frames], m.page, m.digest, 256)
    pieces = list(motion.json_pieces(m))
    text = "".join(pieces)
    assert text == json.dumps(json.loads(text), indent=1) + "\n"
    assert len(json.loads(text)["frames"]) == frames and len(pieces) == (1 if frames == 0 else frames + 2)


@pytest.mark.parametrize("edit, message", [
    (lambda d: d.update(format="other"), "not an svgretarget motion file"),
    (lambda d: d.update(version=99), "version 99"),
    (lambda d: d["frames"][0].update(weights=[[1, 0]]), "malformed motion file"),
    (lambda d: d["frames"][1].update(scale=[1]), r"frames\[1\]\.scale"),
    (lambda d: d.pop("keys"), "malformed motion file"),
])
def test_bad_motion_files(tmp_path, edit, message):
    path = tmp_path / "m.json"
    doc = json.loads(motion.to_json(_motion()))
    edit(doc)
    path.write_text(json.dumps(doc))
    with pytest.raises(InputError, match=message) as info:
        motion.load(str(path))
    assert str(path) in str(info.value)
    path.write_text("{not json")
    with pytest.raises(InputError, match="bad JSON"):
        motion.load(str(path))
