"""Signals that stop a run, recorded so that none is lost.

The command line turns SIGINT and SIGTERM into a ``KeyboardInterrupt``, which unwinds the run to where it
saves its last state (:func:`phasefield.cli.main`).  An exception raised by a signal handler is lost when
the signal arrives while Python runs a weakref callback or a ``__del__`` (Python prints "Exception ignored"
and goes on: h5py's objects run such callbacks at every snapshot write).  So the handler also records the
signal here, and every convergence check of a relaxation raises it again (:func:`raise_if_received`).
Outside the command line nothing is recorded and the check does nothing.
"""

from __future__ import annotations

_received: list[int] = []


def record(signum: int) -> None:
    """Note that signal ``signum`` asked the run to stop."""
    _received.append(int(signum))


def received() -> list[int]:
    """The signals recorded since the last :func:`clear`, in order."""
    return list(_received)


def clear() -> None:
    """Forget the recorded signals (a new command starts)."""
    _received.clear()


def raise_if_received() -> None:
    """Raise ``KeyboardInterrupt`` if a signal was recorded (its own exception may have been lost)."""
    if _received:
        raise KeyboardInterrupt
