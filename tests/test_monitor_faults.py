"""System tests of the monitor node over DDS, each with a network of its own.

Apart from the module of the long runs (``test_monitor.py``), whose monitor
stays up for its tests: a simulator started there would be heard by it.
"""

from __future__ import annotations

from collections.abc import Iterator
from pathlib import Path

import pytest
import yaml
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus
from monitoring import CRITICAL, DURATION, harmonic_scenario, monitor_command, stamp_of
from network import matched, simulator_command
from rclpy.serialization import serialize_message
from rosnode import RosTestNode
from rosproc import wait_until

from maglev_common import topics
from maglev_common.qos import EVENT_LOG, LATCHED, MONITORING, VIBRATION
from maglev_msgs.msg import BodyAccelerations, CdnAlarm, ControlPoint, SimulationEvent, VehicleLayout

pytestmark = pytest.mark.system


@pytest.fixture
def listener() -> Iterator[RosTestNode]:
    node = RosTestNode("monitor_test_publisher")
    yield node
    node.close()


def test_channel_missing_from_the_vehicle_stops_with_its_name(start, listener, tmp_path: Path) -> None:
    config = yaml.safe_load((Path(__file__).parents[1] / "src" / "maglev_monitor" / "maglev_monitor" / "config"
                             / "hs77.yaml").read_text())
    config["channels"][1]["source"]["body"] = "bogie9"
    path = tmp_path / "bad.yaml"
    path.write_text(yaml.safe_dump(config))
    monitor = start(*monitor_command(f"config:={path}"))
    monitor.wait_for_line("monitor ready")
    layout = listener.node.create_publisher(VehicleLayout, topics.LAYOUT, LATCHED)
    layout.publish(VehicleLayout(vehicle="hs77", control_period=0.001, control_points=[
        ControlPoint(id=0, name="cp00_smag1L_front", kind=ControlPoint.KIND_LEVITATION, body="smag1L")]))
    bodies = listener.node.create_publisher(BodyAccelerations, topics.BODY_ACCELERATIONS, VIBRATION)
    message = BodyAccelerations(step=0, body_names=["carbody", "bogie1"], body_kinds=["carbody", "bogie"],
                                vertical=[0.0, 0.0], lateral=[0.0, 0.0])

    def publish_until_exit() -> bool:  # repeat: the monitor subscribes only once it has seen this publisher
        bodies.publish(message)
        return monitor.popen.poll() is not None

    wait_until(publish_until_exit, timeout=30, interval=0.2, message="monitor exit")
    assert monitor.wait(timeout=10) == 2
    assert "channel 'bogie_vertical_accel' (body_accelerations vertical of body 'bogie9'): no body 'bogie9'" \
        in monitor.output


def test_vibration_message_that_does_not_decode_stops_the_monitor_saying_so(start, listener) -> None:
    """The monitor reads the vibration bytes itself: bytes of another layout are an error, never a guess."""
    monitor = start(*monitor_command())
    monitor.wait_for_line("monitor ready")
    layout = listener.node.create_publisher(VehicleLayout, topics.LAYOUT, LATCHED)
    layout.publish(VehicleLayout(vehicle="hs77", control_period=0.001, control_points=[
        ControlPoint(id=0, name="cp00_smag1L_front", kind=ControlPoint.KIND_LEVITATION, body="smag1L")]))
    bodies = listener.node.create_publisher(BodyAccelerations, topics.BODY_ACCELERATIONS, VIBRATION)
    whole = serialize_message(BodyAccelerations(step=0, body_names=["carbody"], body_kinds=["carbody"],
                                                vertical=[0.0], lateral=[0.0]))

    def publish_until_exit() -> bool:  # repeat: the monitor subscribes only once it has seen this publisher
        bodies.publish(whole[:len(whole) // 2])
        return monitor.popen.poll() is not None

    wait_until(publish_until_exit, timeout=30, interval=0.2, message="monitor exit")
    assert monitor.wait(timeout=10) == 2
    assert "cannot monitor: a BodyAccelerations message that does not decode" in monitor.output, monitor.output


def test_gap_margin_is_critical_on_the_alarm_topic_before_levitation_is_lost(start, listener, tmp_path: Path) -> None:
    """10 m / 2 mm at 600 km/h lifts a magnet off at 0.40 s, long before a CDN window is full.

    The monitor raises the gap margin from the gaps in the batched force messages: over DDS it raises
    exactly the level changes of the in-process run (lockstep is bit-identical), CRITICAL 21 ms before.
    """
    from maglev_monitor.config import load_config
    from maglev_monitor.sweep import run_gap_alarms
    from maglev_sim.runner import run
    from maglev_sim.scenario import load_scenario

    scenario = harmonic_scenario(tmp_path, 10.0, 0.002)
    expected = [(a.stamp_ns, a.event.level, a.event.previous) for a in
                run_gap_alarms(load_config("hs77"), run(load_scenario(scenario)))]
    assert [level for _, level, _ in expected][-1] == CRITICAL
    alarms = listener.listen(CdnAlarm, topics.CDN_ALARM, EVENT_LOG)
    events = listener.listen(SimulationEvent, topics.EVENTS, EVENT_LOG)
    diagnostics = listener.listen(DiagnosticArray, topics.DIAGNOSTICS, MONITORING)
    monitor = start(*monitor_command())
    monitor.wait_for_line("monitor ready")
    simulator = start(*simulator_command(str(scenario), DURATION))
    monitor.wait_for_line(r"analysing vibration data from step 0", timeout=60)
    matched(listener, topics.EVENTS)  # the run ends within a second of its start, and its events with it
    for k in range(2):
        start("ros2", "run", "maglev_control", "pid_container", "--ros-args", "-p", f"partition:={k}/2")
    assert simulator.wait(timeout=90) == 0, simulator.output
    lost = events.wait_for(lambda e: e.kind == SimulationEvent.CONTACT, timeout=10)  # contact or lost levitation
    alarms.wait_for(lambda a: a.source == "gap_margin" and a.level == CRITICAL, timeout=30)
    raised = [a for a in alarms.snapshot() if a.source == "gap_margin"]
    assert [(stamp_of(a), a.level, a.previous_level) for a in raised] == expected
    critical = raised[-1]
    assert stamp_of(critical) < stamp_of(lost) and critical.threshold == pytest.approx(0.75)
    assert critical.components_over_threshold and "close to contact" in critical.text
    monitor.wait_for_line(r"\[ERROR\].*gap_margin rose to CRITICAL: gap margin 0\.\d+ > 0\.75: cp\d+")

    def monitor_values(array: DiagnosticArray) -> dict[str, str]:
        return {kv.key: kv.value for s in array.status if s.name == "maglev: monitor" for kv in s.values}

    report = diagnostics.wait_for(lambda a: monitor_values(a).get("level.gap_margin") == "CRITICAL", timeout=30)
    (status,) = [s for s in report.status if s.name == "maglev: monitor"]
    assert status.level == DiagnosticStatus.ERROR and status.message.startswith("gap margin CRITICAL")
    assert float(monitor_values(report)["gap_excursion_max"]) >= 0.75



@pytest.mark.parametrize(("parameter", "message"), [
    ("hop:=6.0", "monitor configuration: parameters: hop_s: 6.0 exceeds window_s 4.0"),
    ("worker_niceness:=25", "monitor parameter worker_niceness: 25: must be 0 to 19"),
])
def test_bad_parameter_is_a_startup_error_naming_it(start, parameter: str, message: str) -> None:
    monitor = start(*monitor_command("vehicle:=hs77", parameter))
    assert monitor.wait(timeout=30) == 2
    assert message in monitor.output
