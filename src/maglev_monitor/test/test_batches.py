"""Batched vibration messages read exactly as one message per step."""

from __future__ import annotations

from types import SimpleNamespace

import numpy as np
import pytest

from maglev_monitor.config import load_config, with_timing
from maglev_monitor.messages import ACCELERATIONS, FORCES, feed, layout_of
from maglev_monitor.sources import SourceError
from maglev_monitor.stream import StreamMonitor
from maglev_sim.runner import run
from maglev_sim.scenario import load_scenario
from maglev_sim.simulation import Simulation
from maglev_sim.simulator_node import layout_message
from maglev_sim.vehicle import body_kind

PERIOD = 1e-3


def header(step: int) -> SimpleNamespace:
    nanoseconds = int(round(step * PERIOD * 1e9))
    return SimpleNamespace(stamp=SimpleNamespace(sec=nanoseconds // 10**9, nanosec=nanoseconds % 10**9))


def messages(series: dict, names: list[str], batch: int) -> list[tuple[str, SimpleNamespace]]:
    """The run as the simulator sends it with ``batch`` steps per message (the last one partial)."""
    kinds, ids = [body_kind(n) for n in names], np.arange(series["force"].shape[1], dtype=np.uint16)
    out = []
    steps = len(series["time"])
    for first in range(0, steps, batch):
        last = min(steps, first + batch)
        common = {"header": header(first), "step": first, "sample_count": last - first, "sample_period": PERIOD}
        out.append((ACCELERATIONS, SimpleNamespace(**common, body_names=names, body_kinds=kinds,
                                                   vertical=series["body_accel_z"][first:last].ravel(),
                                                   lateral=series["body_accel_y"][first:last].ravel())))
        out.append((FORCES, SimpleNamespace(**common, control_point_ids=ids,
                                            force=series["force"][first:last].ravel())))
    return out


@pytest.fixture(scope="module")
def recorded():
    scenario = load_scenario("hs77_harmonic_600kmh").with_duration(6.003)  # ends in a partial batch
    result = run(scenario)
    return scenario, result


def test_batched_messages_give_the_updates_of_single_ones(recorded) -> None:
    scenario, result = recorded
    layout = layout_of(layout_message(scenario, Simulation(scenario.model, scenario)))
    config = with_timing(load_config("hs77"), 2.0, 1.0)
    updates = {}
    for batch in (1, 10):
        stream = StreamMonitor(config, layout)
        updates[batch] = [u for kind, message in messages(result.series, result.bodies, batch)
                          for u in feed(stream, kind, message)]
    assert len(updates[1]) == 5
    assert [(u.step, u.stamp_ns, repr(u.update.cdn), repr(u.update.channels)) for u in updates[10]] == \
        [(u.step, u.stamp_ns, repr(u.update.cdn), repr(u.update.channels)) for u in updates[1]]  # repr: NaN reads equal


def test_a_batch_whose_values_do_not_fill_its_rows_is_refused(recorded) -> None:
    scenario, result = recorded
    layout = layout_of(layout_message(scenario, Simulation(scenario.model, scenario)))
    stream = StreamMonitor(with_timing(load_config("hs77"), 2.0, 1.0), layout)
    kind, message = messages(result.series, result.bodies, 10)[1]
    message.force = message.force[:-1]
    with pytest.raises(SourceError, match="not a multiple"):
        feed(stream, kind, message)
