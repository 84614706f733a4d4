"""Exceptions raised by phasefield.

Every error caused by the user's input is a :class:`PhasefieldError`, itself a
``ValueError``, so that callers may catch one type.  The command line turns
these into one line on stderr and exit code 2.
"""


class PhasefieldError(ValueError):
    """Base class of all input errors raised by phasefield."""


class ConfigError(PhasefieldError):
    """A scene configuration is invalid.

    ``field`` names the offending key as a dotted path (``spheres[1].radius``),
    ``reason`` says what is wrong with it.
    """

    def __init__(self, field: str, reason: str):
        self.field = field
        self.reason = reason
        super().__init__(f"{field}: {reason}" if field else reason)


class SnapshotError(PhasefieldError):
    """An HDF5 snapshot cannot be read (missing, truncated, foreign or of an unknown format)."""


class OutputExistsError(PhasefieldError):
    """The output directory already holds results and overwriting was not asked for."""


class Interrupted(KeyboardInterrupt):
    """A run was stopped by SIGINT or SIGTERM.

    ``snapshot`` is the file holding the last complete state (None when no
    snapshot was asked for), ``iteration`` the iteration of that state; the
    run resumes from it with ``phasefield run --restart``.
    """

    def __init__(self, snapshot=None, iteration=None):
        self.snapshot = snapshot
        self.iteration = iteration
        where = f"; the last complete state (iteration {iteration}) is in {snapshot}" if snapshot else ""
        super().__init__(f"interrupted{where}")
