import os
import sys

import pytest

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


@pytest.fixture(scope="session")
def root():
    return ROOT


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
