"""``python -m svgretarget``: the same as the ``svgretarget`` command."""

import sys


def main() -> None:
    """The command, with a Ctrl-C during its first imports said in one line too (after them,
    :class:`svgretarget.commandline.Group` says it)."""
    try:
        from .cli import entry
    except KeyboardInterrupt:
        sys.stderr.write("interrupted: nothing was written\n")
        raise SystemExit(130) from None
    entry()


if __name__ == "__main__":
    main()
