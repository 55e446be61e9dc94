"""svgretarget: capture the motion of a cartoon character drawn as SVG and replay it on another.

The numeric core lives in :mod:`svgretarget.core`; SVG reading and writing in
:mod:`svgretarget.io`; the job schema in :mod:`svgretarget.config`; the stage protocol and runner in
:mod:`svgretarget.pipeline`.
"""

__version__ = "0.1.0"
