"""Channel sources bound to the real vehicle layouts; step-ordered stream joining."""

from __future__ import annotations

import dataclasses
import random

import numpy as np
import pytest

from maglev_monitor.config import load_config, with_timing
from maglev_monitor.rolling import Monitor
from maglev_monitor.sources import (
    ControlPointInfo,
    Layout,
    SourceError,
    bind_accelerations,
    bind_forces,
    read_accelerations,
    read_forces,
)
from maglev_monitor.stream import StreamMonitor
from maglev_sim.scenario import load_scenario
from maglev_sim.simulation import Simulation

BODY_KINDS = {"carbody": "carbody", "bogie": "bogie", "smag": "suspension_magnet", "gmag": "guide_magnet",
              "mod": "module"}


def vehicle(scenario: str) -> tuple[Layout, list[str], list[str]]:
    """Layout, body names and body kinds of a packaged vehicle, as the simulator publishes them."""
    s = load_scenario(scenario)
    sim = Simulation(s.model, s)
    points = tuple(ControlPointInfo(c.id, c.name, c.kind, c.body) for c in sim.layout)
    names = [b.name for b in s.model.bodies]
    kinds = [next(v for k, v in BODY_KINDS.items() if n.startswith(k)) for n in names]
    return Layout(s.model.name, sim.control_period, points), names, kinds


HS77 = vehicle("hs77_smooth")
CONFIG = with_timing(load_config("hs77"), 2.0, 0.5)
FS = CONFIG.source_rate_hz


@pytest.mark.parametrize("scenario, config", [("hs77_smooth", "hs77"), ("ls20_german_high_80kmh", "ls20")])
def test_packaged_configs_bind_to_their_vehicle(scenario: str, config: str) -> None:
    layout, names, kinds = vehicle(scenario)
    cfg = load_config(config)
    bound = bind_accelerations(cfg, names, kinds) + bind_forces(cfg, layout, [c.id for c in layout.control_points])
    assert sorted(b.channel for b in bound) == sorted(c.name for c in cfg.channels)
    assert all(len(b.columns) == 1 for b in bound)
    StreamMonitor(cfg, layout)  # vehicle and rate agree


def test_unknown_names_are_errors_naming_the_channel() -> None:
    layout, names, kinds = HS77
    channel = CONFIG.channels[1]
    bad = dataclasses.replace(channel, source=dataclasses.replace(channel.source, name="bogie9"))
    config = dataclasses.replace(CONFIG, channels=(CONFIG.channels[0], bad, *CONFIG.channels[2:]))
    with pytest.raises(SourceError, match=r"channel 'bogie_vertical_accel' .*no body 'bogie9'"):
        bind_accelerations(config, names, kinds)
    with pytest.raises(SourceError, match="configuration is for vehicle 'hs77', the layout is vehicle 'ls20'"):
        StreamMonitor(CONFIG, dataclasses.replace(layout, vehicle="ls20"))


def test_kind_selection_reduces_over_bodies() -> None:
    layout, names, kinds = HS77
    channel = CONFIG.channels[1]
    source = dataclasses.replace(channel.source, select="kind", name="bogie", reduce="mean")
    config = dataclasses.replace(CONFIG, channels=(dataclasses.replace(channel, source=source),))
    (binding,) = bind_accelerations(config, names, kinds)
    assert [names[i] for i in binding.columns] == ["bogie1", "bogie2", "bogie3", "bogie4"]
    rows = np.arange(2 * len(names), dtype=float).reshape(2, -1)
    np.testing.assert_allclose(binding.read(rows), rows[:, 1:5].mean(axis=1))


def synthetic_messages(seconds: float, seed: int = 0) -> list[tuple[str, tuple]]:
    """Per step an acceleration and a force message with modulated oscillations."""
    layout, names, kinds = HS77
    rng = np.random.default_rng(seed)
    n = round(seconds * FS)
    t = np.arange(n) / FS
    freq = rng.uniform(2.0, 6.0, size=len(names) * 2 + len(layout.control_points))
    phase = 2 * np.pi * freq[None, :] * t[:, None]
    values = np.cos(phase + 0.08 * np.sin(2 * phase)) + 0.01 * rng.standard_normal(phase.shape)
    nb = len(names)
    ids = [c.id for c in layout.control_points]
    messages = []
    for k in range(n):
        stamp = k * 1_000_000
        messages.append(("a", (k, stamp, names, kinds, values[k, :nb], values[k, nb:2 * nb])))
        messages.append(("f", (k, stamp, ids, 1e4 + 100 * values[k, 2 * nb:])))
    return messages


def feed(messages: list[tuple[str, tuple]], max_gap_fill: int = 5) -> list:
    stream = StreamMonitor(CONFIG, HS77[0], max_gap_fill)
    updates = []
    for topic, args in messages:
        updates += stream.accelerations(*args) if topic == "a" else stream.forces(*args)
    return updates, stream


def summary(updates: list) -> list[tuple]:
    return [(u.stamp_ns, u.step, u.update.cdn.value, tuple(r.value if r.valid else None
                                                           for r in u.update.channels.values()))
            for u in updates]


MESSAGES = synthetic_messages(4.0)


def test_result_depends_on_contents_not_interleaving_or_duplicates() -> None:
    reference, _ = feed(MESSAGES)
    assert [u.stamp_ns for u in reference] == [1_999_000_000, 2_499_000_000, 2_999_000_000, 3_499_000_000,
                                               3_999_000_000]
    shuffled = list(MESSAGES)
    accel = [m for m in shuffled if m[0] == "a"]
    force = [m for m in shuffled if m[0] == "f"]
    rng = random.Random(1)
    mixed, i, j = [], 0, 0  # random interleaving of the two in-order streams, plus re-sent frames
    while i < len(accel) or j < len(force):
        take_accel = j >= len(force) or (i < len(accel) and rng.random() < 0.5)
        source, index = (accel, i) if take_accel else (force, j)
        mixed.append(source[index])
        if rng.random() < 0.05:
            mixed.append(source[index])
        i, j = (i + 1, j) if take_accel else (i, j + 1)
    again, stream = feed(mixed)
    assert summary(again) == summary(reference)
    assert stream.counters.duplicates > 0 and stream.counters.lost == 0


def test_stream_equals_monitor_on_the_channel_arrays() -> None:
    updates, _ = feed(MESSAGES)
    _, names, kinds = HS77
    arrays = {"a": [], "f": []}
    for topic, args in MESSAGES:
        arrays[topic].append(args)
    vertical = np.array([a[4] for a in arrays["a"]])
    lateral = np.array([a[5] for a in arrays["a"]])
    force = np.array([f[3] for f in arrays["f"]])
    layout = HS77[0]
    channels = {**read_accelerations(bind_accelerations(CONFIG, names, kinds), vertical, lateral),
                **read_forces(bind_forces(CONFIG, layout, arrays["f"][0][2]), force)}
    direct = Monitor(CONFIG).push(channels)
    assert [u.update.cdn.value for u in updates] == [d.cdn.value for d in direct]


def test_short_gap_interpolated_long_gap_reads_invalid_then_recovers() -> None:
    short = [m for m in MESSAGES if not (m[0] == "f" and 1200 <= m[1][0] < 1203)]
    updates, stream = feed(short)
    assert stream.counters.lost == 3 and stream.counters.interpolated == 3
    assert all(u.update.cdn.valid for u in updates)
    # 100 lost steps on both topics: the windows holding the hole are invalid, later ones valid again
    long = [m for m in synthetic_messages(6.0) if not 1200 <= m[1][0] < 1300]
    updates, stream = feed(long)
    assert stream.counters.lost == 100 and stream.counters.interpolated == 0
    ends = {u.step: u.update for u in updates}
    assert not any(ends[s].channels["carbody_vertical_accel"].valid for s in (1999, 2499, 2999))
    assert ends[3499].cdn.valid and ends[5999].cdn.valid
    assert [u.stamp_ns for u in updates] == [(s * 1_000_000) for s in sorted(ends)]


def test_a_monitor_that_joins_late_keeps_the_full_runs_hops_value_for_value() -> None:
    """Steps 0-729 never arrived: hops wait for the next boundary (step 1000, hop 500) and then equal the full run's."""
    reference, _ = feed(MESSAGES)
    late, stream = feed([m for m in MESSAGES if m[1][0] >= 730])
    assert stream.first[0] == 1000 and stream.counters.skipped == 270
    assert [u.step for u in late] == [2999, 3499, 3999]
    assert summary(late) == summary(reference)[-3:]
