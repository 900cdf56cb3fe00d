"""Where the project's data lives: `configs/` and `assets/` beside the package.

hapticchat runs from a source checkout (`pip install -e .`), so the committed configuration,
jacket layouts, touchset presets and media are found relative to the package itself.
"""

from __future__ import annotations

from pathlib import Path

__all__ = ["asset_path", "config_dir", "project_root"]


def project_root() -> Path:
    return Path(__file__).resolve().parent.parent


def config_dir() -> Path:
    return project_root() / "configs"


def asset_path(*parts: str) -> Path:
    return project_root().joinpath("assets", *parts)
