"""The package as Python finds it when it runs from the repository root (as the README's commands
do): no source folder there may shadow the installed package, which holds the built-in stages."""

import os
import subprocess
import sys


def test_python_run_from_the_repository_root_finds_the_stages(root):
    code = ("import svgretarget, svgretarget.stages.write, svgretarget.stages.capture; "
            "from svgretarget.pipeline import StageRegistry; StageRegistry.installed().get('write'); "
            "print(svgretarget.__file__)")
    env = {k: v for k, v in os.environ.items() if k != "PYTHONPATH"}
    res = subprocess.run([sys.executable, "-c", code], cwd=root, capture_output=True, text=True, env=env)
    assert res.returncode == 0, res.stderr
    # the package is the installed one (or, installed editable, the src/ folder), never a folder at
    # the root
    assert os.path.dirname(res.stdout.strip()) != os.path.join(root, "svgretarget")
    assert not os.path.exists(os.path.join(root, "svgretarget", "__init__.py"))


def test_pytest_runs_the_docstring_examples(root):
    # the package's doctests are part of the suite (pytest's --doctest-modules, from pyproject)
    res = subprocess.run([sys.executable, "-m", "pytest", "--collect-only", "-p", "no:cacheprovider",
                          os.path.join("src", "svgretarget", "core", "contour.py")],
                         cwd=root, capture_output=True, text=True)
    assert "contour.py::svgretarget.core.contour.resample" in res.stdout, res.stdout + res.stderr
