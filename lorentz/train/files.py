"""Files a user names or keeps: atomic writes, and one clear error for an unusable path.

``atomic_write`` writes to a temporary file beside the target and renames it into place, so
a killed process never leaves half a file (checkpoints, sampled fields, reports, results), and
holds Ctrl-C and SIGTERM until the file is in place.
"""

from __future__ import annotations

import json
import math
import os
import signal
import tempfile
import threading
from contextlib import contextmanager
from pathlib import Path
from typing import Any, BinaryIO, Callable


class CheckpointError(Exception):
    """A checkpoint file that cannot be used; the message is one line for the user."""


HELD_SIGNALS = (signal.SIGINT, signal.SIGTERM)


@contextmanager
def signals_held():
    """Hold SIGINT and SIGTERM while the block runs, then deliver the first one that came to the
    handler in place before (main thread only; elsewhere Python runs no signal handlers).  A handler
    that raises (Ctrl-C's KeyboardInterrupt, the CLI's SIGTERM) would otherwise raise inside a writer
    such as torch.save, whose own clean-up then fails with an unrelated error and a traceback."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    pending: list[int] = []
    previous = {s: signal.signal(s, lambda signum, frame: pending.append(signum)) for s in HELD_SIGNALS}
    try:
        yield
    finally:
        for s, handler in previous.items():
            signal.signal(s, handler)
        if pending:
            signal.raise_signal(pending[0])


def atomic_write(path: str | os.PathLike, write: Callable[[BinaryIO], None]) -> Path:
    """Call ``write(binary file)`` on a temporary file beside ``path``, then rename it onto path;
    Ctrl-C and SIGTERM wait until the file is in place (``signals_held``)."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    with signals_held():
        fd, tmp = tempfile.mkstemp(prefix=path.name + ".", suffix=".tmp", dir=path.parent)
        try:
            umask = os.umask(0)
            os.umask(umask)
            os.fchmod(fd, 0o666 & ~umask)  # mkstemp makes 0600; these are ordinary files
            with os.fdopen(fd, "wb") as fh:
                write(fh)
            os.replace(tmp, path)
        finally:
            if os.path.exists(tmp):
                os.unlink(tmp)
    return path


def write_text_atomic(path: str | os.PathLike, text: str) -> Path:
    return atomic_write(path, lambda fh: fh.write(text.encode("utf-8")))


def to_jsonable(obj: Any) -> Any:
    """``obj`` as plain JSON values, recursively: NaN and ±inf become None (null); numpy and torch
    scalars and arrays become Python numbers and lists; tuples become lists; paths become strings.
    Anything else that JSON cannot hold is a TypeError."""
    if obj is None or isinstance(obj, (str, bool)):
        return obj
    if isinstance(obj, int):
        return int(obj)
    if isinstance(obj, float):
        return float(obj) if math.isfinite(obj) else None
    if isinstance(obj, dict):
        return {k if isinstance(k, str) else str(k): to_jsonable(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [to_jsonable(v) for v in obj]
    if isinstance(obj, os.PathLike):
        return os.fspath(obj)
    tolist = getattr(obj, "tolist", None)  # numpy / torch scalars and arrays, without importing either
    if callable(tolist):
        return to_jsonable(tolist())
    if hasattr(obj, "__float__"):  # e.g. decimal, fractions
        return to_jsonable(float(obj))
    raise TypeError(f"{type(obj).__name__} is not JSON serializable")


def strict_json(obj: Any, indent: int | None = 2) -> str:
    """Strict JSON text of ``obj`` (``to_jsonable``, then ``allow_nan=False``): no NaN or Infinity,
    which strict parsers reject; a non-finite number is written null."""
    return json.dumps(to_jsonable(obj), indent=indent, allow_nan=False)


def write_json(path: str | os.PathLike, obj: Any) -> Path:
    """Strict JSON (``strict_json``), indented, written atomically."""
    return write_text_atomic(path, strict_json(obj) + "\n")


def require_writable(path: str | os.PathLike, what: str, error: type[Exception] = ValueError) -> Path:
    """``path`` if a file can be written there (tried: a new file is created and removed again, so
    nothing is left); otherwise ``error`` with one line, before any work is done."""
    path = Path(path)
    if path.is_dir():
        raise error(f"{what} {path} is a directory")
    if path.exists():
        if not os.access(path, os.W_OK):
            raise error(f"{what} {path} is not writable")
        return path
    made = []
    try:
        parent = path.parent
        while not parent.exists():
            made.append(parent)
            parent = parent.parent
        for d in reversed(made):
            d.mkdir()
        with open(path, "xb"):
            pass
        path.unlink()
    except OSError as e:
        raise error(f"{what} {path} cannot be written ({e.strerror or type(e).__name__})") from None
    finally:
        for d in made:
            try:
                d.rmdir()
            except OSError:
                pass
    return path


def require_file(path: str | os.PathLike, what: str, error: type[Exception] = FileNotFoundError) -> Path:
    """``path`` as a Path if it is an existing file; otherwise ``error`` with one line."""
    path = Path(path)
    if not path.exists():
        raise error(f"no such {what}: {path}")
    if path.is_dir():
        raise error(f"{path} is a directory, not a {what}")
    return path


def read_json(path: str | os.PathLike, what: str, error: type[Exception] = ValueError) -> Any:
    """The parsed JSON of an existing file; ``error`` with one line for a missing or bad file."""
    path = require_file(path, what, error)
    try:
        text = path.read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as e:
        raise error(f"{path}: cannot read ({type(e).__name__})") from None
    try:
        return json.loads(text)
    except json.JSONDecodeError as e:
        raise error(f"{path}: not valid JSON ({e.msg} at line {e.lineno}, column {e.colno})") from None
    except RecursionError:
        raise error(f"{path}: JSON nested too deeply") from None


class RunLocked(ValueError):
    """Another process holds the run directory; the message is one line for the user."""


class RunLock:
    """One writer per run directory: an advisory lock (``fcntl.flock``) on ``DIR/.lock``, held
    while a run writes DIR and released on any exit (the kernel drops it with the process, kill -9
    included).  The file names its holder (pid, host, start time).  On entry, temporary files that
    an interrupted atomic write left behind (``NAME.*.tmp``) are swept: nobody else writes here."""

    def __init__(self, directory: str | os.PathLike):
        self.dir = Path(directory)
        self.path = self.dir / ".lock"
        self.fd: int | None = None

    def __enter__(self) -> "RunLock":
        import fcntl
        import socket
        import time

        self.made_dir = not self.dir.exists()
        self.dir.mkdir(parents=True, exist_ok=True)
        self.made_file = not self.path.exists()
        fd = os.open(self.path, os.O_RDWR | os.O_CREAT, 0o666)
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            holder = os.read(fd, 200).decode("utf-8", "replace").strip() or "another process"
            os.close(fd)
            raise RunLocked(f"{self.dir} is being written by another run ({holder}); wait for it or use another --out") from None
        os.ftruncate(fd, 0)
        os.write(fd, f"pid {os.getpid()} on {socket.gethostname()} since {time.strftime('%Y-%m-%d %H:%M:%S')}\n".encode())
        self.fd = fd
        for tmp in self.dir.glob("*.*.tmp"):
            if tmp.is_file():
                tmp.unlink(missing_ok=True)
        return self

    def __exit__(self, kind, value, tb) -> None:
        import fcntl

        if self.fd is None:
            return
        if kind is not None and self.made_file:  # a refused or failed start leaves nothing behind
            self.path.unlink(missing_ok=True)
            if self.made_dir and not any(self.dir.iterdir()):
                self.dir.rmdir()
        fcntl.flock(self.fd, fcntl.LOCK_UN)
        os.close(self.fd)
        self.fd = None
