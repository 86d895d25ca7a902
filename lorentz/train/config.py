"""Typed configuration: nested frozen dataclasses, dict round trips, and ``--set key=value``.

A key is either a dotted path (``field.clamp.w``) or a leaf name that occurs once in the tree
(``w``, ``epochs``).  Values are parsed by the declared type of the field: int, float, bool,
str, or a tuple of numbers written ``12,12,12``.  Every change re-runs the dataclasses'
own validation.

Every key has a one-line meaning, and where its values form a set, its choices: declared on the
field itself with ``setting(default, help, choices)`` (``dataclasses.field`` metadata, inherited
by a subclass that only changes the default), or, for a class whose module does not declare
them, in ``lorentz.train.key_help``.  ``keys(cfg)`` lists them; ``python -m lorentz config``
prints them and ``--set`` errors quote them.
"""

from __future__ import annotations

import dataclasses
import difflib
import typing
from typing import Any, Callable, Iterable, NamedTuple


class ConfigError(ValueError):
    """A configuration key or value that cannot be used."""


def setting(default: Any = dataclasses.MISSING, help: str = "", choices: Iterable | Callable[[], Iterable] | None = None,
            *, default_factory: Any = dataclasses.MISSING) -> Any:
    """A dataclass field with its meaning (``help``, one line) and, where the values form a set,
    its ``choices`` (a sequence, or a function returning one for a set that grows at run time)."""
    meta = {"help": help}
    if choices is not None:
        meta["choices"] = choices if callable(choices) else tuple(choices)
    return dataclasses.field(default=default, default_factory=default_factory, metadata=meta)


class KeyInfo(NamedTuple):
    key: str  # dotted path
    type: str
    default: Any
    choices: tuple | None
    help: str


def _field_meta(cls: type, name: str) -> dict:
    """help/choices of field ``name`` of ``cls``: its own metadata, that of a base class that
    declares it (a subclass that only changes a default keeps the meaning), or the table."""
    from lorentz.train.key_help import TABLES

    for klass in cls.__mro__:
        f = getattr(klass, "__dataclass_fields__", {}).get(name)
        if f is not None and f.metadata.get("help"):
            return dict(f.metadata)
        entry = TABLES.get(f"{klass.__module__}.{klass.__qualname__}", {}).get(name)
        if entry is not None:
            return {"help": entry[0], **({"choices": entry[1]} if len(entry) > 1 else {})}
    return {}


def _type_name(tp: Any) -> str:
    if isinstance(tp, type) and typing.get_origin(tp) is None:
        return tp.__name__
    return str(tp).replace("typing.", "")


def _owner(cfg: Any, path: tuple[str, ...]) -> Any:
    obj = cfg
    for name in path[:-1]:
        obj = getattr(obj, name)
    return obj


def key_info(cfg: Any, path: tuple[str, ...]) -> KeyInfo:
    """Type, current value, choices and meaning of the leaf at ``path`` of ``cfg``."""
    owner = _owner(cfg, path)
    meta = _field_meta(type(owner), path[-1])
    choices = meta.get("choices")
    if callable(choices):
        choices = tuple(choices())
    return KeyInfo(".".join(path), _type_name(_hints(type(owner))[path[-1]]), getattr(owner, path[-1]),
                   choices, meta.get("help", ""))


def keys(cfg: Any) -> list[KeyInfo]:
    """Every leaf of ``cfg`` with its type, value (the default, for a regime's default config),
    choices and meaning."""
    return [key_info(cfg, p) for p in _leaf_paths(cfg)]


def _about(info: KeyInfo) -> str:
    """``key: meaning (one of a, b)`` for error messages."""
    text = f"{info.key}: {info.help}" if info.help else info.key
    return text + (f" (one of {', '.join(map(str, info.choices))})" if info.choices else "")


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
        names = sorted({".".join(p) for p in paths} | {p[-1] for p in paths})
        close = difflib.get_close_matches(key, names, n=3, cutoff=0.7)
        raise ConfigError(f"unknown configuration key {key!r}" + (f"; did you mean {', '.join(close)}?" if close else
                                                                   " (python -m lorentz config REGIME lists them)"))
    raise ConfigError(f"ambiguous key {key!r}: use one of " + ", ".join(".".join(m) for m in matches))


def resolve_key(cfg: Any, key: str) -> str:
    """The dotted path (``field.clamp.w``) that ``key`` (a dotted path or a unique leaf name) names in
    ``cfg``; ConfigError, quoting close names, for an unknown or ambiguous key."""
    return ".".join(_resolve(cfg, key))


def leaf_value(cfg: Any, dotted: str) -> Any:
    """The value of the leaf at the dotted path ``dotted`` of ``cfg``."""
    obj = cfg
    for name in dotted.split("."):
        obj = getattr(obj, name)
    return obj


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


def apply_overrides(cfg: Any, assignments: list | tuple) -> Any:
    """Return cfg with each assignment applied in order: a 'key=value' string (--set, parsed by the
    key's type) or a (key, value[, source]) tuple (a --config file's entry, checked against the
    type; an error names the source file)."""
    for item in assignments:
        if isinstance(item, tuple):
            try:
                cfg = set_value(cfg, item[0], value=item[1])
            except ConfigError as e:
                raise ConfigError(f"{item[2]}: {e}" if len(item) > 2 else str(e)) from None
            continue
        if "=" not in item:
            raise ConfigError(f"--set takes key=value, got {item!r}")
        key, text = item.split("=", 1)
        cfg = set_value(cfg, key.strip(), text.strip())
    return cfg


def set_value(cfg: Any, key: str, text: str | None = None, value: Any = None) -> Any:
    """cfg with ``key`` set: parsed from ``text`` (a --set value) when it is given, otherwise
    ``value`` as it is (from a --config file; a list stands for a tuple).  Errors quote the key's
    meaning and choices."""
    path = _resolve(cfg, key)
    info = key_info(cfg, path)
    if text is not None:
        try:
            value = _parse(text, _leaf_type(cfg, path), key)
        except ConfigError as e:
            raise ConfigError(f"{e} ({_about(info)})") from None
    else:
        value = _check_value(value, _leaf_type(cfg, path), key, info)
        text = str(value)
    if info.choices and value not in info.choices:
        raise ConfigError(f"{key}={text}: must be one of {', '.join(map(str, info.choices))} ({info.key}: {info.help})")
    try:
        return _replace_path(cfg, path, value)
    except (TypeError, ValueError) as e:
        raise ConfigError(f"{key}={text}: {e} ({_about(info)})") from e


def _check_value(value: Any, tp: Any, key: str, info: KeyInfo) -> Any:
    """A value from a parsed file, checked against the declared type (ints for floats allowed)."""
    origin = typing.get_origin(tp)
    bad = ConfigError(f"{key}: expected {info.type}, got {type(value).__name__} {value!r} ({_about(info)})")
    if origin in (typing.Union, getattr(__import__("types"), "UnionType", None)):
        if value is None:
            return None
        tp = next(a for a in typing.get_args(tp) if a is not type(None))
        origin = typing.get_origin(tp)
    if tp is bool:
        if not isinstance(value, bool):
            raise bad
        return value
    if tp is int:
        if isinstance(value, bool) or not isinstance(value, int):
            raise bad
        return value
    if tp is float:
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise bad
        return float(value)
    if tp is str:
        if not isinstance(value, str):
            raise bad
        return value
    if origin is tuple:
        if not isinstance(value, (list, tuple)):
            raise bad
        args = [a for a in typing.get_args(tp) if a is not Ellipsis] or [str]
        elems = [args[min(i, len(args) - 1)] for i in range(len(value))]
        return tuple(_check_value(v, t, key, info) for v, t in zip(value, elems))
    raise ConfigError(f"{key} has a type that a configuration file cannot set")


def describe(cfg: Any) -> list[tuple[str, Any]]:
    """(dotted key, value) for every leaf, for printing."""
    out = []
    for p in _leaf_paths(cfg):
        v = cfg
        for name in p:
            v = getattr(v, name)
        out.append((".".join(p), v))
    return out
