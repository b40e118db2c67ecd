"""No false alarm on linear random responses: in-process runs on the German spectra, the linearised twin, sensor noise.

The packaged vehicles' responses to a random guideway are random, not
nonlinear; the plain DN reads their windows at CDN 0.25-0.3 (CRITICAL) even
without noise.  The packaged method (``bandlimit+surrogate+periodic``: a
rank test against phase-randomised surrogates for windows that do not
repeat) must keep every window below WARNING, with white noise of up to 5 %
of each channel's RMS.  On the linearised twin (scenario ``model:
linearised``) whatever the monitor reports is by definition a false alarm.
Over the study's harmonic wavelength family (1 mm, 10-200 m at 600 km/h)
neither the twin nor the nearly linear nonlinear model may alarm either.
hs77 runs at 300 km/h on German low and 200 km/h on German high (it loses
levitation in-process from 450 and 300 km/h); the bench
(``bench/bench_dn_methods.py``) covers three speeds per spectrum.
"""

from __future__ import annotations

import dataclasses
from functools import cache

import numpy as np
import pytest

from maglev_monitor.config import load_config
from maglev_monitor.rolling import Monitor

METHOD = "bandlimit+surrogate+periodic"  #: the packaged method's DN part (the magnet part: test_calibration.py)
#: name -> scenario mapping (maglev_sim.scenario); the monitor configuration is the vehicle's packaged one.
CASES = {
    "ls20 German low 80 km/h": {"vehicle": "ls20", "speed_kmh": 80.0, "track": [("vertical", 1), ("lateral", 2)]},
    "hs77 German low 300 km/h": {"vehicle": "hs77", "speed_kmh": 300.0, "track": [("vertical", 1)]},
    "hs77 German high 200 km/h": {"vehicle": "hs77", "speed_kmh": 200.0, "track": [("vertical", 1)],
                                  "level": "high"},
    "ls20 twin, German low 80 km/h": {"vehicle": "ls20", "speed_kmh": 80.0, "model": "linearised",
                                      "track": [("vertical", 1), ("lateral", 2)]},
    "hs77 twin, German low 300 km/h": {"vehicle": "hs77", "speed_kmh": 300.0, "model": "linearised",
                                       "track": [("vertical", 1)]},
}
NOISE = (0.0, 0.05)  #: white noise, fraction of each channel's RMS


@cache
def channels(case: str) -> dict[str, np.ndarray]:
    from maglev_monitor.sweep import channel_series
    from maglev_sim.runner import run
    from maglev_sim.scenario import parse_scenario

    spec = CASES[case]
    track = [{"type": "german_spectrum", "level": spec.get("level", "low"), "direction": d, "seed": s,
              "rails": "identical"} for d, s in spec["track"]]
    scenario = parse_scenario({"vehicle": spec["vehicle"], "speed_kmh": spec["speed_kmh"], "duration": 12.0,
                               "model": spec.get("model", "nonlinear"), "track": {"components": track},
                               "output": {"plots": False}}, case)
    result = run(scenario)
    assert not result.events, result.events
    return channel_series(load_config(spec["vehicle"]), result)


def monitor(vehicle: str, method: str) -> Monitor:
    config = load_config(vehicle)  # channel bands as packaged
    return Monitor(dataclasses.replace(config, method=method, hop_s=4.0))


@pytest.mark.slow
@pytest.mark.parametrize("noise", NOISE)
@pytest.mark.parametrize("case", list(CASES))
def test_no_window_reaches_warning(case: str, noise: float) -> None:
    series = with_noise(channels(case), noise)
    vehicle = CASES[case]["vehicle"]
    plain = [u.cdn.value for u in monitor(vehicle, "plain").push(series)]
    tested = monitor(vehicle, METHOD).push(series)
    cdns = [u.cdn.value for u in tested]
    print(f"{case}, noise {noise:.0%}: {len(cdns)} windows, largest CDN {max(cdns):.3f} (plain {max(plain):.3f})")
    assert max(plain) > 0.15  # the false alarm this guards against
    assert len(cdns) == 2 and all(u.cdn.valid for u in tested)
    assert max(cdns) <= 0.1, [(u.time, {k: (r.raw, r.status) for k, r in u.channels.items()}) for u in tested]


def with_noise(series: dict[str, np.ndarray], noise: float) -> dict[str, np.ndarray]:
    """Each channel plus white noise of ``noise`` times its RMS (seeded: the same on every run)."""
    rng = np.random.default_rng(11)
    return {k: v + rng.normal(0.0, noise * np.std(v), v.size) for k, v in series.items()}


@cache
def harmonic_series(wavelength: float, amplitude: float, model: str = "nonlinear", magnet_type: str = "ems",
                    window: float = 4.0) -> tuple[object, dict[str, np.ndarray]]:
    """(monitor config, channels) of an hs77 run at 600 km/h over a vertical harmonic: two windows, hop a quarter."""
    from maglev_monitor.config import with_timing
    from maglev_monitor.sweep import channel_series
    from maglev_sim.runner import run
    from maglev_sim.scenario import parse_scenario

    track = {"type": "harmonic", "direction": "vertical", "wavelength": wavelength, "amplitude": amplitude}
    result = run(parse_scenario({"vehicle": "hs77", "speed_kmh": 600.0, "duration": 1.25 * window, "model": model,
                                 "magnet_type": magnet_type, "track": {"components": [track]},
                                 "output": {"plots": False}}, "harmonic"))
    assert not result.events, result.events
    config = with_timing(load_config("hs77"), window, window / 4.0)
    return config, channel_series(config, result)


@cache
def harmonic_cdns(wavelength: float, amplitude: float, model: str = "nonlinear", method: str = METHOD,
                  magnet_type: str = "ems", window: float = 4.0, noise: float = 0.0) -> list[float]:
    """CDN of each window of :func:`harmonic_series`, read with ``method``, with ``noise`` added."""
    config, series = harmonic_series(wavelength, amplitude, model, magnet_type, window)
    monitor = Monitor(dataclasses.replace(config, method=method))
    return [u.cdn.value for u in monitor.push(with_noise(series, noise))]


#: the study's wavelength family (1 mm at 600 km/h, 10-200 m: excitation 16.7 Hz down to 0.83 Hz)
PAPER_WAVELENGTHS = (10.0, 20.0, 50.0, 100.0, 200.0)


@pytest.mark.slow
@pytest.mark.parametrize("noise", NOISE)
@pytest.mark.parametrize("model", ["nonlinear", "linearised"])
@pytest.mark.parametrize("wavelength", PAPER_WAVELENGTHS)
def test_no_window_reaches_warning_over_the_studys_harmonic_irregularities(wavelength: float, model: str,
                                                                             noise: float) -> None:
    """1 mm harmonics over the study's wavelengths, 8 s windows: the twin is linear by construction, and the
    nonlinear model's response at 1 mm is nearly linear (its magnets follow the rail); neither may alarm."""
    cdns = harmonic_cdns(wavelength, 0.001, model, window=8.0, noise=noise)
    print(f"{wavelength:g} m, {model}, noise {noise:.0%}: {len(cdns)} windows, largest CDN {max(cdns):.3f}")
    assert len(cdns) == 2 and max(cdns) <= 0.1, cdns
    if noise and wavelength >= 50.0:  # the false alarm this guards against: plain reads 0.14-0.40 here
        assert max(harmonic_cdns(wavelength, 0.001, model, "plain", window=8.0, noise=noise)) > 0.1


@pytest.mark.slow
def test_run_in_alarm_is_linear_and_a_nonlinear_response_still_reads() -> None:
    """The monitor system test's run-in over 140 m / 5 mm reads the same on the linearised twin: not raised.

    Its CDN (0.25, CRITICAL with the band-limited DN) is the run-in transient of the carbody and bogie
    modes mixed with the forced response, which a linear vehicle has too.  The short-wave response
    of ems_pm magnets over 20 m / 5 mm (the sweep's amplitude family) is nonlinear: the twin reads 0.
    """
    assert load_config("hs77").method == f"{METHOD}+magnet"  # the DN part of the packaged method
    linear_view = harmonic_cdns(140.0, 0.005, method="bandlimit")
    twin_view = harmonic_cdns(140.0, 0.005, "linearised", "bandlimit")
    assert linear_view[0] > 0.2 and abs(twin_view[0] - linear_view[0]) < 0.02, (linear_view, twin_view)
    strong, strong_twin = harmonic_cdns(140.0, 0.005), harmonic_cdns(140.0, 0.005, "linearised")
    assert max(strong + strong_twin) < 0.1, (strong, strong_twin)  # measured 0.0, 0.004 on both
    assert max(harmonic_cdns(20.0, 0.001)) < 0.05  # measured 0.012, 0.006 with bandlimit
    short = harmonic_cdns(20.0, 0.005, magnet_type="ems_pm", window=8.0)
    short_twin = harmonic_cdns(20.0, 0.005, "linearised", magnet_type="ems_pm", window=8.0)
    assert min(short) > 0.03 and max(short_twin) < 0.01, (short, short_twin)  # measured 0.046, 0.05 and 0, 0
