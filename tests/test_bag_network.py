"""System tests of the bag tools on the whole network: record, read back, replay, recover.

One lockstep ``hs77`` run (simulator, a PID container, a monitor with
short windows) is recorded with ``ros2 bag record -a``; the module's tests
check that bag against what the nodes said they published, read it with
two independent readers (``mcap`` + ``mcap_ros2``, ``rosbags``), compare its
values with the simulator's own record and replay it into a fresh monitor.

A message published before the recorder has subscribed cannot be in the
bag (volatile topics keep no history for late joiners). The simulator
publishes frame 0 in its constructor and re-sends it every
``resend_period`` until the controllers answer, so the only messages a bag
may lack are copies of step 0 sent before the recorder's subscription; the
count test bounds those from the log time stamps and requires everything
else, which is the whole run from step 1 on, to be there.
"""

from __future__ import annotations

import math
import re
import signal
from collections import Counter
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pytest
from ament_index_python.packages import get_package_share_directory
from bagtools import info_counts, recoverable_counts
from mcap.reader import make_reader
from mcap_ros2.decoder import DecoderFactory
from network import HS77, container_command, heard_on_diagnostics, matched, simulator_command
from rclpy.serialization import deserialize_message
from rosbags.rosbag2 import Reader as RosbagsReader
from rosbags.typesys import Stores, get_types_from_msg, get_typestore
from rosnode import RosTestNode
from rosproc import RosProcess, run_to_end, wait_until

from maglev_bag import BagReader
from maglev_bag.mcapfile import ScanResult, scan
from maglev_bag.ros_params import message_class
from maglev_common import topics
from maglev_common.qos import EVENT_LOG, MONITORING
from maglev_monitor.config import load_config, with_timing
from maglev_msgs.msg import CdnAlarm, CdnStatus, SimulationEvent

pytestmark = pytest.mark.system

DURATION = 3.0  # s simulated: 9 monitor updates with the windows below
WINDOW, HOP = 1.0, 0.25  # s, monitor timing short enough for several updates in DURATION
RESEND_PERIOD = 0.25  # s, the simulator's default re-send period of a frame still waiting
DIAGNOSTICS_PERIOD = 1.0  # s, the simulator's /diagnostics timer
CLOCK_STEPS = 10  # control steps between /clock messages (the simulator's default clock_rate, 100 Hz)
MATCH_MARGIN = 0.1  # s from the recorder's "Subscribed" line until its reader has matched (same host)
# One container: a second writer joining a topic the recorder already reads can take
# seconds to match here, and its answers of that time would be missing from the bag.
CONTAINERS = 1
# Matched readers the simulator waits for before frame 0: recorder and monitor on the vibration,
# recorder and container on the frames, recorder on the clock.
AWAITED_READERS = (f"{topics.BODY_ACCELERATIONS}:2", f"{topics.MAGNET_FORCES}:2", f"{topics.SENSORS}:2",
                   f"{topics.CLOCK}:1", f"{topics.DIAGNOSTICS}:1")
FRAME_TOPICS = (topics.SENSORS, topics.BODY_ACCELERATIONS, topics.MAGNET_FORCES)
SIMULATOR_TOPICS = (*FRAME_TOPICS, topics.CLOCK, topics.LAYOUT, topics.EVENTS, topics.DIAGNOSTICS)
MONITOR_TOPICS = (topics.DN, topics.CDN_STATUS, topics.CDN_ALARM)
REPLAYED = (topics.LAYOUT, topics.BODY_ACCELERATIONS, topics.MAGNET_FORCES)
SIMULATOR_STATUS = "maglev: simulator"  # DiagnosticStatus.name of the simulator's /diagnostics
MONITOR_STATUS = "maglev: monitor"
MAGLEV_TYPES = ("maglev_msgs", "diagnostic_msgs", "rosgraph_msgs")
LOG_TIME = re.compile(r"^\[\w+\] \[(\d+\.\d+)\]")


# ------------------------------------------------------------------ processes
def monitor_command() -> list[str]:
    return ["ros2", "run", "maglev_monitor", "monitor", "--ros-args", "-p", f"window:={WINDOW}", "-p", f"hop:={HOP}"]


def subscribed_line(topic: str) -> str:
    return f"Subscribed to topic '{re.escape(topic)}'"


def log_time(match: re.Match[str]) -> float:
    """Wall time (s) of the ROS log line a ``wait_for_line`` match was found in."""
    return float(LOG_TIME.match(match.string).group(1))


def published(output: str) -> Counter[str]:
    """``{topic: count}`` from a node's ``published: /a=N /b=M`` shutdown line."""
    line = re.search(r"published: (.*)", output)
    assert line, f"no 'published:' line in:\n{output}"
    return Counter({topic: int(count) for topic, count in re.findall(r"(\S+)=(\d+)", line.group(1))})


@dataclass
class LiveRun:
    """The recorded run and what its nodes reported."""

    bag: Path
    series: dict[str, np.ndarray]  #: the simulator's own record of the run (record_path npz)
    published: Counter[str]  #: per topic, by the simulator and the PID containers together
    allowance: dict[str, int]  #: per topic, step-0 sends that may precede the recorder's subscription
    steps: int


def sends_before(first_send: float, subscribed: float, period: float) -> int:
    """Sends of a message repeated every >= ``period`` s from ``first_send`` before a subscription matched."""
    elapsed = subscribed + MATCH_MARGIN - first_send
    return 0 if elapsed < 0 else 1 + math.floor(elapsed / period)


def final_stamp_ns(steps: int) -> int:
    """Sim time of the monitor's last window end in a run of ``steps`` steps."""
    config = with_timing(load_config("hs77"), WINDOW, HOP)
    updates = (steps - config.window_samples) // config.hop_samples
    return (config.window_samples - 1 + updates * config.hop_samples) * 1_000_000


def first_file(bag: Path) -> Path | None:
    """The bag's first .mcap (rosbag2 names it after the directory), once the recorder created it."""
    return next(iter(sorted(bag.glob("*_0.mcap"))), None)


def last_messages(bag: Path, count: int = 2) -> dict[str, list]:
    """The last ``count`` decoded messages of each topic the recorder has flushed to disk so far."""
    path = first_file(bag)
    if path is None:
        return {}
    tails: dict[str, list] = {}
    scanned = ScanResult(path)
    for channel, message in scan(path, scanned, recover=True):
        if not channel.topic.startswith(("/rosout", "/parameter_events")):
            tails.setdefault(channel.topic, []).append((channel.schema_id, message.data))
            del tails[channel.topic][:-count]
    return {t: [deserialize_message(data, message_class(scanned.schemas[schema].name)) for schema, data in tail]
            for t, tail in tails.items()}


def run_recorded(bag: Path, steps: int) -> bool:
    """Whether the bag on disk holds the last message of every publisher of the run.

    The simulator's final /diagnostics is not looked for: the monitor keeps publishing on that
    topic, and the simulator exits only once its final report is acknowledged by every reader.
    """
    tails = last_messages(bag)
    last, end = steps - 1, final_stamp_ns(steps)
    try:
        clock = tails[topics.CLOCK][-1].clock
        return (all(last_step_of(tails[t][-1]) == last for t in FRAME_TOPICS)
                and clock.sec * 10**9 + clock.nanosec == last // CLOCK_STEPS * CLOCK_STEPS * 1_000_000
                and all(m.step == last for m in tails[topics.VOLTAGE_BATCH][-CONTAINERS:])
                and tails[topics.EVENTS][-1].kind == SimulationEvent.RUN_FINISHED
                and all(stamp_ns(tails[t][-1].header) == end for t in (topics.DN, topics.CDN_STATUS)))
    except (KeyError, IndexError):
        return False


def last_step_of(message) -> int:
    """The last step a frame or a (batched) vibration message carries."""
    return message.step + max(1, getattr(message, "sample_count", 1)) - 1


def stamp_ns(header) -> int:
    return header.stamp.sec * 10**9 + header.stamp.nanosec


@pytest.fixture(scope="module")
def live_run(tmp_path_factory: pytest.TempPathFactory) -> Iterator[LiveRun]:
    """Record one lockstep hs77 run with its monitor; every process is stopped by its PID afterwards."""
    work = tmp_path_factory.mktemp("live")
    bag, record = work / "bag", work / "run.npz"
    processes: list[RosProcess] = []

    def start(command: list[str]) -> RosProcess:
        processes.append(RosProcess(command))
        return processes[-1]

    try:
        recorder = start(["ros2", "bag", "record", "-a", "-o", str(bag)])
        monitor = start(monitor_command())
        # The containers' voltage topic exists before the run, so the recorder has matched
        # it by the time the first answer is sent (matching a writer can take seconds here).
        containers = [start(container_command(k, CONTAINERS)) for k in range(CONTAINERS)]
        subscribed = {topics.VOLTAGE_BATCH: log_time(recorder.wait_for_line(subscribed_line(topics.VOLTAGE_BATCH)))}
        for topic in (topics.VOLTAGE_BATCH, *MONITOR_TOPICS):  # connected, not just subscribed, before the run
            recorder.wait_for_line(rf"Matched \d+ publisher\(s\) on topic '{re.escape(topic)}'")
        # The simulator holds frame 0 until the monitor and the recorder read its vibration topics.
        simulator = start(simulator_command(
            HS77, DURATION, f"record_path:={record}",
            "wait_for_subscribers:=[" + ", ".join(f"'{entry}'" for entry in AWAITED_READERS) + "]"))
        first_frame = log_time(simulator.wait_for_line(r"\[maglev\.simulator\]: .*lockstep"))
        subscribed.update({t: log_time(recorder.wait_for_line(subscribed_line(t)))
                           for t in SIMULATOR_TOPICS + MONITOR_TOPICS})
        monitor.wait_for_line(r"analysing vibration data from step 0 ")
        hosting = log_time(containers[0].wait_for_line("hosting"))
        assert simulator.wait(timeout=120) == 0, simulator.output
        counts = published(simulator.output)
        steps = int(round(DURATION / 1e-3))
        wait_until(lambda: run_recorded(bag, steps), timeout=30, interval=0.5,
                   message="every publisher's last message in the bag")
        for process in (*containers, monitor):  # idle now
            assert process.stop() == 0, process.output
        for container in containers:
            counts += published(container.output)
        assert recorder.stop(signal.SIGINT) == 0, recorder.output
    finally:
        for process in reversed(processes):
            process.stop()
    allowance = {t: sends_before(first_frame, subscribed[t], RESEND_PERIOD) for t in (*FRAME_TOPICS, topics.CLOCK)}
    allowance[topics.VOLTAGE_BATCH] = sends_before(hosting, subscribed[topics.VOLTAGE_BATCH], RESEND_PERIOD)
    allowance[topics.DIAGNOSTICS] = sends_before(first_frame + DIAGNOSTICS_PERIOD, subscribed[topics.DIAGNOSTICS],
                                                 DIAGNOSTICS_PERIOD)
    with np.load(record) as npz:
        series = {key: npz[key] for key in npz.files}
    yield LiveRun(bag, series, counts, allowance, steps)


# ------------------------------------------------------------------ reading
def decoded(bag: Path, wanted: tuple[str, ...]) -> dict[str, list]:
    """Messages of ``wanted`` topics in bag order, decoded with rclpy from the maglev_bag reader."""
    reader = BagReader(bag)
    classes = {t: message_class(reader.topics[t].type) for t in wanted}
    out: dict[str, list] = {t: [] for t in wanted}
    for message in reader.messages(list(wanted)):
        out[message.topic].append(deserialize_message(message.data, classes[message.topic]))
    return out


def simulator_diagnostics(messages: list) -> list:
    return [m for m in messages if any(s.name == SIMULATOR_STATUS for s in m.status)]


def bag_counts(run: LiveRun) -> Counter[str]:
    """Messages per topic in the bag, the simulator's /diagnostics alone (the monitor's share the topic)."""
    metadata = BagReader(run.bag).metadata
    counts = Counter({t.name: t.message_count for t in metadata.topics})
    counts[topics.DIAGNOSTICS] = len(simulator_diagnostics(decoded(run.bag, (topics.DIAGNOSTICS,))[topics.DIAGNOSTICS]))
    return counts


def test_bag_holds_every_message_of_the_run_and_info_lists_it(live_run: LiveRun) -> None:
    in_bag = bag_counts(live_run)
    assert set(live_run.published) <= set(in_bag), in_bag
    for topic, count in live_run.published.items():
        missing = count - in_bag[topic]
        assert 0 <= missing <= live_run.allowance.get(topic, 0), (topic, count, in_bag[topic], live_run.allowance)
    frames = decoded(live_run.bag, FRAME_TOPICS)
    for topic, messages in frames.items():
        steps = [step for m in messages for step in range(m.step, last_step_of(m) + 1)]
        assert steps == sorted(steps) and set(steps) == set(range(live_run.steps)), topic

    code, info = run_to_end("ros2", "bag", "info", str(live_run.bag))
    assert code == 0, info
    listed = info_counts(info)
    metadata = BagReader(live_run.bag).metadata
    assert listed == {t.name: t.message_count for t in metadata.topics}
    for topic in live_run.published:
        assert f"Topic: {topic} | Type: {BagReader(live_run.bag).topics[topic].type} | Count: {listed[topic]} |" in info


def maglev_typestore():
    """A rosbags typestore with the maglev messages registered from their installed .msg files."""
    typestore = get_typestore(Stores.ROS2_KILTED)
    folder = Path(get_package_share_directory("maglev_msgs")) / "msg"
    definitions: dict = {}
    for path in sorted(folder.glob("*.msg")):
        definitions.update(get_types_from_msg(path.read_text(), f"maglev_msgs/msg/{path.stem}"))
    typestore.register(definitions)
    return typestore


def test_bag_reads_back_with_mcap_and_rosbags_schemas_included(live_run: LiveRun) -> None:
    ours = BagReader(live_run.bag)
    wanted = [t for t, info in ours.topics.items() if info.type.split("/")[0] in MAGLEV_TYPES]
    expected = Counter({t: ours.topics[t].message_count for t in wanted})
    with open(first_file(live_run.bag), "rb") as stream:
        reader = make_reader(stream, decoder_factories=[DecoderFactory()])
        schemas = reader.get_summary().schemas
        assert all(s.encoding == "ros2msg" and s.data for s in schemas.values())
        mcap_counts = Counter(channel.topic for _s, channel, _m, _d in reader.iter_decoded_messages(topics=wanted))
    assert mcap_counts == expected
    typestore = maglev_typestore()
    with RosbagsReader(live_run.bag) as reader:
        connections = [c for c in reader.connections if c.topic in wanted]
        assert all(c.msgdef.data for c in connections)
        rosbags_counts = Counter()
        for connection, _t, raw in reader.messages(connections=connections):
            typestore.deserialize_cdr(raw, connection.msgtype)
            rosbags_counts[connection.topic] += 1
    assert rosbags_counts == expected


def test_decoded_values_equal_the_simulators_record(live_run: LiveRun) -> None:
    series = live_run.series
    with open(first_file(live_run.bag), "rb") as stream:
        reader = make_reader(stream, decoder_factories=[DecoderFactory()])
        for _s, _c, _m, frame in reader.iter_decoded_messages(topics=[topics.SENSORS]):
            assert np.array_equal(np.asarray(frame.gap), series["gap"][frame.step]), frame.step
            assert np.array_equal(np.asarray(frame.current), series["current"][frame.step]), frame.step
    typestore = maglev_typestore()
    with RosbagsReader(live_run.bag) as reader:
        wanted = [c for c in reader.connections if c.topic in (topics.BODY_ACCELERATIONS, topics.VOLTAGE_BATCH)]
        for connection, _t, raw in reader.messages(connections=wanted):
            message = typestore.deserialize_cdr(raw, connection.msgtype)
            if connection.topic == topics.BODY_ACCELERATIONS:
                rows = series["body_accel_z"][message.step:last_step_of(message) + 1]
                assert np.array_equal(message.vertical, rows.ravel()), message.step
            else:
                assert np.array_equal(message.voltage, series["voltage"][message.step, message.control_point_ids])


# ------------------------------------------------------------------ replay
def assert_same_status(live: list[CdnStatus], replayed: list[CdnStatus]) -> None:
    assert [m.header.stamp for m in replayed] == [m.header.stamp for m in live]
    for a, b in zip(live, replayed, strict=True):
        assert (a.valid, a.level, list(a.component_levels), list(a.component_names)) == \
               (b.valid, b.level, list(b.component_levels), list(b.component_names))
        assert np.allclose([a.cdn, *a.component_dn], [b.cdn, *b.component_dn], rtol=0, atol=1e-9, equal_nan=True)


def assert_same_alarms(live: list[CdnAlarm], replayed: list[CdnAlarm]) -> None:
    def key(m: CdnAlarm) -> tuple:
        return (m.header.stamp.sec, m.header.stamp.nanosec, m.source, m.level, m.previous_level, m.text)

    assert [key(m) for m in replayed] == [key(m) for m in live]
    assert np.allclose([m.value for m in live], [m.value for m in replayed], rtol=0, atol=1e-9, equal_nan=True)


def test_replayed_bag_reproduces_the_live_monitor(live_run: LiveRun, start, ros: RosTestNode) -> None:
    live = decoded(live_run.bag, (topics.CDN_STATUS, topics.CDN_ALARM))
    assert len(live[topics.CDN_STATUS]) >= 5 and live[topics.CDN_ALARM]
    status = ros.listen(CdnStatus, topics.CDN_STATUS, MONITORING)
    alarms = ros.listen(CdnAlarm, topics.CDN_ALARM, EVENT_LOG)
    monitor = start(*monitor_command())
    matched(ros, topics.CDN_STATUS)
    matched(ros, topics.CDN_ALARM)
    heard_on_diagnostics(ros, MONITOR_STATUS)
    player = start("ros2", "bag", "play", str(live_run.bag), "--topics", *REPLAYED, "--wait-for-subscribers",
                   "--fast")
    assert player.wait(timeout=60) == 0, player.output
    wait_until(lambda: len(status.snapshot()) >= len(live[topics.CDN_STATUS])
               and len(alarms.snapshot()) >= len(live[topics.CDN_ALARM]), timeout=30,
               message=lambda: f"the replay's results ({len(status.snapshot())} of {len(live[topics.CDN_STATUS])} "
                               f"status, {len(alarms.snapshot())} of {len(live[topics.CDN_ALARM])} alarm messages; "
                               f"monitor said:\n{monitor.output}\nplayer said:\n{player.output})")
    monitor.wait_for_line(r"analysing vibration data from step 0 ", timeout=1)
    assert_same_status(live[topics.CDN_STATUS], status.snapshot())
    assert_same_alarms(live[topics.CDN_ALARM], alarms.snapshot())


# ------------------------------------------------------------------ killed recorder
def frames_on_disk(bag: Path) -> int:
    path = first_file(bag)
    return recoverable_counts(path)[topics.SENSORS] if path is not None else 0


def assert_consecutive_frames(bag: Path) -> None:
    """The sensor frames read back decode and run step by step (copies of step 0 aside)."""
    steps = sorted({m.step for m in decoded(bag, (topics.SENSORS,))[topics.SENSORS]})
    assert steps == list(range(steps[0], steps[-1] + 1)) and len(steps) > 100


def test_killed_recorders_leave_readable_or_reindexable_bags_while_the_network_runs(start, tmp_path: Path) -> None:
    """SIGTERM: the bag is closed properly; SIGKILL: ``reindex`` rebuilds it from what was flushed."""
    terminated, killed = tmp_path / "terminated", tmp_path / "killed"
    simulator = start(*simulator_command(HS77, 60.0))
    recorders = {bag: start("ros2", "bag", "record", "-a", "-o", str(bag)) for bag in (terminated, killed)}
    for recorder in recorders.values():
        recorder.wait_for_line(subscribed_line(topics.SENSORS))
    for k in range(CONTAINERS):
        start(*container_command(k, CONTAINERS))
    wait_until(lambda: frames_on_disk(killed) >= 500, timeout=60, interval=0.2, message="500 frames flushed")
    assert recorders[terminated].stop(signal.SIGTERM) == 0, recorders[terminated].output
    flushed = recoverable_counts(first_file(killed))
    recorders[killed].stop(signal.SIGKILL)
    assert simulator.popen.poll() is None, "the run ended before the recorders were killed"

    code, info = run_to_end("ros2", "bag", "info", str(terminated))
    assert code == 0 and info_counts(info)[topics.SENSORS] >= 500, info
    assert_consecutive_frames(terminated)

    code, info = run_to_end("ros2", "bag", "info", str(killed))
    assert code == 1 and "reindex" in info and "Traceback" not in info, info
    code, output = run_to_end("ros2", "bag", "reindex", str(killed))
    assert code == 0 and "repaired" in output, output
    code, info = run_to_end("ros2", "bag", "info", str(killed))
    assert code == 0, info
    recovered = info_counts(info)
    assert all(recovered[t] >= n for t, n in flushed.items()), (flushed, recovered)
    assert_consecutive_frames(killed)


def test_the_demo_launch_records_every_step_from_step_0(start, tmp_path: Path) -> None:
    """The recorder starts with the network: the bag holds every frame, every answer and every clock tick."""
    bag = tmp_path / "bag"
    steps = 1500
    launch = start("ros2", "launch", "maglev_bringup", "demo.launch.yaml", "scenario:=ls20_german_high_80kmh",
                   f"bag:={bag}", f"duration:={steps / 1000.0}")
    assert launch.wait(timeout=300) == 0, launch.output
    code, output = run_to_end("ros2", "bag", "info", str(bag), timeout=60)
    assert code == 0, output
    counts = info_counts(output)
    assert counts["/maglev/sensors"] == steps and counts["/maglev/control/voltages"] == steps, counts
    assert counts["/clock"] == steps // 10, counts
