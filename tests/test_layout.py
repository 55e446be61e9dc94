"""The package as Python finds it when it runs from the repository root (as the README's commands
do): the source folder there shadows any installed copy, and must still hold the built-in stages."""

import os
import subprocess
import sys


def test_python_run_from_the_repository_root_finds_the_stages(root):
    code = ("import svgretarget, svgretarget.stages, svgretarget.stages.write, svgretarget.stages.capture; "
            "from svgretarget.pipeline import StageRegistry; StageRegistry.installed().get('write'); "
            "print(svgretarget.__file__); print(svgretarget.stages.capture.__file__)")
    env = {k: v for k, v in os.environ.items() if k != "PYTHONPATH"}
    res = subprocess.run([sys.executable, "-c", code], cwd=root, capture_output=True, text=True, env=env)
    assert res.returncode == 0, res.stderr
    package, capture = res.stdout.split()
    # from the root the source folder is the package, and its stages are the top-level stages/
    assert os.path.dirname(package) == os.path.join(root, "svgretarget")
    assert os.path.dirname(capture) == os.path.join(root, "stages")


def test_source_tree_alone_runs_without_any_install(root, tmp_path):
    # a copy of the package and its stages, nothing installed from it: the stages are found beside
    import shutil

    for d in ("svgretarget", "stages"):
        shutil.copytree(os.path.join(root, d), tmp_path / d, ignore=shutil.ignore_patterns("__pycache__"))
    code = "import svgretarget.stages.capture as c, svgretarget.core.track; print(c.__file__)"
    env = {k: v for k, v in os.environ.items() if k != "PYTHONPATH"}
    res = subprocess.run([sys.executable, "-c", code], cwd=tmp_path, capture_output=True, text=True, env=env)
    assert res.returncode == 0, res.stderr
    assert os.path.dirname(res.stdout.strip()) == str(tmp_path / "stages")


def test_pytest_runs_the_docstring_examples(root):
    # the package's doctests are part of the suite (pytest's --doctest-modules, from pyproject)
    res = subprocess.run([sys.executable, "-m", "pytest", "--collect-only", "-p", "no:cacheprovider",
                          os.path.join("svgretarget", "core", "contour.py")],
                         cwd=root, capture_output=True, text=True)
    assert "contour.py::svgretarget.core.contour.resample" in res.stdout, res.stdout + res.stderr
