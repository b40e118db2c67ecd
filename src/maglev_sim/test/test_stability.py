"""Linearised closed-loop stability check."""

from __future__ import annotations

import pytest

from maglev_sim.stability import check_stability, main


@pytest.mark.parametrize("vehicle", ["hs77", "ls20"])
@pytest.mark.parametrize("magnet_type", ["ems", "ems_pm", "ems_sc"])
def test_default_gains_stable(vehicle: str, magnet_type: str) -> None:
    rep = check_stability(vehicle, magnet_type=magnet_type)
    assert rep.stable, rep.summary()
    assert rep.max_real_part < 0 and rep.spectral_radius < 1


@pytest.mark.parametrize(("vehicle", "i0_over_delta0"), [("hs77", 3.3e3), ("ls20", 3.7e3)])
def test_kp_below_i0_over_delta0_unstable(vehicle: str, i0_over_delta0: float) -> None:
    low = check_stability(vehicle, overrides={"levitation": {"kp": 0.8 * i0_over_delta0}})
    assert not low.stable and low.max_real_part > 0
    ok = check_stability(vehicle, overrides={"levitation": {"kp": 1.6 * i0_over_delta0}})
    assert ok.stable, ok.summary()


def test_sampled_check_catches_too_fast_current_loop() -> None:
    """kc far above L/T is fine in continuous time but unstable once sampled at 1 kHz."""
    rep = check_stability("ls20", overrides={"levitation": {"kc": 1200.0}})
    assert rep.max_real_part < 0 and rep.spectral_radius > 1 and not rep.stable


def test_cli_exit_codes(capsys) -> None:
    assert main(["ls20"]) == 0
    assert "STABLE" in capsys.readouterr().out
    assert main(["ls20", "--kp", "2000"]) == 1
    assert "UNSTABLE" in capsys.readouterr().out
    assert main(["nosuchvehicle"]) == 2


def test_cli_checks_a_guideway_file_in_the_scheme_asked_for(tmp_path, capsys) -> None:
    """The light, stiff bench as a user's YAML: unstable in the staggered exchange, stable coupled."""
    light = tmp_path / "light_bench.yaml"
    light.write_text("name: light_bench\ntype: bench\ndamping_ratio: 0.02\n"
                     "bench: {mass: 1000.0, stiffness: 1.0e8, start: -10.0, length: 20.0}\n")
    assert main(["ls20", "--guideway", str(light), "--scheme", "staggered"]) == 1
    assert "sampled (ZOH, staggered guideway exchange)" in capsys.readouterr().out
    assert main(["ls20", "--guideway", str(light)]) == 0
    assert main(["ls20", "--guideway", "no_such_guideway"]) == 2
    assert "no_such_guideway" in capsys.readouterr().err
