"""System tests of the guideway node: the flexible guideway stepped in its own process.

The simulator (``guideway_node:=true``) sends each period's rail loads to the
``guideway`` node and waits for its deflections as it waits for the
voltages; the run must equal the staggered in-process run bit for bit, the
node's mid-span topic must carry one message per step (into a bag as well),
and a silent guideway node must end the run with an error that names it.
"""

from __future__ import annotations

import re
import signal
from pathlib import Path

import numpy as np
import pytest
from ament_index_python.packages import get_package_prefix
from network import containers, matched, simulator_command
from pace import scaled
from rosgraph_msgs.msg import Clock
from rosnode import RosTestNode
from rosproc import RosProcess, run_to_end, wait_until

from maglev_bag import BagReader
from maglev_bag.mcapfile import ScanResult, scan
from maglev_common import topics
from maglev_common.cdr import codec
from maglev_common.qos import EVENT_LOG, MONITORING, VIBRATION
from maglev_monitor.guideway_figure import plot_guideway, span_series
from maglev_msgs.msg import GuidewaySpans, SimulationEvent
from maglev_sim.runner import run
from maglev_sim.scenario import load_scenario

pytestmark = pytest.mark.system

SCENARIO = "ls20_girder_80kmh"  # ls20 on seed 001's girders, the German high spectrum
DURATION = 1.0  # s: the vehicle's front crosses onto the second span at about 0.4 s
STEPS = round(DURATION / 1e-3)
SPANS_PERIOD = 10  # the guideway node's default: a GuidewaySpans message every 10 steps
SPAN_STEPS = list(range(0, STEPS, SPANS_PERIOD))
COMPARED = ("gap", "gap_rate", "current", "accel", "voltage", "force", "body_accel_z", "body_accel_y")


def guideway_command(duration: float, executable: bool = False) -> list[str]:
    """The guideway node for ``SCENARIO`` (the node executable itself, so its PID is the node's)."""
    front = ([str(Path(get_package_prefix("maglev_sim")) / "lib" / "maglev_sim" / "guideway")] if executable
             else ["ros2", "run", "maglev_sim", "guideway"])
    return [*front, "--ros-args", "-p", f"scenario:={SCENARIO}", "-p", f"duration:={duration}"]


def recorded_span_steps(bag: Path) -> list[int]:
    """Steps of the spans messages the recorder has flushed so far (the bag may still be open)."""
    files = sorted(bag.glob("*_0.mcap"))
    if not files:
        return []
    scanned = ScanResult(files[0])
    return [codec(GuidewaySpans).decode(message.data).step for channel, message in scan(files[0], scanned, recover=True)
            if channel.topic == topics.GUIDEWAY_SPANS]


@pytest.mark.quick
def test_network_with_the_guideway_node_equals_the_staggered_in_process_run(start, ros: RosTestNode,
                                                                            tmp_path: Path) -> None:
    bag, record = tmp_path / "bag", tmp_path / "run.npz"
    recorder = start("ros2", "bag", "record", topics.GUIDEWAY_SPANS, topics.GUIDEWAY_DEFLECTION, "-o", str(bag))
    guideway = start(*guideway_command(DURATION))
    spans = ros.listen(GuidewaySpans, topics.GUIDEWAY_SPANS, VIBRATION)
    guideway.wait_for_line(r"waiting for /maglev/guideway/load")
    matched(ros, topics.GUIDEWAY_SPANS)
    recorder.wait_for_line(rf"Matched \d+ publisher\(s\) on topic '{re.escape(topics.GUIDEWAY_SPANS)}'")
    simulator = start(*simulator_command(SCENARIO, DURATION, f"record_path:={record}", "guideway_node:=true"))
    simulator.wait_for_line(r"stepped by the guideway node")
    containers(start, 1)
    assert simulator.wait(timeout=180) == 0, simulator.output
    wait_until(lambda: len(spans.snapshot()) >= len(SPAN_STEPS) and len(recorded_span_steps(bag)) >= len(SPAN_STEPS),
               timeout=30, interval=0.2, message=f"{len(SPAN_STEPS)} spans messages at the test node and in the bag")
    assert recorder.stop(signal.SIGINT) == 0, recorder.output
    assert guideway.stop() == 0, guideway.output
    assert f"{STEPS} steps integrated, 0 requests refused" in guideway.output

    distributed = np.load(record)
    expected = run(load_scenario(SCENARIO).with_duration(DURATION), mode="stepwise").series
    assert len(distributed["time"]) == STEPS
    for key in COMPARED:
        np.testing.assert_array_equal(distributed[key], expected[key][:STEPS], err_msg=key)

    received = spans.snapshot()
    assert [m.step for m in received] == SPAN_STEPS
    assert list(received[0].span_index) == [0] and list(received[-1].span_index) == [0, 1]  # it rolls onto span 1
    assert received[0].deflection[0] > 1e-4  # the static mid-span deflection under the vehicle
    assert all(np.isfinite(m.acceleration).all() for m in received)
    in_bag = [message for message in BagReader(bag).messages([topics.GUIDEWAY_SPANS])]
    assert [codec(GuidewaySpans).decode(m.data).step for m in in_bag] == SPAN_STEPS
    assert BagReader(bag).topics[topics.GUIDEWAY_SPANS].type == "maglev_msgs/msg/GuidewaySpans"
    series = span_series(bag)  # what analyze plots as guideway.png
    assert sorted(series) == [0, 1] and len(series[0][0]) == len(SPAN_STEPS)
    assert np.array_equal(series[0][1], [m.deflection[0] for m in received])
    assert plot_guideway(bag, tmp_path).name == "guideway.png" and (tmp_path / "guideway.png").stat().st_size > 0


def test_a_killed_guideway_node_ends_the_run_with_an_error_that_names_it(start, ros_over_udp: RosTestNode) -> None:
    """Over UDP (``ros_over_udp``): the timeout is under test here, not Fast DDS's shared memory."""
    ros = ros_over_udp
    timeout, duration = scaled(0.5), 60.0
    events = ros.listen(SimulationEvent, topics.EVENTS, EVENT_LOG)
    clock = ros.listen(Clock, topics.CLOCK, MONITORING)
    guideway = RosProcess(guideway_command(duration, executable=True))
    try:
        simulator = start(*simulator_command(SCENARIO, duration, "guideway_node:=true",
                                             f"controller_timeout:={timeout}"))
        matched(ros, topics.EVENTS)
        containers(start, 1)
        clock.wait_for(lambda m: m.clock.sec >= 1, timeout=60)
        guideway.popen.send_signal(signal.SIGKILL)
        guideway.wait(timeout=10)
        assert simulator.wait(timeout=60) == 1, simulator.output
        event = events.wait_for(lambda e: e.kind == SimulationEvent.GUIDEWAY_TIMEOUT, timeout=20)
        assert "guideway node did not answer step" in event.text and "no standby for the guideway" in event.text
        waited = float(event.text.split(" for ")[1].split(" s")[0])
        assert timeout <= waited < timeout + scaled(0.5)
        assert "ended by guideway timeout" in simulator.output
        assert not any(e.kind == SimulationEvent.CONTROLLER_TIMEOUT for e in events.snapshot())
    finally:
        guideway.stop()


def test_guideway_node_without_a_flexible_guideway_is_a_clear_start_up_error() -> None:
    code, output = run_to_end("ros2", "run", "maglev_sim", "simulator", "--ros-args", "-p",
                              "scenario:=ls20_german_high_80kmh", "-p", "guideway_node:=true")
    assert code == 2 and "guideway_node" in output and "staggered" in output and "Traceback" not in output, output
    code, output = run_to_end("ros2", "run", "maglev_sim", "guideway", "--ros-args", "-p",
                              "scenario:=ls20_german_high_80kmh")
    assert code == 2 and "no flexible guideway" in output and "Traceback" not in output, output


def test_the_guideway_network_launch_runs_to_the_end_and_stops_every_node(start) -> None:
    launch = start("ros2", "launch", "maglev_bringup", "guideway_network.launch.yaml", f"scenario:={SCENARIO}",
                   "duration:=0.3")
    assert launch.wait(timeout=120) == 0, launch.output
    assert "stepped by the guideway node" in launch.output and "duration reached: 300 steps" in launch.output
    assert "300 steps integrated, 0 requests refused" in launch.output
    assert launch.output.count("process has finished cleanly") == 3, launch.output


def test_one_guideway_node_serves_two_runs_each_equal_to_the_in_process_run(start, tmp_path: Path) -> None:
    """A second simulator's step 0 starts the rail from its static state again."""
    duration, steps = 0.3, 300
    guideway = start(*guideway_command(duration))
    expected = run(load_scenario(SCENARIO).with_duration(duration), mode="stepwise").series
    for attempt in range(2):
        record = tmp_path / f"run{attempt}.npz"
        simulator = start(*simulator_command(SCENARIO, duration, f"record_path:={record}", "guideway_node:=true"))
        (container,) = containers(start, 1)  # a fresh one: the controllers' integrators start again too
        assert simulator.wait(timeout=120) == 0, simulator.output
        assert container.stop() == 0
        np.testing.assert_array_equal(np.load(record)["gap"], expected["gap"][:steps], err_msg=f"run {attempt}")
    guideway.wait_for_line(r"a new run starts \(the last one ended after 300 steps\)")
