"""Benchmark of the bag tools: recorder throughput without loss, player throughput.

Recorder: ``publish_burst`` processes publish as fast as they can (reliable,
keep-all) on their own topics while ``ros2 bag record`` records them; the
figure is the messages (and MB) per second the publishers achieved while
every message still reached the bag (loss is reported, not hidden).
Player: a library-written bag of small messages replayed with ``--fast``.
Writer: microseconds per message of the bag library's MCAP writer, in this
process, against the ``mcap`` package's ``Writer`` on the same messages in
the same run (the unit that moves with the machine).
Run with the workspace sourced (``source scripts/env.sh``); writes
bench/results/bag.json next to this script.
"""

from __future__ import annotations

import io
import json
import os
import platform
import re
import signal
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from rclpy.serialization import serialize_message
from std_msgs.msg import String

from maglev_bag import BagReader, BagWriter, TopicInfo, full_definition, qos

RESULTS = Path(__file__).resolve().parent / "results" / "bag.json"
ENV = {**os.environ, "PYTHONUNBUFFERED": "1", "ROS_AUTOMATIC_DISCOVERY_RANGE": "LOCALHOST",
       "ROS_DOMAIN_ID": os.environ.get("MAGLEV_BENCH_DOMAIN_ID", "97")}


def _start(*command: str) -> subprocess.Popen:
    return subprocess.Popen(command, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, env=ENV)


def _wait_for(process: subprocess.Popen, pattern: str, timeout: float = 30.0) -> str:
    deadline = time.monotonic() + timeout
    assert process.stdout is not None
    while time.monotonic() < deadline:
        line = process.stdout.readline()
        if not line and process.poll() is not None:
            break
        if re.search(pattern, line):
            return line
    raise RuntimeError(f"no '{pattern}' from {process.args}")


def bench_recorder(work: Path, publishers: int, count: int, payload: int) -> dict:
    """Record ``publishers`` x ``count`` messages of ``payload`` extra bytes; rate and loss."""
    bag = work / f"rec_{publishers}x{count}_{payload}"
    recorder = _start("ros2", "bag", "record", "-e", "^/bench", "-o", str(bag))
    try:
        _wait_for(recorder, "Recording to")
        bursts = [_start("ros2", "run", "maglev_bag", "publish_burst", "--ros-args", "-p", f"topic:=/bench{i}",
                         "-p", f"count:={count}", "-p", f"payload:={payload}") for i in range(publishers)]
        elapsed = [float(re.search(r"in ([\d.]+) s", _wait_for(b, "published \\d+ messages", 120)).group(1))
                   for b in bursts]
        for process in bursts:
            process.wait(timeout=30)
    finally:
        recorder.send_signal(signal.SIGINT)
        recorder.wait(timeout=30)
    recorded = BagReader(bag).metadata.message_count
    sent = publishers * count
    seconds = max(elapsed)
    size = len(serialize_message(String(data="burst 0" + "x" * payload)))
    return {"publishers": publishers, "messages": sent, "recorded": recorded, "lost": sent - recorded,
            "message_bytes": size, "seconds": round(seconds, 3), "messages_per_s": round(sent / seconds),
            "mb_per_s": round(sent * size / seconds / 1e6, 2), "bag_bytes": BagReader(bag).size()}


def bench_player(work: Path, count: int) -> dict:
    """Replay ``count`` small messages as fast as possible."""
    bag = work / "play"
    writer = BagWriter(bag)
    writer.add_topic(TopicInfo("/bench_play", "std_msgs/msg/String", [qos.profile()]),
                     full_definition("std_msgs/msg/String"))
    data = serialize_message(String(data="hello"))
    for i in range(count):
        writer.write("/bench_play", 1_700_000_000_000_000_000 + i * 1000, data)
    writer.close()
    player = _start("ros2", "bag", "play", str(bag), "--fast")
    line = _wait_for(player, "Playback finished", 300)
    player.wait(timeout=30)
    seconds = float(re.search(r"in ([\d.]+) s", line).group(1))
    return {"messages": count, "seconds": round(seconds, 3), "messages_per_s": round(count / seconds)}


def writer_us_per_message(payload: int, count: int = 50000) -> dict:
    """Per-message cost of writing lz4 chunks: ours against the ``mcap`` package's Writer, same messages."""
    from mcap.writer import CompressionType, Writer

    from maglev_bag.mcapwriter import McapWriter

    data = bytes(payload)

    def timed(writer: object) -> float:
        writer.start(profile="ros2", library="bench")
        schema = writer.register_schema(name="std_msgs/msg/String", encoding="ros2msg", data=b"string data")
        channel = writer.register_channel(topic="/bench", message_encoding="cdr", schema_id=schema, metadata={})
        started = time.perf_counter()
        for k in range(count):
            writer.add_message(channel_id=channel, log_time=k, data=data, publish_time=k, sequence=k)
        writer.finish()
        return (time.perf_counter() - started) / count * 1e6

    ours = timed(McapWriter(io.BytesIO(), "lz4", 768 * 1024))
    package = timed(Writer(io.BytesIO(), chunk_size=768 * 1024, compression=CompressionType.LZ4))
    return {"message_bytes": payload, "ours_us": round(ours, 2), "mcap_package_us": round(package, 2),
            "ratio": round(ours / package, 2)}


def main() -> int:
    with tempfile.TemporaryDirectory(prefix="maglev-bench-bag-") as tmp:
        work = Path(tmp)
        results = {
            "machine": {"cpus": os.cpu_count(), "python": platform.python_version()},
            "recorder": [bench_recorder(work, 1, 20000, 0), bench_recorder(work, 2, 10000, 0),
                         bench_recorder(work, 1, 5000, 10000)],
            "player_fast": bench_player(work, 50000),
            "writer_per_message": [writer_us_per_message(64), writer_us_per_message(1400)],
        }
    for row in results["recorder"]:
        print(f"record {row['publishers']} publisher(s) x {row['messages'] // row['publishers']} msgs of "
              f"{row['message_bytes']} B: {row['messages_per_s']} msg/s, {row['mb_per_s']} MB/s, lost {row['lost']}")
    play = results["player_fast"]
    print(f"play --fast {play['messages']} msgs: {play['messages_per_s']} msg/s")
    for row in results["writer_per_message"]:
        print(f"write {row['message_bytes']} B messages: {row['ours_us']} us each, the mcap package's Writer "
              f"{row['mcap_package_us']} us ({row['ratio']}x)")
    RESULTS.parent.mkdir(exist_ok=True)
    RESULTS.write_text(json.dumps(results, indent=2) + "\n")
    return 0 if all(row["lost"] == 0 for row in results["recorder"]) else 1


if __name__ == "__main__":
    sys.exit(main())
