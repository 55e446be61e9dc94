"""The project's error types: one base, and one kind per place an error can come from."""


class SvgRetargetError(Exception):
    """Base of every error svgretarget raises on purpose; the CLI prints it as one line."""


class ConfigError(SvgRetargetError):
    """A job file or stage option is wrong. ``problems`` lists each ``path: message``."""

    def __init__(self, problems: list[str] | str, source: str | None = None):
        if isinstance(problems, str):
            problems = [problems]
        self.problems = list(problems)
        self.source = source
        where = f"{source}: " if source else ""
        super().__init__(where + "; ".join(self.problems))


class InputError(SvgRetargetError):
    """An input file (SVG, folder, glob) cannot be used; the message names the file and layer."""


class JobInputError(ConfigError, InputError):
    """A job's inputs (or output places) that cannot be used, found before it runs: ``problems``
    lists each ``KEY: PATH: message``."""


class StageError(SvgRetargetError):
    """A stage could not be loaded, is not a valid stage, or failed while running."""


class NoUsableFrames(InputError):
    """No frame of the source (or of one batch of it) could be used; ``skipped`` says why."""

    def __init__(self, message: str, skipped: tuple = ()):
        super().__init__(message)
        self.skipped = tuple(skipped)
