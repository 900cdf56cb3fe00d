"""The configuration loader: defaults, key-by-key overrides and one-line errors."""

from __future__ import annotations

import dataclasses
import re
from pathlib import Path

import pytest
import yaml

from hapticchat.config import config_to_dict, default_config_path, load_config, user_config_path
from hapticchat.errors import ConfigError
from hapticchat.settings import Config


def write(tmp_path: Path, text: str) -> Path:
    path = tmp_path / "user.yaml"
    path.write_text(text)
    return path


def test_default_yaml_is_exactly_the_schema_defaults() -> None:
    # default.yaml is the one reference: it must list every setting with the schema's value.
    data = yaml.safe_load(default_config_path().read_text())
    assert data == config_to_dict(Config())


def test_every_setting_in_default_yaml_has_a_comment() -> None:
    lines = default_config_path().read_text().splitlines()
    for i, line in enumerate(lines):
        if re.match(r"^\s+\w+:", line):
            assert lines[i - 1].strip().startswith("#"), f"line {i + 1} has no comment: {line}"


def test_user_file_overrides_key_by_key(tmp_path: Path) -> None:
    path = write(tmp_path, "tracker:\n  red_threshold: 40\nscreen:\n  width_px: 1600\n")
    config = load_config(path)
    assert config.tracker.red_threshold == 40
    assert config.screen.width_px == 1600
    # Untouched keys of the same sections keep their defaults.
    assert config.tracker.green_threshold == 70
    assert config.screen.height_px == 1024
    assert config.jacket == Config().jacket


def test_ints_are_accepted_for_floats_and_lists_become_tuples(tmp_path: Path) -> None:
    path = write(tmp_path, "screen:\n  width_mm: 400\ncall:\n  ice_servers: [stun:x.test]\n")
    config = load_config(path)
    assert config.screen.width_mm == 400.0 and isinstance(config.screen.width_mm, float)
    assert config.call.ice_servers == ("stun:x.test",)


@pytest.mark.parametrize(
    ("text", "message"),
    [
        ("tracker:\n  red_threshold: abc\n",
         'tracker.red_threshold: expected an integer 0..255, got "abc"'),
        ("tracker:\n  red_threshold: 256\n",
         "tracker.red_threshold: expected an integer 0..255, got 256"),
        ("tracker:\n  red_threshold: true\n",
         "tracker.red_threshold: expected an integer 0..255, got true"),
        ("tracker:\n  wobble: 1\n", "tracker.wobble: unknown key (expected one of: method,"),
        ("nonsense: 1\n", "nonsense: unknown key (expected one of: screen,"),
        ("tracker:\n  method: magic\n", 'tracker.method: expected one of "paper", "best"'),
        ("jacket:\n  max_intensity: 1.5\n", "jacket.max_intensity: expected a number 0..1"),
        ("call:\n  ice_servers: stun:x\n", "call.ice_servers: expected a list of a strings"),
        ("tracker: 3\n", "tracker: expected a mapping of keys, got 3"),
        ("touch_camera:\n  focus: fixed\n", "touch_camera.focus: expected a number 0..1023"),
    ],
)
def test_bad_values_name_the_file_and_the_key(tmp_path: Path, text: str, message: str) -> None:
    path = write(tmp_path, text)
    with pytest.raises(ConfigError) as info:
        load_config(path)
    assert str(info.value).startswith(f"{path}: {message}")
    assert "\n" not in str(info.value)


def test_nullable_settings_accept_null(tmp_path: Path) -> None:
    config = load_config(write(tmp_path, "touch_camera:\n  focus: null\n  device: /dev/video2\n"))
    assert config.touch_camera.focus is None
    assert config.touch_camera.device == "/dev/video2"


def test_broken_yaml_and_missing_file(tmp_path: Path) -> None:
    with pytest.raises(ConfigError, match=r"user.yaml: line \d+: "):
        load_config(write(tmp_path, "tracker: [1,\n"))
    with pytest.raises(ConfigError, match="no such file"):
        load_config(tmp_path / "absent.yaml")


def test_xdg_config_home_is_used_when_present(tmp_path: Path) -> None:
    env = {"XDG_CONFIG_HOME": str(tmp_path)}
    assert user_config_path(env) is None
    target = tmp_path / "hapticchat" / "config.yaml"
    target.parent.mkdir()
    target.write_text("ui:\n  port: 9000\n")
    assert user_config_path(env) == target
    assert load_config(env=env).ui.port == 9000


def test_config_is_frozen() -> None:
    with pytest.raises(dataclasses.FrozenInstanceError):
        Config().screen.width_px = 3  # type: ignore[misc]
