"""System tests of the monitor node over DDS: fed by the live simulator network.

The hs77 runs at 600 km/h with 4 s windows every 1 s, so a 5 s run gives two
updates: the first window holds the vehicle's run-in onto the irregular
track (the irregularity fades in over 0.5 s), the second its steady forced
response.  Over a long-wavelength (140 m, 1.2 Hz), large-amplitude (5 mm)
harmonic, the run-in mixes the forced response with the free vibration of
the carbody and bogies near 1 Hz inside one intrinsic mode, which the DN
reads as strong intra-wave modulation (CDN about 0.26: CRITICAL; then 0.003,
NORMAL, once the free vibration has decayed); over a
short-wavelength (20 m, 8.3 Hz), 1 mm harmonic the two are separated and the
CDN stays near 0.01 (NORMAL).
"""

from __future__ import annotations

from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path

import pytest
import yaml
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus
from network import heard_on_diagnostics, simulator_command
from rclpy.serialization import serialize_message
from rosnode import RosTestNode
from rosproc import RosProcess, wait_until

from maglev_common import topics
from maglev_common.qos import EVENT_LOG, LATCHED, MONITORING, VIBRATION
from maglev_monitor.comfort import ComfortStream
from maglev_monitor.messages import feed_comfort
from maglev_msgs.msg import (
    BodyAccelerations,
    CdnAlarm,
    CdnStatus,
    ControlPoint,
    DnArray,
    RideComfort,
    SimulationEvent,
    VehicleLayout,
)

pytestmark = pytest.mark.system

WINDOW, HOP, DURATION = 4.0, 1.0, 5.5
NORMAL, WARNING, CRITICAL = CdnStatus.LEVEL_NORMAL, CdnStatus.LEVEL_WARNING, CdnStatus.LEVEL_CRITICAL


def harmonic_scenario(folder: Path, wavelength: float, amplitude: float) -> Path:
    path = folder / f"hs77_{wavelength:g}m_{amplitude * 1e3:g}mm.yaml"
    path.write_text(yaml.safe_dump({
        "vehicle": "hs77", "magnet_type": "ems", "speed_kmh": 600.0, "duration": DURATION,
        "track": {"components": [{"type": "harmonic", "direction": "vertical", "wavelength": wavelength,
                                  "amplitude": amplitude}]}}))
    return path


#: The run-in alarm these tests exercise the alarm path with is a linear transient (the linearised twin reads
#: the same CDN), which the packaged method rightly does not raise; the band-limited DN still does.
METHOD = "bandlimit"


def monitor_command(*params: str) -> list[str]:
    args = ["-p", f"window:={WINDOW}", "-p", f"hop:={HOP}", "-p", f"method:={METHOD}"]
    for param in params:
        args += ["-p", param]
    return ["ros2", "run", "maglev_monitor", "monitor", "--ros-args", *args]


@dataclass
class Run:
    monitor: RosProcess
    statuses: list[CdnStatus]
    alarms: list[CdnAlarm]
    comfort: list[RideComfort]
    accelerations: list[BodyAccelerations]  #: as published (the lockstep simulator re-sends step 0)


def run_network(processes: list[RosProcess], listener: RosTestNode, scenario: Path) -> Run:
    """Monitor, simulator, PID containers; the lockstep run to its end; the monitor's output."""
    def start(*command: str) -> RosProcess:
        processes.append(RosProcess(command))
        return processes[-1]

    monitor = start(*monitor_command())
    monitor.wait_for_line("monitor ready")
    status = listener.listen(CdnStatus, topics.CDN_STATUS, MONITORING)
    dn = listener.listen(DnArray, topics.DN, MONITORING)
    alarms = listener.listen(CdnAlarm, topics.CDN_ALARM, EVENT_LOG)
    comfort = listener.listen(RideComfort, topics.COMFORT, MONITORING)
    accelerations = listener.listen(BodyAccelerations, topics.BODY_ACCELERATIONS, VIBRATION)
    heard_on_diagnostics(listener, "maglev: monitor")
    # The lockstep simulator re-sends its first frame until every control point answers: start the PID
    # containers only once the monitor receives it, so that the monitor sees the run from step 0.
    simulator = start(*simulator_command(str(scenario), DURATION))
    monitor.wait_for_line(r"analysing vibration data from step 0 \(t = 0\.000 s\)", timeout=60)
    for k in range(2):
        start("ros2", "run", "maglev_control", "pid_container", "--ros-args", "-p", f"partition:={k}/2")
    assert simulator.wait(timeout=90) == 0, simulator.output
    try:
        wait_until(lambda: len(status.snapshot()) >= 2 and len(dn.snapshot()) >= 2 and len(comfort.snapshot()) >= 5
                   and levels_announced(status.snapshot(), alarms.snapshot()), timeout=30,
                   message="two CDN status and DN messages, five comfort reports, the alarms of their levels")
    except AssertionError as error:
        raise AssertionError(f"{error}; monitor output:\n{monitor.output}") from None
    statuses, arrays = status.snapshot(), dn.snapshot()
    stamps = [s.header.stamp.sec * 10**9 + s.header.stamp.nanosec for s in statuses]
    assert stamps[:2] == [3_999_000_000, 4_999_000_000]  # window ends: the last samples' stamps, one hop apart
    assert [a.header.stamp for a in arrays] == [s.header.stamp for s in statuses]  # both end at the window end
    assert [c.name for c in arrays[0].channels][:3] == ["carbody_vertical_accel", "bogie_vertical_accel",
                                                       "suspension_magnet_vertical_accel"]
    return Run(monitor, statuses, alarms.snapshot(), comfort.snapshot(), accelerations.snapshot())


def levels_announced(statuses: list[CdnStatus], alarms: list[CdnAlarm]) -> bool:
    """Whether the latest alarm of each quantity carries the level of the latest status.

    The monitor publishes an update's status before its alarms, and topics are not ordered with each other:
    a status having arrived says nothing about the alarm of the same update.
    """
    if not statuses:
        return False
    last = statuses[-1]
    expected = {"cdn": last.level, **dict(zip(last.component_names, last.component_levels, strict=True))}
    latest = {alarm.source: alarm.level for alarm in alarms}
    return all(latest.get(source) == level for source, level in expected.items())


def stop(processes: list[RosProcess]) -> None:
    for process in reversed(processes):
        process.stop()
    processes.clear()


@pytest.fixture(scope="module")
def runs(tmp_path_factory: pytest.TempPathFactory) -> Iterator[dict[str, Run]]:
    """A gentle run (20 m, 1 mm), stopped; then a strong one (140 m, 5 mm), whose monitor stays up."""
    folder = tmp_path_factory.mktemp("scenarios")
    processes: list[RosProcess] = []
    listener = RosTestNode("monitor_test")
    try:
        gentle = run_network(processes, listener, harmonic_scenario(folder, 20.0, 0.001))
        stop(processes)
        strong = run_network(processes, listener, harmonic_scenario(folder, 140.0, 0.005))
        yield {"gentle": gentle, "strong": strong}
    finally:
        listener.close()
        stop(processes)


def highest(statuses: list[CdnStatus]) -> int:
    return max(max([s.level, *s.component_levels]) for s in statuses)


def test_long_large_harmonic_raises_higher_level_than_short_small(runs: dict[str, Run]) -> None:
    gentle, strong = runs["gentle"].statuses, runs["strong"].statuses
    assert highest(gentle) == NORMAL and max(s.cdn for s in gentle) < 0.05, [s.cdn for s in gentle]
    assert highest(strong) == CRITICAL, [s.cdn for s in strong]
    assert strong[0].cdn > 2 * max(s.cdn for s in gentle)


def test_strong_run_is_critical_then_recovers_with_operator_text(runs: dict[str, Run]) -> None:
    strong = runs["strong"]
    first, last = strong.statuses[0], strong.statuses[-1]
    assert first.valid and first.cdn > 0.2 and first.level == CRITICAL
    assert last.valid and last.cdn < 0.09 and last.level == NORMAL  # below the hysteresis band
    cdn_events = [a for a in strong.alarms if a.source == "cdn" and a.level != a.previous_level]
    assert [(a.previous_level, a.level) for a in cdn_events] == [(NORMAL, CRITICAL), (CRITICAL, NORMAL)]
    assert cdn_events[0].threshold == pytest.approx(0.2) and cdn_events[1].threshold == pytest.approx(0.09)
    assert "vibration may be unstable" in cdn_events[0].text and cdn_events[0].components_over_threshold
    strong.monitor.wait_for_line(r"\[ERROR\].*CDN rose to CRITICAL: CDN 0\.\d+ > 0\.2: vibration may be unstable")
    strong.monitor.wait_for_line(r"\[INFO\].*CDN fell to NORMAL: .*vibration nearly linear")


def test_late_subscriber_gets_current_levels_at_once(runs: dict[str, Run]) -> None:
    final = runs["strong"].statuses[-1]
    late = RosTestNode("late_subscriber")
    try:
        inbox = late.listen(CdnAlarm, topics.CDN_ALARM, EVENT_LOG)
        inbox.wait_for(lambda a: a.source == "cdn" and a.previous_level == CRITICAL, timeout=10)
        current = {alarm.source: alarm.level for alarm in inbox.snapshot()}  # the latest per source wins
        assert current["cdn"] == final.level == NORMAL
        expected = dict(zip(final.component_names, final.component_levels, strict=True))
        assert {name: current[name] for name in final.component_names} == expected
    finally:
        late.close()


def test_diagnostics_report_levels_and_stream_counters(runs: dict[str, Run]) -> None:
    node = RosTestNode("diagnostics_listener")
    try:
        inbox = node.listen(DiagnosticArray, topics.DIAGNOSTICS, MONITORING)
        array = inbox.wait_for(lambda a: any(s.name == "maglev: monitor" for s in a.status), timeout=10)
    finally:
        node.close()
    (status,) = [s for s in array.status if s.name == "maglev: monitor"]
    values = {kv.key: kv.value for kv in status.values}
    assert int(values["lost_steps"]) == 0, values
    assert status.level == DiagnosticStatus.OK and "all levels NORMAL" in status.message, (status.message, values)
    assert int(values["steps"]) >= 5000 and values["vehicle"] == "hs77" and values["level.CDN"] == "NORMAL"


def test_comfort_topic_is_the_comfort_module_on_the_published_accelerations(runs: dict[str, Run]) -> None:
    for run in runs.values():
        stream = ComfortStream(1000.0)
        expected = [report for message in run.accelerations for report in feed_comfort(stream, message)]
        published = run.comfort
        assert [m.header.stamp.sec * 10**9 + m.header.stamp.nanosec for m in published] == \
            [k * 1_000_000_000 + 999_000_000 for k in range(5)]  # once per second of sim time
        assert len(expected) >= len(published)
        for message, report in zip(published, expected, strict=False):
            (body,) = report.bodies
            assert list(message.body_names) == ["carbody"] and message.duration == pytest.approx(report.duration_s)
            for field, value in (("vertical_rms_1s", body.vertical_running), ("lateral_rms_1s", body.lateral_running),
                                 ("vertical_rms_run", body.vertical_overall), ("lateral_rms_run", body.lateral_overall),
                                 ("total_rms_run", body.total_overall), ("sperling_vertical", body.sperling_vertical),
                                 ("sperling_lateral", body.sperling_lateral)):
                assert getattr(message, field)[0] == pytest.approx(value, rel=1e-12, abs=1e-15), field
            assert list(message.comfort_band) == [body.band]
    # a 5 mm vertical wave shakes the carbody more than a 1 mm one
    gentle, strong = runs["gentle"].comfort[-1], runs["strong"].comfort[-1]
    assert strong.vertical_rms_run[0] > 2 * gentle.vertical_rms_run[0] > 0.0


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


def stamp_of(message) -> int:
    return message.header.stamp.sec * 1_000_000_000 + message.header.stamp.nanosec


@pytest.mark.parametrize(("parameter", "message"), [
    ("hop:=6.0", "monitor configuration: parameters: hop_s: 6.0 exceeds window_s 4.0"),
    ("worker_niceness:=25", "monitor parameter worker_niceness: 25: must be 0 to 19"),
])
def test_bad_parameter_is_a_startup_error_naming_it(start, parameter: str, message: str) -> None:
    monitor = start(*monitor_command("vehicle:=hs77", parameter))
    assert monitor.wait(timeout=30) == 2
    assert message in monitor.output
