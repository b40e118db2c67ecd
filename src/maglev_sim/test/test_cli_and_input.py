"""CLI output and bad-input handling (error names file and field; nothing written)."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
import yaml

from maglev_common.validation import ConfigError
from maglev_sim.cli import main
from maglev_sim.scenario import load_scenario
from maglev_sim.vehicle import load_vehicle


def test_cli_writes_results_and_plots(tmp_path: Path, capsys) -> None:
    out = tmp_path / "out"
    assert main(["hs77_harmonic_600kmh", "-o", str(out), "--duration", "0.3", "-q"]) == 0
    names = {p.name for p in out.iterdir()}
    assert {"results.npz", "results.json", "levitation.png", "guidance.png", "accelerations.png"} <= names
    data = np.load(out / "results.npz")
    assert data["gap"].shape == (301, 52) and data["body_accel_z"].shape == (301, 31)
    meta = json.loads((out / "results.json").read_text())
    assert meta["completed"] and len(meta["control_points"]) == 52
    assert meta["control_points"][7]["name"].startswith("cp07_")
    assert "real time" in capsys.readouterr().out


def _write(tmp_path: Path, name: str, data: dict) -> Path:
    path = tmp_path / name
    path.write_text(yaml.safe_dump(data), encoding="utf-8")
    return path


BASE = {"vehicle": "ls20", "speed_kmh": 80.0, "duration": 1.0}


@pytest.mark.parametrize(("change", "field"), [
    ({"spead_kmh": 3.0}, "spead_kmh"),  # unknown key
    ({"duration": None}, "duration"),  # missing field
    ({"duration": float("nan")}, "duration"),  # NaN
    ({"speed_kmh": -1.0}, "speed_kmh"),
    ({"magnet_type": "maglev"}, "magnet_type"),
    ({"gain_overrides": {"levitation": {"kp": -5.0}}}, "gain_overrides.levitation.kp"),
    ({"output": {"plots": "yes"}}, "output.plots"),
    ({"track": {"components": [{"type": "harmonic", "direction": "vertical", "wavelength": 0.1,
                                "amplitude": 0.001}]}}, "track_dx"),
    ({"track": {"components": [{"type": "harmonic", "direction": "vertical", "wavelength": 10.0,
                                "amplitude": float("nan")}]}}, "track.components[0].amplitude"),
    ({"vehicle": "zz99"}, "vehicle"),
])
def test_bad_scenario_names_file_and_field(tmp_path: Path, change: dict, field: str, capsys) -> None:
    data = {**BASE, **change}
    data = {k: v for k, v in data.items() if v is not None}
    path = _write(tmp_path, "bad.yaml", data)
    with pytest.raises(ConfigError) as info:
        load_scenario(path)
    assert info.value.file == str(path) and info.value.field == field
    out = tmp_path / "out"
    assert main([str(path), "-o", str(out), "-q"]) == 2
    err = capsys.readouterr().err
    assert str(path) in err and field in err
    assert not out.exists()




@pytest.mark.parametrize(("mutate", "field"), [
    (lambda d: d["bodies"][1].__setitem__("mass", -5.0), "bodies[1].mass"),
    (lambda d: d["bodies"][0].__setitem__("mass", 0.0), "bodies[0].mass"),
    (lambda d: d["magnets"]["levitation"].__setitem__("nominal_gap", 0.0), "magnets.levitation.nominal_gap"),
    (lambda d: d["bodies"][2].__setitem__("colour", "red"), "bodies[2].colour"),
    (lambda d: d["bodies"][2].pop("position"), "bodies[2].position"),
    (lambda d: d["connections"][0].__setitem__("body_b", "nobody"), "connections[0].body_b"),
    (lambda d: d["control_points"][3].__setitem__("kind", "guidance"), "control_points[3].kind"),
    (lambda d: d["bodies"][0].__setitem__("inertia", [1.0, float("nan"), 1.0]), "bodies[0].inertia[1]"),
])
def test_bad_vehicle_names_file_and_field(tmp_path: Path, mutate, field: str) -> None:
    import importlib.resources

    from maglev_common.validation import load_yaml_file

    text = (importlib.resources.files("maglev_sim") / "vehicles" / "ls20.yaml").read_text()
    src = tmp_path / "src.yaml"
    src.write_text(text)
    data = load_yaml_file(src)
    mutate(data)
    path = _write(tmp_path, "veh.yaml", data)
    with pytest.raises(ConfigError) as info:
        load_vehicle(path)
    assert info.value.file == str(path) and info.value.field == field
    scen = _write(tmp_path, "scen.yaml", {**BASE, "vehicle": "veh.yaml"})
    out = tmp_path / "out"
    assert main([str(scen), "-o", str(out), "-q"]) == 2
    assert not out.exists()


def test_third_vehicle_from_yaml_only(tmp_path: Path) -> None:
    """A new vehicle is just a file: a single magnet module hanging from a rail."""
    veh = {
        "name": "mono",
        "magnets": {"levitation": {"nominal_gap": 0.01, "turns": 300, "pole_area": 0.05,
                                   "resistance": 0.5, "voltage_limit": 300.0}},
        "bodies": [{"name": "box", "mass": 2000.0, "inertia": [0.0, 1000.0, 0.0],
                    "position": [0.0, 0.0, -0.5], "dofs": ["z", "theta"]},
                   {"name": "magnet", "mass": 500.0, "inertia": [0.0, 300.0, 0.0],
                    "position": [0.0, 0.0, 0.0], "dofs": ["z", "theta"]}],
        "connections": [{"name": f"s{i}", "body_a": "box", "body_b": "magnet", "point": [x, 0.0, -0.2],
                         "stiffness": {"z": 5.0e5}, "damping": {"z": 5.0e3}} for i, x in enumerate((1.0, -1.0))],
        "control_points": [{"body": "magnet", "kind": "levitation", "side": "left", "position": [x, 0.0, 0.0]}
                           for x in (0.7, -0.7)],
    }
    _write(tmp_path, "mono.yaml", veh)
    (tmp_path / "gains.yaml").write_text(
        "control_period: 0.001\nlevitation: {kp: 8000.0, ki: 20000.0, kd: 60.0, ka: 0.0, kc: 300.0}\n")
    scen = _write(tmp_path, "scen.yaml", {"vehicle": "mono.yaml", "gains": "gains.yaml", "speed_kmh": 0.0,
                                          "duration": 2.0, "initial_drop": 0.0005})
    from maglev_sim.runner import run

    res = run(load_scenario(scen))
    assert res.ok and res.series["gap"].shape[1] == 2
    assert np.abs(res.series["gap"][-1] - 0.01).max() < 5e-5
    assert res.layout[0]["name"] == "cp00_magnet_front"
