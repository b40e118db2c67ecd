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
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus
from monitoring import CRITICAL, DURATION, NORMAL, harmonic_scenario, monitor_command
from network import heard_on_diagnostics, simulator_command
from rosnode import RosTestNode
from rosproc import RosProcess, wait_until

from maglev_common import topics
from maglev_common.qos import EVENT_LOG, MONITORING, VIBRATION
from maglev_monitor.comfort import ComfortStream
from maglev_monitor.messages import feed_comfort
from maglev_msgs.msg import BodyAccelerations, CdnAlarm, CdnStatus, DnArray, RideComfort

pytestmark = pytest.mark.system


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
    """A gentle run (20 m, 1 mm), stopped; then a strong one (140 m, 5 mm), whose monitor stays up.

    That monitor hears every simulator of this domain until the module ends: tests that start a network
    of their own are in ``test_monitor_faults.py``.
    """
    folder = tmp_path_factory.mktemp("scenarios")
    processes: list[RosProcess] = []
    listener = RosTestNode("monitor_test")
    try:
        gentle = run_network(processes, listener, harmonic_scenario(folder, 20.0, 0.001))
        stop(processes)
        strong = run_network(processes, listener, harmonic_scenario(folder, 140.0, 0.005))
        # Only the monitor stays up: idle controllers would answer any later simulator on this domain.
        monitor, *network = processes
        stop(network)
        processes[:] = [monitor]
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
