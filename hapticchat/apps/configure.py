"""`hapticchat config show|check`: print the merged configuration or check a file."""

from __future__ import annotations

from pathlib import Path

from hapticchat.config import dump_config, load_config
from hapticchat.settings import Config

__all__ = ["check", "show"]


def show(config: Config) -> str:
    """The effective configuration as YAML."""
    return dump_config(config)


def check(path: Path | None) -> str:
    """Validate `path` over the defaults (or the effective config); raises `ConfigError`."""
    load_config(path)
    return f"{path if path is not None else 'configuration'}: ok"
