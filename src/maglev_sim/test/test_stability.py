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
