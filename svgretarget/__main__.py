"""``python -m svgretarget``: the same as the ``svgretarget`` command."""

from .cli import entry

entry()
