"""Loading the configuration: YAML files -> validated, frozen `Config`.

The effective configuration is the schema's defaults, overridden key by key by
`configs/default.yaml`, then by the user's file (`--config FILE`, else
`$XDG_CONFIG_HOME/hapticchat/config.yaml` when it exists). Every value is validated once, here,
against the types and ranges in `hapticchat.settings`; the first problem raises `ConfigError`
with one line: `FILE: section.key: what is wrong (expected ...), got VALUE`.
"""

from __future__ import annotations

import dataclasses
import json
import os
import types
import typing
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import yaml

from hapticchat.errors import ConfigError
from hapticchat.paths import project_root
from hapticchat.settings import Config

__all__ = [
    "config_to_dict",
    "default_config_path",
    "dump_config",
    "load_config",
    "merge_config",
    "user_config_path",
]


def default_config_path() -> Path:
    return project_root() / "configs" / "default.yaml"


def user_config_path(env: Mapping[str, str] | None = None) -> Path | None:
    """The per-user file under `$XDG_CONFIG_HOME` (default `~/.config`) if it exists."""
    env = os.environ if env is None else env
    base = env.get("XDG_CONFIG_HOME") or str(Path(env.get("HOME", "~")).expanduser() / ".config")
    path = Path(base) / "hapticchat" / "config.yaml"
    return path if path.is_file() else None


def load_config(
    path: str | Path | None = None, *, env: Mapping[str, str] | None = None
) -> Config:
    """The effective configuration: defaults, then `default.yaml`, then the user's file."""
    config = Config()
    default = default_config_path()
    if default.is_file():
        config = merge_config(config, _read_yaml(default), source=str(default))
    user = Path(path) if path is not None else user_config_path(env)
    if user is not None:
        if not user.is_file():
            raise ConfigError(f"{user}: no such file")
        config = merge_config(config, _read_yaml(user), source=str(user))
    return config


def _read_yaml(path: Path) -> Any:
    try:
        text = path.read_text(encoding="utf-8")
    except OSError as exc:
        raise ConfigError(f"{path}: cannot read ({exc.strerror})") from exc
    try:
        data = yaml.safe_load(text)
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        where = f"line {mark.line + 1}: " if mark is not None else ""
        problem = getattr(exc, "problem", None) or "not valid YAML"
        raise ConfigError(f"{path}: {where}{problem}") from exc
    return {} if data is None else data


def merge_config(base: Config, data: Any, *, source: str) -> Config:
    """`base` with every key present in `data` replaced, after validating it."""
    result = _merge_dataclass(base, data, source=source, prefix="")
    assert isinstance(result, Config)
    return result


def _merge_dataclass(base: Any, data: Any, *, source: str, prefix: str) -> Any:
    if not isinstance(data, Mapping):
        where = prefix.rstrip(".") or "(top level)"
        raise ConfigError(f"{source}: {where}: expected a mapping of keys, got {_show(data)}")
    hints = typing.get_type_hints(type(base))
    fields = {f.name: f for f in dataclasses.fields(base)}
    changes: dict[str, Any] = {}
    for key, value in data.items():
        name = f"{prefix}{key}"
        if key not in fields:
            known = ", ".join(fields)
            raise ConfigError(f"{source}: {name}: unknown key (expected one of: {known})")
        current = getattr(base, key)
        if dataclasses.is_dataclass(current):
            changes[key] = _merge_dataclass(current, value, source=source, prefix=f"{name}.")
        else:
            changes[key] = _check_value(hints[key], fields[key].metadata, value, source, name)
    return dataclasses.replace(base, **changes)


def _check_value(tp: Any, meta: Mapping[str, Any], value: Any, source: str, name: str) -> Any:
    """`value` converted to `tp`, or a `ConfigError` naming the file and the key."""
    ok, converted = _convert(tp, meta, value)
    if not ok:
        raise ConfigError(f"{source}: {name}: expected {_describe(tp, meta)}, got {_show(value)}")
    return converted


def _convert(tp: Any, meta: Mapping[str, Any], value: Any) -> tuple[bool, Any]:
    origin = typing.get_origin(tp)
    if origin in (typing.Union, types.UnionType):
        for option in typing.get_args(tp):
            ok, converted = _convert(option, meta, value)
            if ok:
                return True, converted
        return False, None
    if tp is type(None):
        return value is None, None
    if origin is typing.Literal:
        return value in typing.get_args(tp), value
    if origin is tuple:
        (item,) = (a for a in typing.get_args(tp) if a is not Ellipsis)
        if not isinstance(value, list | tuple):
            return False, None
        items = [_convert(item, {}, v) for v in value]
        return all(ok for ok, _ in items), tuple(v for _, v in items)
    if tp is bool:
        return isinstance(value, bool), value
    if tp is int:
        good = isinstance(value, int) and not isinstance(value, bool) and _in_range(value, meta)
        return good, value
    if tp is float:
        good = isinstance(value, int | float) and not isinstance(value, bool)
        return good and _in_range(float(value), meta), float(value) if good else None
    if tp is str:
        return isinstance(value, str), value
    raise TypeError(f"settings type {tp!r} is not supported by the config loader")


def _in_range(value: float, meta: Mapping[str, Any]) -> bool:
    lo, hi = meta.get("lo"), meta.get("hi")
    return (lo is None or value >= lo) and (hi is None or value <= hi)


def _describe(tp: Any, meta: Mapping[str, Any]) -> str:
    origin = typing.get_origin(tp)
    if origin in (typing.Union, types.UnionType):
        return " or ".join(_describe(a, meta) for a in typing.get_args(tp))
    if tp is type(None):
        return "null"
    if origin is typing.Literal:
        return "one of " + ", ".join(json.dumps(a) for a in typing.get_args(tp))
    if origin is tuple:
        (item,) = (a for a in typing.get_args(tp) if a is not Ellipsis)
        return f"a list of {_describe(item, {})}s"
    lo, hi = meta.get("lo"), meta.get("hi")
    span = f" {_num(lo)}..{_num(hi)}" if lo is not None and hi is not None else ""
    if tp is int:
        return f"an integer{span}"
    if tp is float:
        return f"a number{span}"
    if tp is bool:
        return "true or false"
    return "a string"


def _num(x: float) -> str:
    return str(int(x)) if float(x).is_integer() else str(x)


def _show(value: Any) -> str:
    if isinstance(value, str):
        return json.dumps(value)
    if isinstance(value, Mapping):
        return "a mapping"
    return yaml.safe_dump(value, default_flow_style=True).strip().removesuffix("...").strip()


def config_to_dict(config: Any) -> dict[str, Any]:
    """Plain YAML-ready data (tuples become lists)."""

    def plain(value: Any) -> Any:
        if isinstance(value, tuple | list):
            return [plain(v) for v in value]
        return value

    return {
        f.name: config_to_dict(getattr(config, f.name))
        if dataclasses.is_dataclass(getattr(config, f.name))
        else plain(getattr(config, f.name))
        for f in dataclasses.fields(config)
    }


def dump_config(config: Config) -> str:
    return yaml.safe_dump(config_to_dict(config), sort_keys=False)
