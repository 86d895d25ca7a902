"""atomic_write: the file appears whole or not at all, and Ctrl-C / SIGTERM that arrive while it is
written wait until it is in place, then reach the handler that was there before (a SIGTERM inside
torch.save used to break its zip writer: a traceback instead of the CLI's one line)."""

from __future__ import annotations

import os
import signal

import pytest
import torch

from lorentz.train.files import atomic_write, signals_held


class Stop(Exception):
    pass


def _raise(signum, frame):
    raise Stop(signum)


@pytest.mark.parametrize("signum", [signal.SIGINT, signal.SIGTERM])
def test_a_signal_during_the_write_waits_for_the_file(tmp_path, signum):
    previous = signal.signal(signum, _raise)
    try:
        wrote = []

        def write(fh):
            fh.write(b"first half ")
            os.kill(os.getpid(), signum)  # delivered at once without the hold: Stop inside the writer
            wrote.append(True)
            torch.save({"x": torch.arange(1000)}, fh)

        with pytest.raises(Stop) as e:
            atomic_write(tmp_path / "f.pt", write)
        assert e.value.args == (signum,) and wrote == [True]
        data = (tmp_path / "f.pt").read_bytes()
        assert data.startswith(b"first half ")
        assert not [p for p in tmp_path.iterdir() if p.name.endswith(".tmp")]
        assert signal.getsignal(signum) is _raise  # the handler is back
    finally:
        signal.signal(signum, previous)


def test_nothing_held_nothing_delivered_and_errors_pass_through(tmp_path):
    previous = signal.signal(signal.SIGTERM, _raise)
    try:
        with signals_held():
            pass  # no signal: nothing raised
        with pytest.raises(ValueError):
            atomic_write(tmp_path / "g", lambda fh: (_ for _ in ()).throw(ValueError("bad")))
        assert not (tmp_path / "g").exists() and not list(tmp_path.iterdir())
        assert signal.getsignal(signal.SIGTERM) is _raise
    finally:
        signal.signal(signal.SIGTERM, previous)
