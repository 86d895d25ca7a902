"""Typed configuration: nested frozen dataclasses, dict round trips, and ``--set key=value``.

A key is either a dotted path (``field.clamp.w``) or a leaf name that occurs once in the tree
(``w``, ``epochs``).  Values are parsed by the declared type of the field: int, float, bool,
str, or a tuple of numbers written ``12,12,12``.  Every change re-runs the dataclasses'
own validation.
"""

from __future__ import annotations

import dataclasses
import typing
from typing import Any


class ConfigError(ValueError):
    """A configuration key or value that cannot be used."""


def to_dict(cfg: Any) -> dict:
    return dataclasses.asdict(cfg)


def _hints(cls) -> dict[str, Any]:
    return typing.get_type_hints(cls)


def from_dict(cls, data: dict) -> Any:
    """Rebuild dataclass ``cls`` from ``to_dict`` output (unknown keys are an error)."""
    if not isinstance(data, dict):
        raise ConfigError(f"expected a mapping for {cls.__name__}, got {type(data).__name__}")
    hints = _hints(cls)
    names = {f.name for f in dataclasses.fields(cls)}
    unknown = set(data) - names
    if unknown:
        raise ConfigError(f"unknown keys for {cls.__name__}: {sorted(unknown)}")
    kwargs = {}
    for name, value in data.items():
        tp = hints[name]
        if dataclasses.is_dataclass(tp):
            kwargs[name] = from_dict(tp, value)
        elif typing.get_origin(tp) is tuple:
            kwargs[name] = tuple(value)
        else:
            kwargs[name] = value
    try:
        return cls(**kwargs)
    except (TypeError, ValueError) as e:
        raise ConfigError(str(e)) from e


def _leaf_paths(cfg: Any, prefix: tuple[str, ...] = ()) -> list[tuple[str, ...]]:
    out = []
    for f in dataclasses.fields(cfg):
        v = getattr(cfg, f.name)
        if dataclasses.is_dataclass(v):
            out += _leaf_paths(v, prefix + (f.name,))
        else:
            out.append(prefix + (f.name,))
    return out


def _parse(text: str, tp: Any, key: str) -> Any:
    origin = typing.get_origin(tp)
    try:
        if tp is bool:
            low = text.strip().lower()
            if low in ("1", "true", "yes", "on"):
                return True
            if low in ("0", "false", "no", "off"):
                return False
            raise ValueError(text)
        if tp is int:
            return int(text)
        if tp is float:
            return float(text)
        if tp is str:
            return text
        if origin is tuple:
            args = typing.get_args(tp)
            elem = args[0] if args else str
            parts = [p for p in text.replace("(", "").replace(")", "").split(",") if p.strip()]
            return tuple(_parse(p.strip(), elem, key) for p in parts)
        if origin in (typing.Union, getattr(__import__("types"), "UnionType", None)):
            args = [a for a in typing.get_args(tp) if a is not type(None)]
            if text.strip().lower() in ("none", "null", ""):
                return None
            return _parse(text, args[0], key)
    except ValueError:
        raise ConfigError(f"cannot read {text!r} as {getattr(tp, '__name__', tp)} for {key}") from None
    raise ConfigError(f"{key} has a type that --set cannot parse")


def _resolve(cfg: Any, key: str) -> tuple[str, ...]:
    paths = _leaf_paths(cfg)
    dotted = tuple(key.split("."))
    if dotted in paths:
        return dotted
    matches = [p for p in paths if p[-len(dotted):] == dotted]
    if len(matches) == 1:
        return matches[0]
    if not matches:
        raise ConfigError(f"unknown configuration key {key!r}")
    raise ConfigError(f"ambiguous key {key!r}: use one of " + ", ".join(".".join(m) for m in matches))


def _replace_path(cfg: Any, path: tuple[str, ...], value: Any) -> Any:
    if len(path) == 1:
        return dataclasses.replace(cfg, **{path[0]: value})
    child = getattr(cfg, path[0])
    return dataclasses.replace(cfg, **{path[0]: _replace_path(child, path[1:], value)})


def _leaf_type(cfg: Any, path: tuple[str, ...]) -> Any:
    obj = cfg
    for name in path[:-1]:
        obj = getattr(obj, name)
    return _hints(type(obj))[path[-1]]


def apply_overrides(cfg: Any, assignments: list[str] | tuple[str, ...]) -> Any:
    """Return cfg with each 'key=value' applied in order."""
    for item in assignments:
        if "=" not in item:
            raise ConfigError(f"--set takes key=value, got {item!r}")
        key, text = item.split("=", 1)
        path = _resolve(cfg, key.strip())
        value = _parse(text.strip(), _leaf_type(cfg, path), key)
        try:
            cfg = _replace_path(cfg, path, value)
        except (TypeError, ValueError) as e:
            raise ConfigError(f"{key}={text}: {e}") from e
    return cfg


def describe(cfg: Any) -> list[tuple[str, Any]]:
    """(dotted key, value) for every leaf, for printing."""
    out = []
    for p in _leaf_paths(cfg):
        v = cfg
        for name in p:
            v = getattr(v, name)
        out.append((".".join(p), v))
    return out
