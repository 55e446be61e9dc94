"""The built-in stages, registered through the ``svgretarget.stages`` entry points like a plugin's."""
