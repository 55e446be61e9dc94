import os
import shutil
import sys

import pytest
from hypothesis import settings

# CI runs the property tests on a fixed sequence of examples, so that a run is reproducible; on a
# developer's machine they explore anew each time.
settings.register_profile("ci", derandomize=True, database=None, print_blob=True)
if os.environ.get("CI"):
    settings.load_profile("ci")

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


@pytest.fixture(scope="session")
def root():
    return ROOT


@pytest.fixture
def hop(tmp_path, root):
    """A private copy of the hop example (without outputs) that a test may change."""
    dst = tmp_path / "hop"
    shutil.copytree(os.path.join(root, "examples", "hop"), dst, ignore=shutil.ignore_patterns("out"))
    return dst


@pytest.fixture(scope="session")
def hop_module():
    """The hop example's generator, imported from its file (it is not part of the package)."""
    import importlib.util

    path = os.path.join(ROOT, "examples", "hop", "make_example.py")
    spec = importlib.util.spec_from_file_location("hop_example", path)
    mod = importlib.util.module_from_spec(spec)
    sys.modules["hop_example"] = mod
    spec.loader.exec_module(mod)
    return mod


CHROMIUM = "/usr/bin/chromium"


def _need(program, path):
    """Skip when a system program is missing, but fail in CI, where .ci/run installs it."""
    if path and os.path.exists(path):
        return
    if os.environ.get("CI"):
        pytest.fail(f"{program} is not installed (.ci/run installs it)")
    pytest.skip(f"{program} is not installed")


def _pixels(png: bytes):
    import io

    import numpy as np
    from PIL import Image

    return np.asarray(Image.open(io.BytesIO(png)).convert("L"), dtype=float)


@pytest.fixture(scope="session")
def need():
    return _need


@pytest.fixture(scope="session")
def pixels():
    return _pixels


@pytest.fixture(scope="session")
def browser():
    """Debian's headless Chromium driven by playwright (never playwright's own browser download)."""
    import shutil

    path = shutil.which("chromium") or CHROMIUM
    _need("chromium", path)
    from playwright.sync_api import sync_playwright

    with sync_playwright() as p:
        b = p.chromium.launch(executable_path=path, args=[
            "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
            "--disable-background-networking", "--disable-component-update", "--disable-sync"])
        yield b
        b.close()
