"""The Foxglove bridge seen by a real WebSocket client of the ``foxglove.sdk.v1`` protocol.

A short lockstep ls20 run with a monitor; the bridge relays it and a plain
WebSocket client (no Foxglove code) subscribes to the sensor frames and the
CDN. What it receives must be the simulator's own record, step for step,
and the CDN statuses a ROS reader of the same monitor got, decoded from the
CDR bytes with rclpy; the advertised schemas must carry their nested types.
A second client connects after the run: the latched topics (layout, events,
alarms) must reach it as they reached a ROS reader that listened throughout.
"""

from __future__ import annotations

import json
import struct
import threading
import time
from collections.abc import Iterator
from dataclasses import dataclass, field

import numpy as np
import pytest
import websockets.exceptions
import websockets.sync.client
from network import LS20, containers, matched, simulator_command
from rclpy.serialization import deserialize_message
from rosnode import RosTestNode
from rosproc import RosProcess, wait_until

from maglev_common import topics
from maglev_common.qos import EVENT_LOG, LATCHED, MONITORING
from maglev_monitor.config import load_config, with_timing
from maglev_msgs.msg import CdnAlarm, CdnStatus, SensorFrame, SimulationEvent, VehicleLayout

pytestmark = pytest.mark.system

SUBPROTOCOL = "foxglove.sdk.v1"
MESSAGE_DATA = 0x01  # binary opcode of a server's messageData frame
MESSAGE_HEADER = struct.Struct("<BIQ")  # opcode, subscription id, log time (ns)
DURATION = 3.0  # s simulated: 3000 frames and several CDN updates
WINDOW, HOP = 1.0, 0.25  # s, monitor timing short enough for several updates in DURATION
WATCHED = (topics.SENSORS, topics.CDN_STATUS)
LATCHED_TOPICS = {topics.LAYOUT: (VehicleLayout, LATCHED), topics.EVENTS: (SimulationEvent, EVENT_LOG),
                  topics.CDN_ALARM: (CdnAlarm, EVENT_LOG)}


@dataclass
class FoxgloveClient:
    """A WebSocket client that records the server's JSON ops and the payloads of each subscription."""

    url: str
    ops: list[dict] = field(default_factory=list)
    data: dict[int, list[tuple[int, bytes]]] = field(default_factory=dict)  # subscription id -> (log time, CDR)

    def __post_init__(self) -> None:
        self._lock = threading.Lock()
        self._connected = threading.Event()
        self._thread = threading.Thread(target=self._receive, daemon=True)
        self._thread.start()
        assert self._connected.wait(timeout=30.0), f"no WebSocket connection to {self.url}"

    def _receive(self) -> None:
        with websockets.sync.client.connect(self.url, subprotocols=[SUBPROTOCOL], proxy=None,
                                            max_size=None) as connection:
            self.connection = connection
            self._connected.set()
            try:
                for frame in connection:
                    self._take(frame)
            except websockets.exceptions.ConnectionClosed:
                pass  # the server stopped first

    def _take(self, frame: str | bytes) -> None:
        with self._lock:
            if isinstance(frame, str):
                self.ops.append(json.loads(frame))
            elif frame[0] == MESSAGE_DATA:
                _op, subscription, log_time = MESSAGE_HEADER.unpack_from(frame)
                self.data.setdefault(subscription, []).append((log_time, bytes(frame[MESSAGE_HEADER.size:])))

    def channels(self) -> dict[str, dict]:
        """Advertised channels by topic."""
        with self._lock:
            return {c["topic"]: c for op in self.ops if op.get("op") == "advertise" for c in op["channels"]}

    def received(self, subscription: int) -> list[tuple[int, bytes]]:
        with self._lock:
            return list(self.data.get(subscription, []))

    def subscribe(self, channel_ids: dict[int, int]) -> None:
        """Subscribe with ``{subscription id: channel id}``."""
        self.connection.send(json.dumps({"op": "subscribe", "subscriptions": [
            {"id": sid, "channelId": cid} for sid, cid in channel_ids.items()]}))

    def close(self) -> None:
        self.connection.close()
        self._thread.join(timeout=5.0)


@dataclass
class Relayed:
    """What the client got in one run, and what the network published."""

    server_ops: list[dict]
    channels: dict[str, dict]
    frames: list[tuple[int, SensorFrame]]
    statuses: list[CdnStatus]
    ros_statuses: list[CdnStatus]
    series: dict[str, np.ndarray]
    steps: int
    wall_ns: tuple[int, int]
    late: dict[str, list]  # latched topic -> what a client connecting after the run got
    ros_latched: dict[str, list]  # ... what a ROS reader listening throughout got


def final_stamp_ns(steps: int) -> int:
    """Sim time of the monitor's last window end in a run of ``steps`` steps."""
    config = with_timing(load_config("ls20"), WINDOW, HOP)
    updates = (steps - config.window_samples) // config.hop_samples
    return (config.window_samples - 1 + updates * config.hop_samples) * 1_000_000


def stamp_ns(status: CdnStatus) -> int:
    return status.header.stamp.sec * 10**9 + status.header.stamp.nanosec


def monitor_command() -> list[str]:
    return ["ros2", "run", "maglev_monitor", "monitor", "--ros-args", "-p", f"window:={WINDOW}", "-p", f"hop:={HOP}"]


def bridge_command() -> list[str]:
    return ["ros2", "run", "maglev_bringup", "foxglove_bridge", "--ros-args", "-p", "port:=0"]


def matched_line(topic: str) -> str:
    return rf"Matched \d+ publisher\(s\) on topic '{topic}'"


@pytest.fixture(scope="module")
def relayed(tmp_path_factory: pytest.TempPathFactory) -> Iterator[Relayed]:
    """One ls20 lockstep run through the bridge; every process is stopped by its PID afterwards."""
    record = tmp_path_factory.mktemp("foxglove") / "run.npz"
    processes: list[RosProcess] = []
    ros, client = RosTestNode(), None
    ros_statuses = ros.listen(CdnStatus, topics.CDN_STATUS, MONITORING)
    ros_latched = {topic: ros.listen(cls, topic, qos) for topic, (cls, qos) in LATCHED_TOPICS.items()}

    def start(*command: str) -> RosProcess:
        processes.append(RosProcess(command))
        return processes[-1]

    try:
        started = time.time_ns()
        bridge = start(*bridge_command())
        url = "ws://" + bridge.wait_for_line(r"Foxglove WebSocket server on ws://(\S+)").group(1)
        start(*monitor_command())
        simulator = start(*simulator_command(LS20, DURATION, f"record_path:={record}"))
        for topic in WATCHED:
            bridge.wait_for_line(matched_line(topic))
        matched(ros, topics.CDN_STATUS)
        client = FoxgloveClient(url)
        wait_until(lambda: all(t in client.channels() for t in WATCHED), timeout=30.0,
                   message=f"the server's advertisement of {WATCHED}")
        ids = {sid: client.channels()[topic]["id"] for sid, topic in enumerate(WATCHED, start=1)}
        client.subscribe(ids)
        # The simulator holds step 0 until the controllers answer: the frames flow from now on.
        containers(start, 2)
        assert simulator.wait(timeout=120) == 0, simulator.output
        steps = int(round(DURATION / 1e-3))
        last_step = steps - 1

        end = final_stamp_ns(steps)

        def complete() -> bool:
            frames = client.received(1)
            done = bool(frames) and deserialize_message(frames[-1][1], SensorFrame).step == last_step
            lasts = [deserialize_message(cdr, CdnStatus) for _t, cdr in client.received(2)[-1:]]
            lasts += ros_statuses.snapshot()[-1:]
            return done and len(lasts) == 2 and all(stamp_ns(status) == end for status in lasts)

        wait_until(complete, timeout=30.0, interval=0.1, message="the run's last frame and every CDN status")
        finished = time.time_ns()
        frames = [(t, deserialize_message(cdr, SensorFrame)) for t, cdr in client.received(1)]
        statuses = [deserialize_message(cdr, CdnStatus) for _t, cdr in client.received(2)]
        server_ops, channels = list(client.ops), client.channels()
        ros_latched[topics.EVENTS].wait_for(lambda e: e.kind == SimulationEvent.RUN_FINISHED, timeout=30.0)
        late, late_client = late_latched(url, {topic: inbox.snapshot() for topic, inbox in ros_latched.items()})
        late_client.close()
    finally:
        if client is not None:
            client.close()
        ros_messages = ros_statuses.snapshot()
        ros.close()
        for process in reversed(processes):
            process.stop()
    with np.load(record) as npz:
        series = {key: npz[key] for key in npz.files}
    yield Relayed(server_ops, channels, frames, statuses, ros_messages, series, steps, (started, finished),
                  late, {topic: inbox.snapshot() for topic, inbox in ros_latched.items()})


def late_latched(url: str, expected: dict[str, list]) -> tuple[dict[str, list], FoxgloveClient]:
    """A client connecting now subscribes to the latched topics and gets as many messages as ``expected``."""
    client = FoxgloveClient(url)
    wanted = [topic for topic in LATCHED_TOPICS if expected[topic]]
    wait_until(lambda: all(t in client.channels() for t in wanted), timeout=30.0,
               message=f"the advertisement of {wanted}")
    client.subscribe({sid: client.channels()[topic]["id"] for sid, topic in enumerate(wanted, start=11)})
    counts = {topic: len(expected[topic]) for topic in wanted}
    wait_until(lambda: all(len(client.received(sid)) >= len(expected[topic])
                           for sid, topic in enumerate(wanted, start=11)),
               timeout=30.0, message=lambda: f"the latched messages {counts} at the late client (got "
               f"{[len(client.received(sid)) for sid in range(11, 11 + len(wanted))]} of {wanted})")
    late = {topic: [deserialize_message(cdr, LATCHED_TOPICS[topic][0]) for _t, cdr in client.received(sid)]
            for sid, topic in enumerate(wanted, start=11)}
    return late, client


def test_server_speaks_the_sdk_protocol_with_full_ros2msg_schemas(relayed: Relayed) -> None:
    assert relayed.server_ops[0]["op"] == "serverInfo", relayed.server_ops[0]
    sensors = relayed.channels[topics.SENSORS]
    assert (sensors["encoding"], sensors["schemaEncoding"], sensors["schemaName"]) == \
        ("cdr", "ros2msg", "maglev_msgs/msg/SensorFrame")
    schema = sensors["schema"]
    assert schema.startswith("# Sensor readings of every control point")
    assert "\n" + "=" * 80 + "\nMSG: std_msgs/Header\n" in schema
    assert "\nMSG: builtin_interfaces/Time\n" in schema  # nested two levels deep
    assert relayed.channels[topics.CDN_STATUS]["schemaName"] == "maglev_msgs/msg/CdnStatus"


def test_relayed_frames_are_the_simulators_record_step_for_step(relayed: Relayed) -> None:
    steps = [frame.step for _t, frame in relayed.frames]
    # Every frame from the first one received to the run's last, none lost or reordered (the
    # lockstep simulator resends a frame its controllers have not answered yet: equal copies).
    assert steps == sorted(steps) and sorted(set(steps)) == list(range(steps[0], relayed.steps)), steps[:5]
    assert len(set(steps)) > relayed.steps // 2, len(set(steps))
    for _t, frame in relayed.frames:
        assert np.array_equal(np.asarray(frame.gap), relayed.series["gap"][frame.step]), frame.step
        assert np.array_equal(np.asarray(frame.current), relayed.series["current"][frame.step]), frame.step
    log_times = [t for t, _frame in relayed.frames]
    started, finished = relayed.wall_ns
    assert started <= log_times[0] and log_times[-1] <= finished  # receive time, wall clock
    assert log_times == sorted(log_times)


def test_relayed_cdn_equals_what_a_ros_reader_of_the_monitor_got(relayed: Relayed) -> None:
    def key(status: CdnStatus) -> tuple:
        return (status.header.stamp.sec, status.header.stamp.nanosec, status.valid, status.level,
                tuple(status.component_names), tuple(status.component_levels), status.reason)

    assert len(relayed.ros_statuses) >= 4, len(relayed.ros_statuses)
    assert [key(s) for s in relayed.statuses] == [key(s) for s in relayed.ros_statuses]
    relayed_values = [[s.cdn, *s.component_dn] for s in relayed.statuses]
    ros_values = [[s.cdn, *s.component_dn] for s in relayed.ros_statuses]
    assert np.array_equal(np.asarray(relayed_values), np.asarray(ros_values), equal_nan=True)



def test_a_client_connecting_late_gets_the_layout_the_events_and_the_held_alarms(relayed: Relayed) -> None:
    assert relayed.ros_latched[topics.LAYOUT] and relayed.ros_latched[topics.EVENTS], relayed.ros_latched
    for topic, messages in relayed.ros_latched.items():  # the same messages, in order, none repeated
        # by their text: NaN fields (a value not available) equal each other there, and CDR padding may not
        assert [repr(m) for m in relayed.late.get(topic, [])] == [repr(m) for m in messages], topic
    layout = relayed.late[topics.LAYOUT][0]
    assert layout.vehicle == "ls20" and len(layout.control_points) == len(relayed.series["gap"][0])


def test_network_launch_with_foxglove_serves_the_run(start) -> None:
    """The bridge advertises the simulator's sensors while the run goes on; Ctrl-C then ends it all cleanly.

    The run is long (30 s simulated) so that it outlasts the bridge's discovery of the topic on any
    machine: a short one could end, and take its topics with it, before the bridge looked.
    """
    launch = start("ros2", "launch", "maglev_bringup", "network.launch.yaml", f"scenario:={LS20}", "duration:=30.0",
                   "foxglove:=true", "foxglove_port:=0")
    url = "ws://" + launch.wait_for_line(r"Foxglove WebSocket server on ws://(\S+)").group(1)
    client = FoxgloveClient(url)
    try:
        wait_until(lambda: topics.SENSORS in client.channels() or launch.popen.poll() is not None, timeout=30.0,
                   message="the sensors channel")
        assert launch.popen.poll() is None, f"the run ended before the bridge advertised its sensors\n{launch.output}"
        assert client.ops[0]["op"] == "serverInfo"
    finally:
        client.close()
    assert launch.stop() == 0, launch.output
