"""DN methods: names validated, why a DN is what it is, and what each method does to noise and linear windows.

Measured with white noise added here (the simulator's sensor models are
separate).  The band-limited DN reads a noisy cosine near zero and the
harmonic oracle as the plain DN does; the surrogate test finds no
nonlinearity in the broadband response of a linear filter, which the plain
DN reads above the CRITICAL threshold.
"""

from __future__ import annotations

import dataclasses
from pathlib import Path

import numpy as np
import pytest
import yaml
from scipy.signal import lfilter

from maglev_monitor import methods
from maglev_monitor.config import ConfigError, MonitorConfig, load_config, packaged_configs, parse_config
from maglev_monitor.dn import (
    BELOW_FLOOR,
    NOT_SIGNIFICANT,
    TOO_SHORT,
    VALID,
    DnParams,
    DnResult,
    describe_result,
    plain_dn,
    signal_dn,
)
from maglev_monitor.methods import DEFAULT_METHOD, DnMethod, method_problem, periodic_part, periodicity
from maglev_monitor.rolling import Monitor

FS = 200.0
F0 = 5.13
T = np.arange(0.0, 8.0, 1.0 / FS)
W = 2.0 * np.pi * F0
BAND = 4.5 * F0  # the channel's band: keeps the oracle's third harmonic, cuts the noise above it


def noisy(x: np.ndarray, fraction: float, seed: int = 0) -> np.ndarray:
    """x plus white noise of ``fraction`` of its RMS."""
    return x + np.random.default_rng(seed).normal(0.0, fraction * np.std(x), x.size)


def snr(db: float) -> float:
    return 10.0 ** (-db / 20.0)


@pytest.mark.parametrize(("method", "problem"), [
    ("plain", ""), ("bandlimit+surrogate", ""), ("mask+bandlimit", ""),
    ("fancy", "unknown part(s) fancy"), ("plain+floor", "plain takes no other part"),
    ("mask+ensemble", "at most one sift"), ("floor+floor", "a part is named twice"),
    ("bandlimit+surrogate+periodic", ""), ("bandlimit+periodic", "periodic exempts windows from the surrogate"),
])
def test_method_names(method: str, problem: str) -> None:
    assert method_problem(method).startswith(problem) if problem else method_problem(method) == ""


def test_bad_method_and_band_name_file_and_field() -> None:
    base = {"channels": [{"name": "a", "role": "r", "rate_hz": 200.0,
                          "source": {"topic": "body_accelerations", "body": "carbody", "axis": "vertical"}}],
            "cdn": {"components": [{"channel": "a"}]}}
    assert parse_config(base, "m.yaml").method == "bandlimit+surrogate+periodic+magnet"  # the calibrated default
    assert parse_config({**base, "method": "bandlimit+surrogate"}, "m.yaml").method == "bandlimit+surrogate"
    with pytest.raises(ConfigError, match=r"m.yaml: method: 'hilbert': unknown part\(s\) hilbert"):
        parse_config({**base, "method": "hilbert"}, "m.yaml")
    with pytest.raises(ConfigError, match=r"m.yaml: dn.surrogate_quantile: must be at most 1, got 95"):
        parse_config({**base, "dn": {"surrogate_quantile": 95}}, "m.yaml")
    bad = {**base, "channels": [{**base["channels"][0], "band_hz": 100.0}]}
    with pytest.raises(ConfigError, match=r"m.yaml: channels\[0\].band_hz: 100.0 is not below the Nyquist"):
        parse_config(bad, "m.yaml")


def test_status_says_why() -> None:
    assert DnResult.invalid("too short: 10 samples < 64").status == TOO_SHORT
    assert signal_dn(np.cos(W * T[:40]), FS).status == TOO_SHORT
    assert signal_dn(np.zeros(T.size), FS).status == BELOW_FLOOR
    clean = signal_dn(np.cos(W * T), FS)
    assert clean.status == VALID and clean.raw == clean.value
    assert describe_result(signal_dn(np.zeros(T.size), FS)).startswith("not available, below floor (flat")
    config = load_config("hs77")
    quiet = {c.name: 1e-6 * np.cos(W * np.arange(config.window_samples) / 1000.0) for c in config.channels}
    update = Monitor(config).push(quiet)[0]
    assert {r.status for r in update.channels.values()} == {BELOW_FLOOR}


@pytest.mark.parametrize("fraction", [0.01, 0.03])
def test_bandlimit_reads_a_noisy_cosine_near_zero(fraction: float) -> None:
    x = noisy(np.cos(W * T), fraction)
    assert plain_dn(x, FS).value > 0.1  # the false alarm: plain DN reads WARNING or above
    assert DnMethod("bandlimit")(x, FS, DnParams(), BAND).value < 0.05


@pytest.mark.parametrize("e", [0.05, 0.1, 0.2])
def test_bandlimit_keeps_the_harmonic_oracles(e: float) -> None:
    x = np.cos(W * T + e * np.sin(2.0 * W * T))
    method = DnMethod("bandlimit")
    assert method(x, FS, DnParams(), BAND).value == pytest.approx(np.sqrt(2.0) * e, rel=0.03)
    assert method(noisy(x, snr(30.0)), FS, DnParams(), BAND).value == pytest.approx(np.sqrt(2.0) * e, rel=0.1)


def test_surrogate_test_finds_a_linear_broadband_response_not_significant() -> None:
    """Gaussian noise through a lightly damped second-order filter (a linear mode): plain DN alarms, the test not."""
    r, theta = 0.97, 2.0 * np.pi * F0 / FS
    x = lfilter([1.0], [1.0, -2.0 * r * np.cos(theta), r * r], np.random.default_rng(3).normal(size=T.size))
    params = DnParams(surrogates=9)
    plain = DnMethod("plain")(x, FS, params)
    tested = DnMethod("surrogate")(x, FS, params)
    assert plain.value > 0.1
    assert tested.status == NOT_SIGNIFICANT and tested.value == 0.0 and tested.raw == plain.value
    assert "not significant" in tested.reason
    assert DnMethod("surrogate")(x, FS, params) == tested  # seeded: the same window, the same verdict


def test_method_parts_switch_their_settings() -> None:
    params = DnParams(band_factor=4.0, amplitude_floor=0.2)
    assert DnMethod("plain").params(params) == dataclasses.replace(params, band_factor=0.0, amplitude_floor=0.0)
    assert DnMethod("bandlimit+floor").params(params) == params


def lightly_damped_mode(seed: int = 3, r: float = 0.97) -> np.ndarray:
    """Gaussian noise through a second-order filter resonant at F0: a linear mode's narrowband random response."""
    theta = 2.0 * np.pi * F0 / FS
    return lfilter([1.0], [1.0, -2.0 * r * np.cos(theta), r * r], np.random.default_rng(seed).normal(size=T.size))


def packaged() -> tuple[DnMethod, DnParams]:
    config = load_config("hs77")
    return DnMethod(config.method), config.dn


def test_periodicity_tells_a_line_spectrum_from_a_narrowband_random_response() -> None:
    oracle = np.cos(W * T + 0.2 * np.sin(2.0 * W * T))
    correlation, period = periodicity(oracle)
    assert correlation > 0.998 and period == pytest.approx(FS / F0, rel=1e-3)
    assert periodicity(noisy(oracle, snr(20.0)))[0] == pytest.approx(1.0 / (1.0 + snr(20.0) ** 2), abs=0.005)
    narrow = [periodicity(lightly_damped_mode(seed, 0.99))[0] for seed in range(5)]  # Q near 50
    assert max(narrow) < 0.9, narrow


def test_periodic_part_is_the_harmonics_without_the_noise() -> None:
    oracle = np.cos(W * T + 0.2 * np.sin(2.0 * W * T))
    x = noisy(oracle, snr(20.0))
    fitted = periodic_part(x, periodicity(x)[1], 0.45)
    assert np.std(fitted - oracle) < 0.1 * np.std(x - oracle)  # the noise is 20 dB down in the fit


@pytest.mark.parametrize("e", [0.05, 0.1, 0.2])
def test_packaged_method_keeps_the_harmonic_oracles(e: float) -> None:
    """Periodic windows keep their DN (a surrogate of a line spectrum has its harmonics: never significant)."""
    method, params = packaged()
    x = np.cos(W * T + e * np.sin(2.0 * W * T))
    clean, noisy30 = method(x, FS, params, BAND), method(noisy(x, snr(30.0)), FS, params, BAND)
    assert clean.value == pytest.approx(np.sqrt(2.0) * e, rel=0.03)  # measured -0.1 %
    assert noisy30.value == pytest.approx(np.sqrt(2.0) * e, rel=0.1)  # measured -2.4 % at most
    assert "periodic" in clean.reason and "periodic" in noisy30.reason


@pytest.mark.parametrize("db", [40.0, 30.0, 26.0, 20.0])
def test_packaged_method_reads_a_noisy_cosine_near_zero(db: float) -> None:
    method, params = packaged()
    x = noisy(np.cos(W * T), snr(db))
    assert DnMethod("bandlimit")(x, FS, params, BAND).value > 0.09 or db > 20.0  # bandlimit alone: 0.10 at 20 dB
    assert method(x, FS, params, BAND).value < 0.05  # measured 0.0005


def test_packaged_method_finds_a_narrowband_random_response_not_significant(monkeypatch) -> None:
    """The rank test stops at the first surrogate reading the window's DN: a random window costs few DNs."""
    method, params = packaged()
    calls = []
    dn = methods.plain_dn
    monkeypatch.setattr(methods, "plain_dn", lambda *a: calls.append(1) or dn(*a))
    x = lightly_damped_mode()
    result = method(x, FS, params, BAND)
    assert result.status == NOT_SIGNIFICANT and result.raw > 0.1, result
    assert params.surrogates == 19 and params.surrogate_quantile == 1.0
    assert 2 <= len(calls) < 1 + params.surrogates, len(calls)


def test_one_default_everywhere(tmp_path: Path) -> None:
    """signal_dn, DnMethod(), MonitorConfig, a file without ``method:`` and the packaged files: the calibrated one."""

    x = noisy(np.cos(W * T), 0.03)
    assert signal_dn(x, FS) == DnMethod()(x, FS, DnParams()) == DnMethod(DEFAULT_METHOD)(x, FS, DnParams())
    assert signal_dn(x, FS).value < 0.05 < 0.1 < plain_dn(x, FS).value  # the plain DN's false alarm is gone
    assert signal_dn(x, FS, method="plain") == plain_dn(x, FS)  # the published definition, by name
    assert {f.name: f.default for f in dataclasses.fields(MonitorConfig)}["method"] == DEFAULT_METHOD
    tree = yaml.safe_load((Path(__file__).parents[1] / "maglev_monitor" / "config" / "hs77.yaml").read_text())
    tree.pop("method", None)
    (tmp_path / "m.yaml").write_text(yaml.safe_dump(tree))
    assert load_config(tmp_path / "m.yaml").method == DEFAULT_METHOD
    assert {load_config(name).method for name in packaged_configs()} == {DEFAULT_METHOD}


@pytest.mark.parametrize("e", [0.05, 0.1, 0.2])
def test_the_default_reads_the_duffing_oracle_at_30_db(e: float) -> None:
    x = noisy(np.cos(W * T + e * np.sin(2.0 * W * T)), snr(30.0))
    assert signal_dn(x, FS).value == pytest.approx(np.sqrt(2.0) * e, rel=0.1)


def test_the_default_reads_a_cosine_at_20_db_near_zero() -> None:
    assert signal_dn(noisy(np.cos(W * T), snr(20.0)), FS).value < 0.05
