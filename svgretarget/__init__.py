"""svgretarget: capture the motion of a cartoon character drawn as SVG and replay it on another.

The numeric core lives in :mod:`svgretarget.core`; SVG reading and writing in
:mod:`svgretarget.io`; the job schema in :mod:`svgretarget.config`; the stage protocol and runner in
:mod:`svgretarget.pipeline`.
"""

__version__ = "0.1.0"


def _stages_beside() -> None:
    """Installed, the built-in stages are this package's ``stages`` folder. In a source tree
    (Python run from the repository root, where this folder shadows any installed copy) they sit
    beside it in the top-level ``stages/``: register that folder as ``svgretarget.stages``, as an
    editable install's finder would, so that the package works from its own root."""
    import importlib.util
    import os
    import sys

    here = os.path.dirname(os.path.abspath(__file__))
    beside = os.path.join(os.path.dirname(here), "stages")
    if os.path.isdir(os.path.join(here, "stages")) or not os.path.isfile(os.path.join(beside, "__init__.py")):
        return
    name = __name__ + ".stages"
    spec = importlib.util.spec_from_file_location(name, os.path.join(beside, "__init__.py"),
                                                  submodule_search_locations=[beside])
    module = importlib.util.module_from_spec(spec)
    sys.modules[name] = module
    spec.loader.exec_module(module)
    globals()["stages"] = module  # as the import system binds a loaded submodule


_stages_beside()
