"""Cascade PID: law, limits, anti-windup and bit-exact agreement of its three forms."""

from __future__ import annotations

import numpy as np
import pytest

from maglev_control.gains import load_gains
from maglev_control.pid import CascadePID, Gains, PIDBank, PIDParams

PARAMS = PIDParams(gains=Gains(kp=8000.0, ki=40000.0, kd=90.0, ka=5.0, kc=300.0), nominal_gap=0.01,
                   nominal_current=35.0, resistance=0.5, voltage_limit=300.0, current_min=0.0,
                   current_max=70.0, dt=1e-3)


def test_law_unsaturated() -> None:
    pid = CascadePID(PARAMS)
    e, rate, acc, cur = 1e-4, 2e-3, 0.1, 36.0
    u = pid.update(0.01 + e, rate, acc, cur)
    integ = e * 1e-3
    i_ref = 35.0 + 8000 * e + 90 * rate + 40000 * integ + 5.0 * acc
    assert abs(u) < 300.0
    assert u == pytest.approx(0.5 * i_ref + 300 * (i_ref - cur), rel=1e-9)
    assert pid.integral == pytest.approx(integ)


def test_limits_and_anti_windup() -> None:
    pid = CascadePID(PARAMS)
    for _ in range(100):
        u = pid.update(0.02, 0.0, 0.0, 35.0)  # large positive error: saturates high
        assert u == 300.0
    assert pid.integral == 0.0  # frozen while saturated in the error's direction
    u = pid.update(0.0, 0.0, 0.0, 35.0)  # large negative error: current reference floors at 0
    assert u == pytest.approx(-300.0)
    pid.reset()
    assert pid.update(0.01, 0.0, 0.0, 35.0) == pytest.approx(0.5 * 35.0)


def test_compiled_bank_equals_the_scalar_law_bit_for_bit() -> None:
    """The bank's compiled loop against one CascadePID per point: voltages, current references and
    integrals, with limits and anti-windup active (large gap errors), on writable and read-only inputs."""
    rng = np.random.default_rng(7)
    gains = load_gains("hs77")
    params = [PIDParams(gains=gains.by_kind["levitation"], nominal_gap=0.01, nominal_current=30 + k,
                        resistance=0.5, voltage_limit=300.0, current_min=0.0, current_max=66.0, dt=1e-3)
              for k in range(20)]
    scalars = [CascadePID(p) for p in params]
    bank = PIDBank(params)
    limited = 0
    for step in range(500):
        gap = 0.01 + rng.normal(0, 2e-4, 20) * rng.choice([1, 30], 20)
        rate, acc, cur = rng.normal(0, 1e-2, 20), rng.normal(0, 1, 20), 30 + rng.normal(0, 3, 20)
        u1 = np.array([c.update(float(gap[k]), float(rate[k]), float(acc[k]), float(cur[k]))
                       for k, c in enumerate(scalars)])
        if step % 2:  # a container reads its sensors as read-only views of the received bytes
            for values in (gap, rate, acc, cur):
                values.setflags(write=False)
        u2 = bank.update(gap, rate, acc, cur)
        np.testing.assert_array_equal(u1, u2)
        np.testing.assert_array_equal([c.last_current_reference for c in scalars], bank.last_current_reference)
        limited += int(np.sum(np.abs(u1) == 300.0))
    np.testing.assert_array_equal([c.integral for c in scalars], bank.integral)
    assert limited > 0  # the voltage limit (and with it the anti-windup) took part


def test_set_params_keeps_integral() -> None:
    pid = CascadePID(PARAMS)
    pid.update(0.0101, 0.0, 0.0, 35.0)
    before = pid.integral
    pid.set_params(PARAMS.with_gains(kp=9000.0))
    assert pid.integral == before and pid.params.gains.kp == 9000.0


def test_gain_files_validate(tmp_path) -> None:
    from maglev_common.validation import ConfigError

    g = load_gains("ls20")
    assert g.by_kind["levitation"].kp > 0 and g.control_period == 1e-3
    assert g.for_magnet_type("ems_pm").by_kind["levitation"].kc < g.by_kind["levitation"].kc
    bad = tmp_path / "g.yaml"
    bad.write_text("control_period: 0.001\nlevitation: {kp: 1.0, ki: 1.0, kd: 1.0, ka: 0.0}\n")
    with pytest.raises(ConfigError) as info:
        load_gains(bad)
    assert info.value.field == "levitation.kc" and info.value.file == str(bad)
