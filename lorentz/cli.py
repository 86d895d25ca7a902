"""Shared command-line plumbing: one-line errors, --set parsing, the training command.

Used by ``python -m lorentz`` and ``python -m robotics``.  A user error prints one line
``error: …`` on standard error and exits with status 2; nothing is lost on the way, since a
run's checkpoint is written atomically every ``checkpoint_every`` epochs.
"""

from __future__ import annotations

import argparse
import math
import os
import signal
import sys
import threading
from pathlib import Path
from typing import Any, Callable

from lorentz.train.budget import require, set_budget, training_bytes
from lorentz.train.config import ConfigError, apply_overrides, describe, keys, to_dict
from lorentz.train.files import CheckpointError, RunLock, read_json, require_file, strict_json, write_json
from lorentz.train.options import device_name, positive_int
from lorentz.train.regime import get_regime, load_object

# torch, the training loop and the progress bar load where a run starts, not for --help

USER_ERRORS = (CheckpointError, ConfigError, OSError, ValueError, KeyError, FloatingPointError, MemoryError)


def fail(message: str, code: int = 2) -> None:
    print(f"error: {message}", file=sys.stderr)
    raise SystemExit(code)


def user_error_text(e: BaseException) -> str:
    if isinstance(e, KeyError):
        return str(e.args[0]) if e.args else "unknown key"
    if isinstance(e, OSError) and not isinstance(e, FileNotFoundError) and e.strerror:
        return f"{e.filename}: {e.strerror}" if e.filename else e.strerror
    if isinstance(e, MemoryError):
        return "not enough memory for this request" + (f" ({e})" if str(e) else "")
    return str(e).strip().splitlines()[0] if str(e).strip() else type(e).__name__


class Parser(argparse.ArgumentParser):
    """argparse under the house rule: a usage error is one line ``error: …`` and exit 2 (no usage
    block); sub-commands made by ``add_subparsers`` are Parsers too.  A top-level parser (one made
    with ``version=True``) answers ``--version``."""

    def __init__(self, *args, version: bool = False, **kwargs):
        super().__init__(*args, **kwargs)
        if version:
            from lorentz import __version__

            self.add_argument("--version", action="version", version=f"%(prog)s {__version__}")

    def error(self, message: str) -> None:  # type: ignore[override]
        fail(f"{self.prog}: {message}")


class _Terminated(KeyboardInterrupt):
    """SIGTERM, handled as Ctrl-C is."""


def _on_sigterm(signum, frame) -> None:
    raise _Terminated()


def guarded(main: Callable[[list[str] | None], int]) -> Callable[[list[str] | None], int]:
    """Wrap a CLI main: user errors (bad values, files, memory) become one line and exit 2; Ctrl-C
    exits 130 and SIGTERM 143, each with one line (the last checkpoint is complete: it is written
    atomically); a warning shows as one line ``warning: …`` (``lorentz.train.warn.one_line``)."""

    def run(argv=None) -> int:
        import warnings

        from lorentz.train.warn import one_line

        previous = None
        if threading.current_thread() is threading.main_thread():
            previous = signal.signal(signal.SIGTERM, _on_sigterm)
        shown, warnings.showwarning = warnings.showwarning, one_line  # a warning is one line `warning: …`
        try:
            return main(argv)
        except USER_ERRORS as e:
            fail(user_error_text(e))
        except KeyboardInterrupt as e:
            what = "terminated" if isinstance(e, _Terminated) else "interrupted"
            print(f"{what}; every file written so far is complete (a training run continues with --resume)",
                  file=sys.stderr)
            raise SystemExit(143 if isinstance(e, _Terminated) else 130)
        finally:
            warnings.showwarning = shown
            if previous is not None:
                signal.signal(signal.SIGTERM, previous)
        return 0

    return run


def add_config_arguments(p) -> None:
    """--config FILE and --set KEY=VALUE (which overrides the file)."""
    p.add_argument("--config", default=None, metavar="FILE", help="set many configuration keys from a TOML or JSON "
                   "file (tables or dotted keys, the names --set takes; OUT/config.json of a run works too)")
    p.add_argument("--set", dest="sets", action="append", default=[], metavar="KEY=VALUE",
                   help="override a configuration value (and --config), e.g. --set epochs=30 --set w=0.02")


def add_train_arguments(p) -> None:
    p.add_argument("--out", required=True, help="run directory (ckpt.pt, config.json, train.rrd, report.html)")
    add_config_arguments(p)
    p.add_argument("--resume", action="store_true", help="continue from OUT/ckpt.pt")
    p.add_argument("--force", action="store_true", help="start over even if OUT/ckpt.pt exists")
    p.add_argument("--device", type=device_name, default=None, help="cpu | cuda | cuda:K (default: cuda if available)")
    p.add_argument("--threads", type=positive_int, default=1, help="torch CPU threads (default 1)")
    p.add_argument("--quiet", action="store_true", help="no progress bar")
    p.add_argument("--no-rerun", action="store_true", help="do not write OUT/train.rrd")
    p.add_argument("--rerun-spawn", action="store_true", help="also stream to a newly spawned Rerun viewer")
    p.add_argument("--rerun-connect", default=None, metavar="URL", help="also stream to a running Rerun viewer")
    p.add_argument("--no-report", action="store_true", help="do not write OUT/report.html")
    p.add_argument("--max-memory", default=None, metavar="SIZE", help="refuse a run estimated above SIZE "
                   "(e.g. 8G; default half the available memory)")


def train_options(args) -> dict:
    """Observer and hook options from the arguments of ``add_train_arguments``."""
    if args.max_memory is not None:
        set_budget(args.max_memory)
    return {"rerun": not args.no_rerun, "rerun_spawn": args.rerun_spawn,
            "rerun_connect": args.rerun_connect, "report": not args.no_report}


def config_file_sets(path: str | os.PathLike | None, regime_name: str) -> list[tuple[str, Any, str]]:
    """(key, value, file name) for every leaf of a --config file (TOML, or JSON by its .json suffix): nested
    tables become dotted keys; a ``regime`` entry must name ``regime_name`` and is dropped.
    Nothing is checked against the configuration here (``apply_overrides`` does it)."""
    if path is None:
        return []
    path = require_file(path, "configuration file", ConfigError)
    if path.suffix.lower() == ".json":
        data = read_json(path, "configuration file", ConfigError)
    else:
        import tomllib

        try:
            data = tomllib.loads(path.read_text(encoding="utf-8"))
        except UnicodeDecodeError:
            raise ConfigError(f"{path}: cannot read (not UTF-8 text)") from None
        except tomllib.TOMLDecodeError as e:
            raise ConfigError(f"{path}: not valid TOML ({str(e).splitlines()[0]})") from None
    if not isinstance(data, dict):
        raise ConfigError(f"{path}: a configuration file holds a table of keys, not a {type(data).__name__}")
    items: list[tuple[str, Any]] = []

    def walk(table: dict, prefix: str) -> None:
        for k, v in table.items():
            key = f"{prefix}{k}"
            if isinstance(v, dict):
                if not v:
                    raise ConfigError(f"{path}: {key} is an empty table")
                walk(v, key + ".")
            else:
                items.append((key, v))

    walk(data, "")
    regimes = [v for k, v in items if k == "regime"]
    if regimes and regimes[0] != regime_name:
        raise ConfigError(f"{path} is a configuration of {regimes[0]!r}, not {regime_name!r}")
    return [(k, v, str(path)) for k, v in items if k != "regime"]


def config_rows(regime_name: str) -> list:
    """The regime's keys with type, default, choices and meaning (``lorentz.train.config.keys``)."""
    return keys(get_regime(regime_name).default())


def config_text(regime_name: str, as_json: bool = False) -> str:
    """What ``config REGIME`` prints: aligned columns, or (as_json) one strict JSON object
    {key: {type, default, choices, help}}."""
    rows = config_rows(regime_name)
    if as_json:
        return strict_json({k.key: {"type": k.type, "default": k.default, "choices": k.choices, "help": k.help}
                            for k in rows})

    def show(v: Any) -> str:
        if isinstance(v, tuple):
            return ",".join(map(str, v)) if v else "()"
        return '""' if v == "" else str(v)

    table = [("key", "type", "default", "choices", "meaning")]
    table += [(k.key, k.type, show(k.default), "|".join(map(str, k.choices)) if k.choices else "-", k.help)
              for k in rows]
    widths = [min(max(len(r[i]) for r in table), cap) for i, cap in enumerate((28, 19, 14, 24))]
    return "\n".join("  ".join(c.ljust(w) for c, w in zip(r[:4], widths)) + "  " + r[4] for r in table)


def run_sets(regime_name: str, out: str | os.PathLike, scene: str | None = None) -> list[str]:
    """The ``--set`` values a regime derives from the run directory and ``--scene``."""
    regime = get_regime(regime_name)
    sets = [s.format(out=Path(out)) for s in regime.run_sets]
    if scene is not None:
        if regime.scene_option is None:
            raise ValueError(f"--scene is not defined for regime {regime_name}")
        sets.insert(0, f"scene={load_object(regime.scene_option)(scene)}")
    return sets


def prepare_config(regime_name: str, sets: list[str], device: str | None, base: Any = None) -> Any:
    regime = get_regime(regime_name)
    cfg = regime.default() if base is None else base
    cfg = apply_overrides(cfg, sets)
    if device is not None:
        cfg = apply_overrides(cfg, [f"train.device={device}"])
    return cfg


def run_training(regime_name: str, out: str | os.PathLike, sets: list[str] = (), resume: bool = False,
                 force: bool = False, device: str | None = None, quiet: bool = False,
                 options: dict | None = None, base_config: Any = None) -> tuple[Any, Path]:
    """Train (or resume) a run in ``out``; returns (final TrainState, checkpoint path).

    ``sets`` are ``key=value`` strings (--set) or (key, value) pairs (a --config file's entries),
    applied in order.  The resolved configuration is written to OUT/config.json when training
    starts.  The regime's recorders observe the run where options["rerun"] is true, and its report is
    written after it where options["report"] is true (the command line's ``train_options``)."""
    options = dict(options or {})
    out = Path(out)
    if out.exists() and not out.is_dir():
        raise ValueError(f"--out {out} is a file, not a directory")
    with RunLock(out):
        return _train_locked(regime_name, out, list(sets), resume, force, device, quiet, options, base_config)


# keys --resume may change: they neither shape the weights nor change what the run means
RESUMABLE = ("train.epochs", "train.checkpoint_every", "train.eval_every", "train.device", "paths.pool_dir")


def resume_changes(old: Any, new: Any) -> list[str]:
    """``key: old → new`` for every configuration leaf that differs and --resume may not change."""
    before, after = dict(describe(old)), dict(describe(new))
    return [f"{k}: {before.get(k)!r} → {after.get(k)!r}" for k in sorted(set(before) | set(after))
            if before.get(k) != after.get(k) and k not in RESUMABLE]


def _train_locked(regime_name, out: Path, sets, resume, force, device, quiet, options, base_config):
    from lorentz.train.checkpoint import CheckpointWriter, build_field, config_of, read_checkpoint, resume_state
    from lorentz.train.loop import new_state, resolve_device, train
    from lorentz.viz.progress import ProgressBar

    ckpt = out / "ckpt.pt"
    if ckpt.exists() and not (resume or force):
        data = read_checkpoint(ckpt)
        raise ValueError(f"{ckpt} exists (epoch {data['epoch']}); pass --resume to continue or --force to start over")
    if resume and not ckpt.exists():
        raise ValueError(f"--resume: there is no checkpoint {ckpt} to continue (leave out --resume to start a run)")
    if resume:
        data = read_checkpoint(ckpt)
        if data["regime"] != regime_name:
            raise ValueError(f"{ckpt} holds a {data['regime']} run, not {regime_name}")
        old = config_of(data)
        cfg = prepare_config(regime_name, sets, device, base=old)
        changed = resume_changes(old, cfg)
        if changed:
            raise ValueError(f"--resume cannot change {'; '.join(changed)} (only {', '.join(RESUMABLE)} may change; "
                             "start a new run in another --out)")
    else:
        cfg = prepare_config(regime_name, sets, device, base=base_config)
    require(training_bytes(cfg), f"this {regime_name} run")
    dev = resolve_device(cfg.train.device)
    write_json(out / "config.json", to_dict(cfg))
    state = resume_state(ckpt, dev, cfg, data) if resume else new_state(cfg, build_field(cfg), dev)
    regime = get_regime(regime_name)
    task = regime.make_task(cfg)
    observers: list = [ProgressBar(regime_name, disable=quiet), CheckpointWriter(ckpt, cfg.train.checkpoint_every)]
    if options.get("rerun"):
        for ref in regime.recorders:
            ob = load_object(ref)(out, cfg, {**options, "task": task})
            if ob is not None:
                observers.append(ob)
    train(state, task, observers)
    if options.get("report") and regime.report is not None:
        load_object(regime.report)(out, ckpt, options)
    return state, ckpt


SUMMARY_KEYS = ("loss", "separation", "eval_pos_cost", "eval_neg_cost", "g_tt_center", "g_tt_far",
                "horizon_r", "clamp_saturation", "pass_rate")


def summary(state, ckpt: Path, seconds: float | None = None) -> dict:
    """The final summary of a run as a dict for ``train --json``: the metrics of the last epoch
    (and of the last evaluated one), the run directory, checkpoint, epochs and seconds."""
    last = state.history[-1] if state.history else {}
    evaluated = next((h for h in reversed(state.history) if "separation" in h), last)
    out = {"regime": state.cfg.regime, "run_dir": str(ckpt.parent), "checkpoint": str(ckpt),
           "config": str(ckpt.parent / "config.json"), "epoch": state.epoch, "epochs": state.cfg.train.epochs,
           "seconds": seconds, "metrics": last, "evaluation": evaluated}
    for name, key in (("train.rrd", "recording"), ("report.html", "report")):
        if (ckpt.parent / name).exists():
            out[key] = str(ckpt.parent / name)
    return out


def write_summary(target: str, state, ckpt: Path, seconds: float | None, stdout) -> None:
    """``train --json TARGET``: strict JSON to the file TARGET, or to ``stdout`` for ``-``."""
    data = summary(state, ckpt, seconds)
    if target == "-":
        stdout.write(strict_json(data) + "\n")
        stdout.flush()
    else:
        write_json(target, data)


def add_json_argument(p) -> None:
    p.add_argument("--json", dest="json_out", default=None, metavar="OUT|-", help="also write the final summary "
                   "(last epoch's metrics, run dir, checkpoint, epochs, seconds) as JSON to OUT; with -, to standard "
                   "output, and everything else to standard error")


def summary_lines(state, ckpt: Path) -> list[str]:
    last = next((h for h in reversed(state.history) if "separation" in h), state.history[-1])
    secs = [h["step_seconds"] for h in state.history if "step_seconds" in h]
    lines = [f"run        {state.cfg.regime}, {state.epoch}/{state.cfg.train.epochs} epochs",
             f"checkpoint {ckpt}"]
    for k in SUMMARY_KEYS:
        if k in last:
            v = last[k]
            lines.append(f"{k:<18} {'-' if isinstance(v, float) and math.isnan(v) else f'{v:.6g}'}")
    if secs:
        lines.append(f"{'step seconds':<18} {sum(secs) / len(secs):.4f} (mean)")
    return lines


