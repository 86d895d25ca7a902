"""Warnings of the library: a problem the user should hear about that does not stop the work
(a viewer that would not start, a stream not fully flushed, a start that collides).

They go through the standard ``warnings`` machinery with their own category, so a library caller
silences them as any other (``warnings.simplefilter("ignore", LorentzWarning)``) or turns them into
errors; the commands (``lorentz.cli.guarded``) show every warning as one line ``warning: …`` on
standard error, without the source line that Python's default format echoes.
"""

from __future__ import annotations

import warnings


class LorentzWarning(UserWarning):
    """A warning of the lorentz library (and of the robotics regimes and analysis built on it)."""


def warn(message: str, stacklevel: int = 2) -> None:
    """Warn with ``LorentzWarning``, attributed to the caller of the function that calls this."""
    warnings.warn(message, LorentzWarning, stacklevel=stacklevel + 1)


def one_line(message, category, filename, lineno, file=None, line=None) -> None:
    """A ``warnings.showwarning`` for the commands: ``warning: message`` on one line (our own
    category), or ``warning: message (Category)`` for anything else."""
    import sys

    text = str(message).strip().splitlines()[0] if str(message).strip() else category.__name__
    if not issubclass(category, LorentzWarning):
        text += f" ({category.__name__})"
    stream = sys.stderr if file is None else file
    try:
        stream.write(f"warning: {text}\n")
        stream.flush()
    except (OSError, ValueError):  # a closed or broken stream: nothing to show it on
        pass
