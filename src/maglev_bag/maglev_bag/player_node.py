"""``player``: replays a rosbag2 directory, publishing the recorded CDR bytes.

Each topic is published with a QoS derived from the offers stored in the
bag (latched topics are published transient-local again). Timing follows
the recorded receive times scaled by ``rate`` (or no waiting with
``fast``); ``clock`` > 0 publishes ``/clock`` with the playback time. A
volatile topic's first messages are lost to a subscriber that has not yet
matched the player's new publisher, so ``wait_for_subscribers`` holds the
playback until every replayed topic has one (rosbag's
``--wait-for-subscribers``; what a test feeding a running node from the
first message needs). Reliable topics are published keep-all: a subscriber
that is slow, or whose side of the match completes after playback began,
holds the playback back instead of losing samples (so a late joiner of a
latched topic may get more history than the recorded depth). Its end
waits, up to ``wait_acked_timeout`` ms, until every subscriber has
acknowledged every sample: exiting earlier would take the samples still in
flight with the process. The playback runs in its own thread so the executor
stays free; when it ends (and not looping) the process exits 0.
"""

from __future__ import annotations

import math
import threading
import time
from collections.abc import Sequence

from builtin_interfaces.msg import Time
from rclpy.duration import Duration
from rclpy.impl.implementation_singleton import rclpy_implementation as _rclpy
from rclpy.node import Node
from rclpy.qos import HistoryPolicy, QoSProfile, ReliabilityPolicy
from rosgraph_msgs.msg import Clock

from maglev_bag import qos
from maglev_bag.errors import BagError
from maglev_bag.reader import BagMessage, BagReader
from maglev_bag.ros_params import declare, declare_string_list, matching_qos, message_class
from maglev_common.runtime import StartupError, request_stop, run_nodes

BEST_EFFORT_DEPTH = 1000  # samples a best-effort writer keeps (reliable ones keep all until acknowledged)
CLOCK_QOS = QoSProfile(depth=1, reliability=ReliabilityPolicy.BEST_EFFORT)
MATCH_POLL = 0.02  # s between looks at the publishers' matched subscriptions
DEFAULT_ACKED_TIMEOUT_MS = 10_000  # how long the end of playback waits for acknowledgements
ACK_POLL = Duration(seconds=0.1)  # between looks at the stop flag while waiting for acknowledgements
FULL_HISTORY_RETRY = 0.005  # s before publishing again into a history full of unacknowledged samples


class Player(Node):
    """Publishes the messages of one bag, once or in a loop."""

    def __init__(self) -> None:
        super().__init__("rosbag2_player")
        path = str(declare(self, "bag", "", bool, "must name a bag directory"))
        self._rate = float(declare(self, "rate", 1.0, lambda v: v > 0, "must be > 0"))
        self._fast = bool(declare(self, "fast", False))
        self._loop = bool(declare(self, "loop", False))
        self._offset_ns = int(float(declare(self, "start_offset", 0.0, lambda v: v >= 0, "must be >= 0 s")) * 1e9)
        self._delay = float(declare(self, "delay", 0.0, lambda v: v >= 0, "must be >= 0 s"))
        clock_hz = float(declare(self, "clock", 0.0, lambda v: v >= 0, "must be >= 0 Hz (0: no /clock)"))
        self._wait_for_subscribers = bool(declare(self, "wait_for_subscribers", False))
        self._acked_timeout_ms = int(declare(self, "wait_acked_timeout", DEFAULT_ACKED_TIMEOUT_MS, lambda v: v >= -1,
                                             "must be >= -1 ms (-1: do not wait, 0: wait as long as it takes)"))
        try:
            self._reader = BagReader(path)
        except BagError as error:
            raise StartupError(str(error)) from None
        self._replayed = self._select(declare_string_list(self, "topics"))
        self._outputs = {name: self._publisher(name) for name in self._replayed}
        self._clock = self.create_publisher(Clock, "/clock", CLOCK_QOS) if clock_hz else None
        self._clock_period = 1.0 / clock_hz if clock_hz else 0.0
        self._stop = threading.Event()
        self._announced: set[str] = set()
        self._held_back = False
        self.played = 0
        self._thread = threading.Thread(target=self._run, name="playback", daemon=True)
        self._thread.start()

    def _select(self, wanted: list[str]) -> list[str]:
        recorded = self._reader.topics
        names = [t if t.startswith("/") else f"/{t}" for t in wanted] or list(recorded)
        unknown = [t for t in names if t not in recorded]
        if unknown:
            raise StartupError(f"parameter 'topics': not in the bag: {', '.join(unknown)}")
        return names

    def _publisher(self, topic: str) -> object:
        info = self._reader.topics[topic]
        try:
            cls = message_class(info.type)
        except LookupError as error:
            raise StartupError(f"cannot replay '{topic}': {error}") from None
        offered = info.offered_qos_profiles
        latched = qos.all_have(offered, "durability", "transient_local")
        depth = max(1, *(int(p.get("depth") or 0) for p in offered)) if latched else BEST_EFFORT_DEPTH
        profile = matching_qos(offered, depth, keep_all=True)
        if profile.reliability == ReliabilityPolicy.BEST_EFFORT:  # nothing is acknowledged: keep the last only
            profile.history = HistoryPolicy.KEEP_LAST
        return self.create_publisher(cls, topic, profile)

    # -- playback thread -------------------------------------------------------

    def _subscribers_matched(self) -> bool:
        """Wait until every replayed topic has a matched subscription; False if stopped first."""
        unmatched = list(self._outputs)
        self.get_logger().info(f"Waiting for subscribers on {len(unmatched)} topic(s)...")
        while unmatched:
            unmatched = [t for t in unmatched if self._outputs[t].get_subscription_count() == 0]
            if unmatched and self._stop.wait(MATCH_POLL):
                return False
        self.get_logger().info("Every replayed topic has a subscriber; starting playback")
        return True

    def _run(self) -> None:
        if self._wait_for_subscribers and not self._subscribers_matched():
            return
        started = time.monotonic()
        try:
            while not self._stop.is_set():
                if self._delay and self._stop.wait(self._delay):
                    return
                self._play_once()
                if not self._loop:
                    break
            if not self._stop.is_set():
                self.get_logger().info(f"Playback finished: {self.played} messages published "
                                       f"in {time.monotonic() - started:.3f} s")
                self._wait_for_acknowledgements()
                request_stop(0, "playback finished")
        except BagError as error:
            self.get_logger().error(str(error))
            request_stop(1, "bag unreadable")

    def _wait_for_acknowledgements(self) -> None:
        """Keep the process (and so the samples in flight) until every reliable subscriber has acknowledged."""
        if self._acked_timeout_ms < 0:
            return
        deadline = time.monotonic() + self._acked_timeout_ms / 1000.0 if self._acked_timeout_ms else math.inf
        pending = list(self._outputs.items())
        while pending and not self._stop.is_set():
            pending = [(topic, p) for topic, p in pending if not p.wait_for_all_acked(ACK_POLL)]
            if pending and time.monotonic() >= deadline:
                self.get_logger().warning(
                    f"after {self._acked_timeout_ms} ms, subscribers of {', '.join(t for t, _ in pending)} have not "
                    "acknowledged every message; they may miss the last ones (raise --wait-for-all-acked)")
                return

    def _play_once(self) -> None:
        start_ns = self._reader.metadata.starting_time_ns + self._offset_ns
        wall_start = time.monotonic()
        self._next_clock = wall_start
        for message in self._reader.messages(self._replayed, start_ns):
            target = wall_start + (message.timestamp_ns - start_ns) / 1e9 / self._rate
            if not self._wait_until(target, start_ns, wall_start):
                return
            self._publish(message)

    def _wait_until(self, target: float, start_ns: int, wall_start: float) -> bool:
        """Sleep until ``target`` (unless fast), ticking /clock meanwhile; False once stopped."""
        while True:
            now = time.monotonic()
            if self._clock is not None and now >= self._next_clock:
                bag_ns = start_ns + int((now - wall_start) * self._rate * 1e9)
                self._clock.publish(Clock(clock=_time_msg(bag_ns)))
                self._next_clock = max(self._next_clock + self._clock_period, now)
            if self._fast or now >= target:
                return not self._stop.is_set()
            wake = min(target, self._next_clock) if self._clock is not None else target
            if self._stop.wait(max(0.0, wake - now)):
                return False

    def _publish(self, message: BagMessage) -> None:
        publisher = self._outputs[message.topic]
        while True:
            try:
                publisher.publish(message.data)
                break
            except _rclpy.RCLError:  # a reliable writer's history is full of unacknowledged samples: wait for room
                if not self._held_back:
                    self._held_back = True
                    self.get_logger().info(f"A subscriber of '{message.topic}' is behind; playback waits for it")
                if not self.context.ok() or self._stop.wait(FULL_HISTORY_RETRY):
                    return
        self.played += 1
        if message.topic not in self._announced:
            self._announced.add(message.topic)
            self.get_logger().info(f"Published first message on '{message.topic}'")

    def close(self) -> None:
        self._stop.set()
        self._thread.join(timeout=5.0)


def _time_msg(nanoseconds: int) -> Time:
    sec, nanosec = divmod(nanoseconds, 10**9)
    return Time(sec=sec, nanosec=nanosec)


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of ``ros2 run maglev_bag player`` (and ``ros2 bag play``)."""
    return run_nodes(lambda _args: [Player()], argv)
