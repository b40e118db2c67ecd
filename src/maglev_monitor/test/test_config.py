"""Configuration loading and validation."""

from __future__ import annotations

from pathlib import Path

import pytest
import yaml

from maglev_monitor.config import ConfigError, load_config

ACCEL_ROLES = {
    "vertical_carbody", "vertical_bogie", "vertical_suspension_magnet",
    "lateral_carbody", "lateral_bogie", "lateral_guide_magnet",
}


def test_default_config_is_hs77_set() -> None:
    config = load_config()
    assert config.vehicle == "hs77"
    assert len(config.channels) == 8
    roles = {c.name: c.role for c in config.channels}
    assert {roles[c.channel] for c in config.cdn.components} == ACCEL_ROLES
    assert {"suspension_force", "guidance_force"} <= set(roles.values())
    assert config.cdn.rule == "weighted_mean"
    assert (config.alarm.warning, config.alarm.critical) == (0.1, 0.2)
    assert config.dn.energy_share_min == 0.01
    assert (config.window_samples, config.hop_samples) == (8000, 1000)


def _default_tree() -> dict:
    return yaml.safe_load(
        (Path(__file__).parents[1] / "maglev_monitor" / "config" / "hs77.yaml").read_text()
    )


def _write(tmp_path: Path, tree: dict) -> Path:
    path = tmp_path / "bad.yaml"
    path.write_text(yaml.safe_dump(tree))
    return path


def _set(tree: dict, dotted: str, value: object) -> None:
    *parents, last = dotted.split(".")
    node = tree
    for key in parents:
        node = node[int(key)] if isinstance(node, list) else node[key]
    if isinstance(node, list):
        node[int(last)] = value
    else:
        node[last] = value


@pytest.mark.parametrize(
    ("dotted", "value", "field"),
    [
        ("channels.2.rate_hz", -5.0, "channels[2].rate_hz"),
        ("channels.0.rate_hz", 5000.0, "channels[0].rate_hz"),
        ("channels.1.rate_hz", "fast", "channels[1].rate_hz"),
        ("cdn.rule", "median", "cdn.rule"),
        ("cdn.components.1.channel", "nope", "cdn.components[1].channel"),
        ("cdn.components.0.weight", -1.0, "cdn.components[0].weight"),
        ("alarm.critical", 0.05, "alarm"),
        ("hop_s", 20.0, "hop_s"),
        ("window_s", 8.0005, "window_s"),
        ("dn.max_imfs", 2.5, "dn.max_imfs"),
        ("dn.trim_period", 1.0, "dn"),
        ("channels.3.source", {"body": "carbody"}, "channels[3].source.topic"),
        ("channels.3.source", {"topic": "body_accelerations", "body": "carbody"}, "channels[3].source.axis"),
        ("channels.3.source", {"topic": "body_accelerations", "body": "x", "kind": "bogie", "axis": "lateral"},
         "channels[3].source"),
        ("channels.6.source", {"topic": "magnet_forces", "control_point": "cp00", "reduce": "max"},
         "channels[6].source.reduce"),
        ("channels.0.noise_floor", -1.0, "channels[0].noise_floor"),
    ],
)
def test_errors_name_file_and_field(tmp_path: Path, dotted: str, value: object,
                                    field: str) -> None:
    tree = _default_tree()
    _set(tree, dotted, value)
    path = _write(tmp_path, tree)
    with pytest.raises(ConfigError) as info:
        load_config(path)
    message = str(info.value)
    assert message.startswith(f"{path}: {field}"), message


def test_missing_required_section(tmp_path: Path) -> None:
    tree = _default_tree()
    del tree["channels"]
    with pytest.raises(ConfigError, match=r"bad.yaml: channels: required field missing"):
        load_config(_write(tmp_path, tree))


def test_unreadable_and_malformed_files(tmp_path: Path) -> None:
    with pytest.raises(ConfigError, match="cannot read"):
        load_config(tmp_path / "absent.yaml")
    broken = tmp_path / "broken.yaml"
    broken.write_text("channels: [unclosed\n")
    with pytest.raises(ConfigError, match="broken.yaml: invalid YAML"):
        load_config(broken)


def test_overrides_take_effect(tmp_path: Path) -> None:
    tree = _default_tree()
    tree["cdn"]["rule"] = "max"
    tree["alarm"]["hysteresis"] = 0.02
    tree["channels"][0]["rate_hz"] = 100.0
    config = load_config(_write(tmp_path, tree))
    assert config.cdn.rule == "max" and config.alarm.hysteresis == 0.02
    assert config.channels[0].rate_hz == 100.0
