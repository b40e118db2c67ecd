"""System tests of the bag tools: ros2 bag record/info/reindex/play over real DDS."""

from __future__ import annotations

import os
import re
import signal
import sys
import time
from pathlib import Path

import pytest
from bagtools import info_counts as counts
from bagtools import recoverable
from pace import scaled
from rclpy.qos import HistoryPolicy, QoSProfile, ReliabilityPolicy
from rclpy.serialization import deserialize_message, serialize_message
from rosnode import RosTestNode
from rosproc import run_to_end, wait_until
from std_msgs.msg import String

from maglev_bag import BagReader, BagWriter, TopicInfo, full_definition, qos

pytestmark = pytest.mark.system

T0 = 1_767_268_800_000_000_000


def burst(count: int, *extra: str) -> tuple[int, str]:
    return run_to_end("ros2", "run", "maglev_bag", "publish_burst", "--ros-args",
                      "-p", "topic:=/burst", "-p", f"count:={count}", *extra)


@pytest.mark.parametrize(("stop_signal", "split"), [(signal.SIGINT, False), (signal.SIGTERM, True)])
def test_record_all_counts_every_published_message(start, tmp_path: Path, stop_signal, split) -> None:
    bag = tmp_path / "bag"
    options = ["--max-bag-size", "20000"] if split else []
    recorder = start("ros2", "bag", "record", "-a", "-o", str(bag), *options)
    recorder.wait_for_line("Recording to")
    code, output = burst(400, "-p", "payload:=200")  # starts after the recorder: found by discovery
    assert code == 0, output
    recorder.wait_for_line("Subscribed to topic '/burst'", timeout=5)
    assert recorder.stop(stop_signal) == 0, recorder.output
    assert re.search(r"Recorded \d+ messages .*/burst: 400", recorder.output)

    code, info = run_to_end("ros2", "bag", "info", str(bag))
    assert code == 0, info
    assert counts(info)["/burst"] == 400
    assert "Topic: /burst | Type: std_msgs/msg/String | Count: 400 | Serialization Format: cdr" in info
    files = re.findall(r"bag_\d+\.mcap", info)
    assert (len(files) > 1) == split
    messages = [m.data for m in BagReader(bag).messages(["/burst"])]
    assert messages[0] == serialize_message(String(data="burst 0" + "x" * 200))


def test_recorder_shows_as_one_node_and_stamps_messages_when_they_arrived(start, tmp_path: Path) -> None:
    """The recorder's polled subscriptions sit on a hidden node: ``node list`` shows it with ``-a`` only.
    Each message carries the middleware's receive time: within the recording, in order of arrival."""
    bag = tmp_path / "bag"
    recorder = start("ros2", "bag", "record", "/burst", "-o", str(bag))
    recorder.wait_for_line("Recording to")

    def nodes(*flags: str) -> list[str]:
        code, output = run_to_end("ros2", "node", "list", *flags)
        assert code == 0, output
        return output.split()

    # Both nodes share one participant: a listing that knows one knows the other.
    wait_until(lambda: "/rosbag2_recorder" in nodes(), timeout=60, interval=0.5,
               message="/rosbag2_recorder in `ros2 node list`")
    assert "/_rosbag2_recorder_inbox" not in nodes()
    wait_until(lambda: {"/rosbag2_recorder", "/_rosbag2_recorder_inbox"} <= set(nodes("-a")), timeout=60,
               interval=0.5, message="the recorder and its hidden inbox node in `ros2 node list -a`")
    before_ns = time.time_ns()
    code, output = burst(300)
    assert code == 0, output
    assert recorder.stop(signal.SIGINT) == 0, recorder.output
    after_ns = time.time_ns()
    stamps = [m.timestamp_ns for m in BagReader(bag).messages(["/burst"])]
    assert len(stamps) == 300
    assert before_ns <= stamps[0] and stamps[-1] <= after_ns
    assert stamps == sorted(stamps)
    texts = [deserialize_message(m.data, String).data for m in BagReader(bag).messages(["/burst"])]
    assert texts == [f"burst {k}" for k in range(300)]


def test_sigkill_then_reindex_recovers_the_messages_so_far(start, tmp_path: Path) -> None:
    bag = tmp_path / "bag"
    recorder = start("ros2", "bag", "record", "/burst", "-o", str(bag))
    recorder.wait_for_line("Recording to")
    code, output = burst(250)
    assert code == 0, output
    wait_until(lambda: recoverable(bag / "bag_0.mcap", "/burst") == 250, timeout=10, message="flush to disk")
    recorder.stop(signal.SIGKILL)

    code, info = run_to_end("ros2", "bag", "info", str(bag))
    assert code == 1 and "metadata.yaml" in info and "reindex" in info and "Traceback" not in info
    code, output = run_to_end("ros2", "bag", "reindex", str(bag))
    assert code == 0, output
    assert "bag_0.mcap: 250 messages, repaired" in output
    code, info = run_to_end("ros2", "bag", "info", str(bag))
    assert code == 0 and counts(info) == {"/burst": 250}, info
    assert len(list(BagReader(bag).messages())) == 250


def make_bag(path: Path, chatter_times_s: list[float], latched_layout: bool = False) -> Path:
    """A bag written with the library: /chatter (volatile) and optionally /layout (latched) at t=0."""
    writer = BagWriter(path)
    writer.add_topic(TopicInfo("/chatter", "std_msgs/msg/String", [qos.profile()]),
                     full_definition("std_msgs/msg/String"))
    if latched_layout:
        writer.add_topic(TopicInfo("/layout", "std_msgs/msg/String", [qos.LATCHED]),
                         full_definition("std_msgs/msg/String"))
        writer.write("/layout", T0, serialize_message(String(data="layout v1")))
    for i, seconds in enumerate(chatter_times_s):
        writer.write("/chatter", T0 + int(seconds * 1e9), serialize_message(String(data=f"hello {i}")))
    writer.close()
    return path


def test_play_publishes_messages_and_clock_from_recorded_time(start, tmp_path: Path) -> None:
    bag = make_bag(tmp_path / "bag", [0.05 * i for i in range(20)])
    start("ros2", "bag", "play", str(bag), "--loop", "--clock", "20")
    code, output = run_to_end("ros2", "topic", "echo", "/chatter", "--once", "--timeout", "20")
    assert code == 0 and re.search(r"data: hello \d+", output), output
    code, output = run_to_end("ros2", "topic", "echo", "/clock", "--once", "--timeout", "20")
    assert code == 0, output
    seconds = int(re.search(r"sec: (\d+)", output).group(1))
    assert T0 // 10**9 <= seconds <= T0 // 10**9 + 1


def test_play_remaps_and_filters_topics(start, tmp_path: Path) -> None:
    bag = make_bag(tmp_path / "bag", [0.05 * i for i in range(20)], latched_layout=True)
    player = start("ros2", "bag", "play", str(bag), "--loop", "--topics", "/chatter",
                   "--remap", "/chatter:=/renamed", "--rate", "2")
    code, output = run_to_end("ros2", "topic", "echo", "/renamed", "--once", "--timeout", "20")
    assert code == 0 and "data: hello" in output, output
    assert "/layout" not in player.output


def test_latched_topic_replays_latched_to_a_late_subscriber(start, tmp_path: Path) -> None:
    bag = make_bag(tmp_path / "bag", [60.0], latched_layout=True)  # the player stays up 60 s
    player = start("ros2", "bag", "play", str(bag))
    player.wait_for_line("Published first message on '/layout'")
    code, output = run_to_end("ros2", "topic", "echo", "/layout", "--once", "--timeout", "20")
    assert code == 0 and "data: layout v1" in output, output


def test_fast_play_into_a_slow_subscriber_loses_nothing(start, tmp_path: Path) -> None:
    """A reliable topic replayed ``--fast`` waits for a subscriber that is behind instead of dropping samples.

    8000 messages outrun a 0.2 ms-per-message reader's DDS history: a keep-last
    writer (depth 1000) would overwrite about a third of them unacknowledged.
    The player's exit is the synchronisation: it exits 0 only once every
    message is acknowledged, however long the machine takes; the waits'
    timeouts only catch a hang (they extend while output or messages arrive).
    """
    count = 8000
    bag = make_bag(tmp_path / "bag", [1e-4 * i for i in range(count)])
    ros = RosTestNode("slow_subscriber")
    received: list[str] = []

    def slow(message: String) -> None:
        received.append(message.data)
        time.sleep(0.0002)  # the work a slow subscriber does per message, not synchronisation

    try:
        ros.node.create_subscription(String, "/chatter", slow, QoSProfile(
            history=HistoryPolicy.KEEP_ALL, reliability=ReliabilityPolicy.RELIABLE))
        player = start("ros2", "bag", "play", str(bag), "--fast", "--wait-for-subscribers")
        assert player.wait(timeout=300) == 0, player.output
        assert "ERROR" not in player.output, player.output
        # Acknowledged means in the subscription's DDS history; the callback may still be taking them.
        wait_until(lambda: len(received) >= count, timeout=30, progress=lambda: len(received),
                   message=lambda: f"{len(received)} of {count} messages")
        assert received == [f"hello {i}" for i in range(count)]
    finally:
        ros.close()


# A reliable keep-all subscriber that freezes its whole process (DDS threads included) on its first
# message: from then on it acknowledges nothing, but stays matched until DDS's lease (20 s) drops it.
STUCK_SUBSCRIBER = """
import os, signal, rclpy
from rclpy.node import Node
from rclpy.qos import HistoryPolicy, QoSProfile, ReliabilityPolicy
from std_msgs.msg import String
frozen = []
def freeze(message):
    if not frozen:
        frozen.append(message.data)
        print(f"received {message.data}; stopping", flush=True)
        os.kill(os.getpid(), signal.SIGSTOP)
rclpy.init()
node = Node("stuck_subscriber")
node.create_subscription(String, "/chatter", freeze,
                         QoSProfile(history=HistoryPolicy.KEEP_ALL, reliability=ReliabilityPolicy.RELIABLE))
print("subscribed", flush=True)
rclpy.spin(node)
"""


def play_into_a_stuck_subscriber(start, bag: Path, *options: str) -> tuple[int, str]:
    """``ros2 bag play`` (exit status, output) with a subscriber that stops acknowledging at its first message."""
    subscriber = start(sys.executable, "-c", STUCK_SUBSCRIBER)
    try:
        subscriber.wait_for_line("subscribed")
        player = start("ros2", "bag", "play", str(bag), "--wait-for-subscribers", *options)
        subscriber.wait_for_line("stopping")
        return player.wait(timeout=60), player.output
    finally:
        os.kill(subscriber.pid, signal.SIGCONT)  # so that the teardown's SIGINT can end it


def test_a_subscriber_that_stops_acknowledging_fails_the_playback(start, tmp_path: Path) -> None:
    """The player stops, says what is at stake and exits 1 instead of dropping the rest silently.

    Exit status 1 also shows it gave up on its own, well before DDS's lease
    would have dropped the frozen subscriber (after which everything would
    count as acknowledged and the player would exit 0).
    """
    bag = make_bag(tmp_path / "bag", [1e-5 * i for i in range(20000)])
    code, output = play_into_a_stuck_subscriber(start, bag, "--fast", "--wait-for-all-acked", "1000")
    assert code == 1, output
    error = re.search(r"ERROR.*'/chatter': up to (\d+) messages not acknowledged after 1000 ms without any "
                      r"acknowledgement, playback stopped after (\d+) messages; .*--wait-for-all-acked", output)
    assert error and 0 < int(error.group(1)) <= int(error.group(2)) < 20000, output
    assert "Playback finished" not in output, output


@pytest.mark.parametrize(("timeout_ms", "why"), [
    ("1000", "at the end of playback, after 1000 ms without any acknowledgement"),
    ("-1", "at the end of playback (--wait-for-all-acked -1 does not wait for them)"),
])
def test_messages_unacknowledged_at_the_end_fail_the_playback(start, tmp_path: Path, timeout_ms, why) -> None:
    """Fewer messages than a window: all 50 are at stake when the subscriber freezes, with or without a wait.

    The bag holds the last 49 back long enough for the frozen subscriber's
    first message to have stopped it: then none of them can be acknowledged.
    """
    bag = make_bag(tmp_path / "bag", [0.0] + [scaled(1.0)] * 49)
    code, output = play_into_a_stuck_subscriber(start, bag, "--wait-for-all-acked", timeout_ms)
    assert code == 1, output
    assert "Playback finished: 50 messages published" in output, output
    assert re.search(rf"ERROR.*'/chatter': up to 50 messages not acknowledged {re.escape(why)}", output), output


def test_player_stops_after_the_last_message(tmp_path: Path) -> None:
    bag = make_bag(tmp_path / "bag", [0.01 * i for i in range(50)])
    code, output = run_to_end("ros2", "bag", "play", str(bag), "--rate", "5", timeout=30)
    assert code == 0 and "Playback finished: 50 messages published" in output, output


@pytest.mark.parametrize("damage", ["no_metadata", "bad_metadata", "truncated_mcap", "not_mcap"])
def test_cli_reports_broken_bags_without_traceback(tmp_path: Path, damage: str) -> None:
    bag = make_bag(tmp_path / "bag", [0.0, 0.1])
    mcap_file = bag / "bag_0.mcap"
    if damage == "no_metadata":
        (bag / "metadata.yaml").unlink()
    elif damage == "bad_metadata":
        (bag / "metadata.yaml").write_text("rosbag2_bagfile_information: [\n")
    elif damage == "truncated_mcap":
        mcap_file.write_bytes(mcap_file.read_bytes()[:100])
    else:
        mcap_file.write_text("not an mcap file")
    for verb in ("info", "play"):
        code, output = run_to_end("ros2", "bag", verb, str(bag))
        assert code != 0, output
        assert "Traceback" not in output
        assert ("metadata.yaml" if "metadata" in damage else "bag_0.mcap") in output
