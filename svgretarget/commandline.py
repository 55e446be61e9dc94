"""What the ``svgretarget`` command needs of typer beyond its defaults: usage lines without
typer's braces, Ctrl-C reported in one line, and (typer 0.29 and later) its values coerced
without importing pydantic.

Typer 0.29 coerces every parameter but a flag through a pydantic ``TypeAdapter``, and importing
pydantic costs about 70 ms, on every command (docs/benchmarks.md). The commands' parameters are
plain strings, numbers and lists of strings, which need none of it: :func:`give_plain` gives
each such parameter a small coercer of its own. Typer versions without that machinery (0.28 and
before), or a parameter of another kind, keep typer's own.
"""

from __future__ import annotations

import re
import sys
import typing

import typer
from typer.core import TyperCommand, TyperGroup

#: What a Ctrl-C leaves, per command (a write that was under way says for itself: see
#: :func:`interrupted_line`).
_KEPT = {"batch": "the jobs done before keep their outputs; --resume skips them next time"}
_NOTHING = "nothing was written (files are written whole, through temporary files, or not at all)"


def interrupted_line(exc: BaseException, command: str | None) -> str:
    """The line a Ctrl-C prints: that the run stopped, and what it kept and removed.

    ``exc.written`` (set by the write stage when it is interrupted) lists the files written
    before the stop."""
    written = getattr(exc, "written", None)
    if written is None:
        return f"interrupted: {_KEPT.get(command, _NOTHING)}"
    if not written:
        return f"interrupted while writing: {_NOTHING}; earlier outputs are unchanged"
    names = ", ".join(written[:3]) + (", ..." if len(written) > 3 else "")
    return (f"interrupted while writing: kept the {len(written)} files written ({names}), in the folders' "
            "manifests; the others were not written (earlier ones there are unchanged); temporary files removed")


class _PlainParams:
    """Each parameter given its :class:`Plain` coercer when the command parses (``--help``'s
    option too, which is made then)."""

    def get_params(self, ctx):
        params = super().get_params(ctx)
        for param in params:
            give_plain(param)
        return params


class Command(_PlainParams, TyperCommand):
    """A command whose usage line names its arguments plainly (``JOB.yaml``, not ``{JOB.yaml}``)."""

    def collect_usage_pieces(self, ctx) -> list[str]:
        # typer marks required arguments with braces, which read as a YAML mapping or a set
        return [re.sub(r"^\{(.*)\}(\.\.\.)?$", r"\1\2", p) for p in super().collect_usage_pieces(ctx)]


class Group(_PlainParams, TyperGroup):
    """The top-level command: plain coercion (see the module) and a one-line message for Ctrl-C."""

    def invoke(self, ctx):
        try:
            return super().invoke(ctx)
        except KeyboardInterrupt as exc:
            if ctx.find_root().params.get("debug"):
                import traceback

                traceback.print_exc()
            typer.echo(interrupted_line(exc, ctx.invoked_subcommand), err=True)
            raise typer.Exit(130) from None  # 128 + SIGINT, as a shell reports it


_BOOLS = {"1": True, "true": True, "t": True, "yes": True, "y": True, "on": True,
          "0": False, "false": False, "f": False, "no": False, "n": False, "off": False}


class Plain:
    """Coerce a command-line value to ``str``, ``int``, ``float``, ``bool`` or a list of ``str``, with
    ``min`` and ``max`` checked, and click's messages; what typer 0.29's parameters call
    (``coerce(value, param=, ctx=)``)."""

    def __init__(self, kind: type, many: bool, low=None, high=None):
        self.kind, self.many, self.low, self.high = kind, many, low, high

    def coerce(self, value, param=None, ctx=None):
        if value is None:
            return () if self.many else None
        if self.many:
            if isinstance(value, str):
                raise typer.BadParameter("Value must be an iterable.", ctx=ctx, param=param)
            return [self.one(v, param, ctx) for v in value]
        return self.one(value, param, ctx)

    def one(self, value, param, ctx):
        kind = self.kind
        if isinstance(value, bytes):
            value = value.decode(sys.getfilesystemencoding(), "replace")
        if kind is str:
            return value if isinstance(value, str) else str(value)
        if kind is bool:  # a flag (--help's value too is coerced)
            word = str(value).strip().lower()
            if isinstance(value, bool) or word in _BOOLS:
                return value if isinstance(value, bool) else _BOOLS[word]
            raise typer.BadParameter(f"{value!r} is not a valid boolean.", ctx=ctx, param=param)
        if isinstance(value, bool) or not isinstance(value, (str, int, float)):
            raise typer.BadParameter(f"{value!r} is not a valid {kind.__name__}.", ctx=ctx, param=param)
        try:
            out = kind(value.strip() if isinstance(value, str) else value)
        except (TypeError, ValueError):
            name = "integer" if kind is int else "float"
            raise typer.BadParameter(f"{value!r} is not a valid {name}.", ctx=ctx, param=param) from None
        if (self.low is not None and out < self.low) or (self.high is not None and out > self.high):
            bounds = " and ".join(b for b in (f"x>={self.low}" if self.low is not None else "",
                                              f"x<={self.high}" if self.high is not None else "") if b)
            raise typer.BadParameter(f"{out} is not in the range {bounds}.", ctx=ctx, param=param)
        return out


def plain_for(param) -> Plain | None:
    """A :class:`Plain` for a typer 0.29 parameter of a plain type, else None (typer's own)."""
    desc = getattr(param, "type_descriptor", None)
    info = getattr(desc, "parameter_info", None)
    if info is None or getattr(info, "parser", None) is not None or getattr(info, "clamp", False):
        return None
    tp = desc.annotation
    many = typing.get_origin(tp) is list
    if many:
        args = typing.get_args(tp)
        tp = args[0] if len(args) == 1 else None
    if tp not in (str, int, float, bool) or (many and tp is not str):
        return None
    return Plain(tp, many, getattr(info, "min", None), getattr(info, "max", None))


def give_plain(param) -> None:
    """Give a plain parameter a :class:`Plain` coercer where typer would build a pydantic one
    (typer 0.29 and later; else nothing changes)."""
    if getattr(param, "_runtime_param", "absent") is None:  # typer 0.29: built on first use
        plain = plain_for(param)
        if plain is not None:
            param._runtime_param = plain
