"""Rolling monitor: ring buffer, hop count and timestamps, decimation, alarms."""

from __future__ import annotations

import dataclasses
import os
import subprocess
import sys

import numpy as np
import pytest
from scipy.signal import butter, sosfiltfilt

from maglev_monitor.alarm import Level
from maglev_monitor.config import load_config
from maglev_monitor.dn import plain_dn
from maglev_monitor.rolling import CDN_SOURCE, Monitor, RingBuffer, decimate

CONFIG = load_config()
FS = CONFIG.source_rate_hz


def oracle(e: float, seconds: float, f0: float = 3.1, start: float = 0.0) -> np.ndarray:
    t = start + np.arange(round(seconds * FS)) / FS
    w = 2 * np.pi * f0
    return np.cos(w * t + e * np.sin(2 * w * t))


def test_ring_buffer_keeps_latest_in_order() -> None:
    buf = RingBuffer(5)
    assert buf.values().size == 0
    buf.extend([1, 2, 3])
    np.testing.assert_array_equal(buf.values(), [1, 2, 3])
    buf.extend([4, 5, 6, 7])
    np.testing.assert_array_equal(buf.values(), [3, 4, 5, 6, 7])
    buf.extend(np.arange(10, 22))
    np.testing.assert_array_equal(buf.values(), [17, 18, 19, 20, 21])
    assert buf.full and buf.count == 19


def test_one_update_per_hop_with_timestamps() -> None:
    monitor = Monitor(CONFIG, start_time=100.0)
    seconds = 20.0
    data = {c.name: oracle(0.05, seconds, f0=2.0 + i * 0.3) for i, c in
            enumerate(CONFIG.channels)}
    n = data[CONFIG.channels[0].name].size
    updates = []
    for start in range(0, n, 337):  # blocks that do not align with hops
        updates += monitor.push({k: v[start:start + 337] for k, v in data.items()})
    expected = int((seconds - CONFIG.window_s) / CONFIG.hop_s) + 1
    assert len(updates) == expected
    np.testing.assert_allclose([u.time for u in updates],
                               100.0 + CONFIG.window_s + CONFIG.hop_s * np.arange(expected))
    last = updates[-1]
    assert set(last.channels) == {c.name for c in CONFIG.channels}
    for name, dn in last.channels.items():
        assert dn.valid, (name, dn.reason)
        assert dn.value == pytest.approx(np.sqrt(2) * 0.05, rel=0.05), name
    assert last.cdn.valid and last.levels[CDN_SOURCE] is Level.NORMAL


def test_no_update_before_window_is_full() -> None:
    monitor = Monitor(CONFIG)
    block = {c.name: oracle(0.0, CONFIG.window_s - 0.001) for c in CONFIG.channels}
    assert monitor.push(block) == []
    assert len(monitor.push({c.name: [0.0] for c in CONFIG.channels})) == 1


@pytest.mark.parametrize("rate", [50.0, 200.0])
def test_decimation_preserves_in_band_oracle_dn(rate: float) -> None:
    e = 0.1
    x = oracle(e, CONFIG.window_s)
    full = plain_dn(x, FS, CONFIG.dn)
    low = plain_dn(decimate(x, FS, rate), rate, CONFIG.dn)
    assert full.valid and low.valid
    assert low.value == pytest.approx(np.sqrt(2) * e, rel=0.03)
    assert low.value == pytest.approx(full.value, rel=0.01)


def test_cdn_alarm_raised_and_cleared() -> None:
    monitor = Monitor(CONFIG)
    names = [c.name for c in CONFIG.channels]
    events = []
    t = 0.0
    for e, seconds in ((0.03, 9.0), (0.2, 9.0), (0.03, 9.0)):
        block = oracle(e, seconds, start=t)
        t += seconds
        for update in monitor.push(dict.fromkeys(names, block)):
            events += [ev for ev in update.events if ev.source == CDN_SOURCE]
    levels = [(ev.previous, ev.level) for ev in events]
    n, w, c = Level.NORMAL, Level.WARNING, Level.CRITICAL
    assert levels == [(n, w), (w, c), (c, w), (w, n)]
    assert events[1].text.endswith("> 0.2: vibration may be unstable")
    assert [ev.time for ev in events] == sorted(ev.time for ev in events)


def test_missing_channel_reads_invalid_and_cdn_survives() -> None:
    monitor = Monitor(CONFIG)
    absent = CONFIG.cdn.components[0].channel
    block = {c.name: oracle(0.05, CONFIG.window_s) for c in CONFIG.channels
             if c.name != absent}
    (update,) = monitor.push(block)
    assert not update.channels[absent].valid
    assert "non-finite" in update.channels[absent].reason
    assert update.cdn.valid and absent in update.cdn.missing
    assert update.levels[absent] is Level.NORMAL


def test_flat_channels_give_invalid_cdn_not_alarm() -> None:
    monitor = Monitor(CONFIG)
    (update,) = monitor.push({c.name: np.full(CONFIG.window_samples, 9.81)
                              for c in CONFIG.channels})
    assert not update.cdn.valid and update.events == ()
    assert all("flat" in dn.reason for dn in update.channels.values())


def test_bad_blocks_rejected() -> None:
    monitor = Monitor(CONFIG)
    with pytest.raises(ValueError, match="unknown channel"):
        monitor.push({"no_such_channel": [0.0]})
    names = [c.name for c in CONFIG.channels]
    with pytest.raises(ValueError, match="differ in length"):
        monitor.push({names[0]: [0.0], names[1]: [0.0, 1.0]})


def test_custom_window_and_hop() -> None:
    config = dataclasses.replace(CONFIG, window_s=4.0, hop_s=0.5)
    monitor = Monitor(config)
    block = {c.name: oracle(0.0, 6.0) for c in config.channels}
    updates = monitor.push(block)
    assert [u.time for u in updates] == pytest.approx([4.0, 4.5, 5.0, 5.5, 6.0])


def test_channels_analysed_in_worker_processes_read_what_one_process_reads() -> None:
    """workers=2 (the monitor node's default) gives every channel's DN, reason and status unchanged.

    The workers share the surrogate DNs of a window's test too; windows that pass the test and windows
    that fail it (where the sequential test stops early) both read the same.
    """
    config = dataclasses.replace(load_config("hs77"), window_s=4.0, hop_s=2.0)
    names = [c.name for c in config.channels]
    rng = np.random.default_rng(3)
    t = np.arange(round(8.0 * config.source_rate_hz)) / config.source_rate_hz
    block = {name: np.cos(2 * np.pi * (1.3 + k) * t + 0.1 * k * np.sin(4 * np.pi * (1.3 + k) * t))
             + 0.02 * rng.normal(size=t.size) for k, name in enumerate(names[1:])}  # the first one missing
    # surrogate tests: a linear random vibration (fails at its first surrogate), a non-periodic intra-wave
    # modulation (passes all 19)
    block[names[1]] = sosfiltfilt(butter(2, [2.0, 3.0], btype="band", fs=config.source_rate_hz, output="sos"),
                                  rng.normal(size=t.size))
    phase = 2 * np.pi * (2.0 * t + 0.1 * t**2)
    block[names[2]] = np.cos(phase + 0.4 * np.sin(2 * phase))
    single, parallel = Monitor(config), Monitor(config, workers=2)
    try:
        one, two = single.push(block), parallel.push(block)
    finally:
        parallel.close()
    assert len(one) == len(two) == 3
    for a, b in zip(one, two, strict=True):
        assert repr(a.cdn.value) == repr(b.cdn.value) and a.levels == b.levels
        for name in names:
            x, y = a.channels[name], b.channels[name]
            assert repr((x.value, x.valid, x.reason, x.status)) == repr((y.value, y.valid, y.reason, y.status)), name
    assert not two[0].channels[names[0]].valid and any(u.channels[names[1]].valid for u in two)
    tested = [r.reason for u in two for r in u.channels.values() if "surrogate level" in r.reason]
    assert any("not significant" in t for t in tested) and any("not significant" not in t for t in tested), tested
    with pytest.raises(ValueError, match="workers"):
        Monitor(config, workers=0)


def test_workers_run_at_the_lower_priority_asked_for() -> None:
    """``worker_niceness`` is added to each worker's nice value (capped at 19); 20 is refused."""
    monitor = Monitor(CONFIG, workers=2, worker_niceness=3)
    try:
        niceness = {monitor._executor().submit(os.nice, 0).result() for _ in range(4)}
    finally:
        monitor.close()
    assert niceness == {min(os.nice(0) + 3, 19)}
    with pytest.raises(ValueError, match="worker_niceness must be 0 to 19, got 20"):
        Monitor(CONFIG, worker_niceness=20)


def test_a_surrogate_pass_counts_from_the_second_window_in_a_row() -> None:
    """With surrogate_persist 2 a channel's first passing window reads 0 (not significant, with the reason);
    the next passing one reads its DN; a failed or invalid window starts the count again."""
    from maglev_monitor.dn import NOT_SIGNIFICANT, VALID, DnResult

    config = dataclasses.replace(CONFIG, window_s=2.0, hop_s=1.0,
                                 dn=dataclasses.replace(CONFIG.dn, surrogate_persist=2))
    monitor = Monitor(config)
    verdicts = iter([True, True, False, True, True, True])  # per update, the same for every channel

    def method(x, fs, params, band_hz=0.0):
        return DnResult(0.3, True, "surrogate level 0.2", significant=next(verdicts_per_update), raw=0.3)

    names = [c.name for c in config.channels]
    monitor.method = method
    values = []
    for verdict in verdicts:
        verdicts_per_update = iter([verdict] * len(names))
        (update,) = monitor.push(dict.fromkeys(names, oracle(0.05, config.window_s if not values else 1.0)))
        dn = update.channels[names[0]]
        values.append((dn.value, dn.status))
    assert values == [(0.0, NOT_SIGNIFICANT), (0.3, VALID), (0.3, VALID), (0.0, NOT_SIGNIFICANT), (0.3, VALID),
                      (0.3, VALID)]
    assert load_config("hs77").dn.surrogate_persist == 2 == load_config("ls20").dn.surrogate_persist


PRELOAD_CHECK = """
import multiprocessing, sys
from concurrent.futures import ProcessPoolExecutor
from maglev_monitor import rolling

def state():
    from maglev_monitor import kernels
    return rolling.WORKER_PRELOAD in sys.modules, len(kernels.refined_extrema.signatures)

if __name__ == "__main__":
    rolling.prepare_workers()
    with ProcessPoolExecutor(1, mp_context=multiprocessing.get_context("forkserver")) as pool:
        print(*pool.submit(state).result())
"""


def test_prepared_workers_start_with_the_dn_code_and_its_compiled_loops_loaded(tmp_path) -> None:
    """A worker forked after ``prepare_workers`` has the preload imported and the loops compiled before its
    first job (a fresh interpreter: a forkserver already running would be used as it is)."""
    script = tmp_path / "check.py"
    script.write_text(PRELOAD_CHECK)
    pace = float(os.environ.get("MAGLEV_TEST_PACE", "1"))
    done = subprocess.run([sys.executable, str(script)], capture_output=True, text=True, timeout=300 * pace,
                          env={**os.environ, "PYTHONPATH": os.pathsep.join(sys.path)})
    assert done.returncode == 0, done.stderr
    imported, compiled = done.stdout.split()
    assert imported == "True" and int(compiled) >= 1
