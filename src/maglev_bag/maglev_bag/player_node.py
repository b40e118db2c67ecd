"""``player``: replays a rosbag2 directory, publishing the recorded CDR bytes.

Each topic is published with a QoS derived from the offers stored in the
bag (latched topics are published transient-local again). Timing follows
the recorded receive times scaled by ``rate`` (or no waiting with
``fast``); ``clock`` > 0 publishes ``/clock`` with the playback time. A
volatile topic's first messages are lost to a subscriber that has not yet
matched the player's new publisher, so ``wait_for_subscribers`` holds the
playback until every replayed topic has one (rosbag's
``--wait-for-subscribers``; what a test feeding a running node from the
first message needs).

Reliable topics are published keep-all and under flow control, so a slow
subscriber holds the playback back instead of losing samples (and a late
joiner of a latched topic may get more history than the recorded depth).
rclpy only tells whether *every* sample is acknowledged
(``wait_for_all_acked``), so each reliable publisher counts the messages
published since that was last true; when the count reaches
:data:`ACK_WINDOW`, playback waits until the window is acknowledged. A
subscriber that keeps acknowledging is waited for however long that takes
on the machine of the day: ``wait_acked_timeout`` (ms, ``ros2 bag play
--wait-for-all-acked``) bounds only the time *without progress*, i.e.
without a window (or, at the end, the last partial window) being
acknowledged. 0 waits as long as it takes; -1 does not wait at the end (it
checks once), while a stall during playback is still bounded by the
default :data:`DEFAULT_ACKED_TIMEOUT_MS`. Best-effort topics are never
waited for (nothing is acknowledged; ``wait_for_all_acked`` returns True
at once).

Ending with messages not acknowledged (a subscriber stuck or gone, at the
end or stalled mid-playback) is never silent: the player logs an ERROR per
topic with the number of messages at stake ("up to N": those published
since the last complete acknowledgement) and exits 1. The playback runs in
its own thread so the executor stays free; when it ends with everything
acknowledged (and not looping) the process exits 0.

A Fast DDS reader acknowledges only when a writer's heartbeat asks, every
3 s by default, so each window would cost 3 s: :func:`prompt_acknowledgements`
makes the player's writers heartbeat every :data:`HEARTBEAT_PERIOD_NS`
(unless the user has a Fast DDS profile file of their own).
"""

from __future__ import annotations

import contextlib
import math
import os
import tempfile
import threading
import time
from collections import deque
from collections.abc import Iterator, Sequence
from pathlib import Path

from builtin_interfaces.msg import Time
from rclpy.duration import Duration
from rclpy.impl.implementation_singleton import rclpy_implementation as _rclpy
from rclpy.node import Node
from rclpy.publisher import Publisher
from rclpy.qos import HistoryPolicy, QoSProfile, ReliabilityPolicy
from rosgraph_msgs.msg import Clock

from maglev_bag import qos
from maglev_bag.errors import BagError
from maglev_bag.reader import BagMessage, BagReader
from maglev_bag.ros_params import declare, declare_string_list, matching_qos, message_class
from maglev_bag_interfaces.srv import IsPaused, Pause, Resume, TogglePaused
from maglev_common.runtime import StartupError, request_stop, run_nodes

BEST_EFFORT_DEPTH = 1000  # samples a best-effort writer keeps (reliable ones keep all until acknowledged)
CLOCK_QOS = QoSProfile(depth=1, reliability=ReliabilityPolicy.BEST_EFFORT)
MATCH_POLL = 0.02  # s between looks at the publishers' matched subscriptions
UNMATCHED_REPORT = 10.0  # s of waiting for subscribers after which the player names the topics still without
PAUSE_POLL = 0.05  # s a wait for the next message sleeps at most, so a pause takes effect at once
DEFAULT_ACKED_TIMEOUT_MS = 10_000  # how long the player waits without any acknowledgement before giving up
# Messages a reliable publisher may publish before playback waits for their acknowledgement. Measured
# (2 cores, a Python subscriber, 20 000 messages --fast): 50: 1700-2700 msg/s, 100: 1400-2400,
# 200: 900-1300, 500-1000: 800-1000 (big bursts slow the reader down); much smaller windows pay the
# ~10 ms acknowledgement round trip too often (into a 0.2 ms/message subscriber, 25: 1200, 50: 2400).
# Far below the 5000 unacknowledged samples at which a Fast DDS keep-all writer refuses to publish.
ACK_WINDOW = 100
ACK_POLL = Duration(seconds=0.1)  # one wait for acknowledgements, between looks at the stop flag
NO_WAIT = Duration()  # wait_for_all_acked(0): only look whether all is acknowledged
FULL_HISTORY_RETRY = 0.005  # s before publishing again into a history full of unacknowledged samples
# Fast DDS's reliable readers acknowledge only when a heartbeat of the writer asks them to, and a writer
# heartbeats every 3 s by default. Measured wait for the acknowledgement of a burst: 3.0 s by default,
# 20 ms with a 20 ms period, 7-10 ms with 10 ms; no shorter below (the reader answers after 5 ms).
HEARTBEAT_PERIOD_NS = 10_000_000
PROFILE_VARIABLES = ("FASTDDS_DEFAULT_PROFILES_FILE", "FASTRTPS_DEFAULT_PROFILES_FILE")
PROFILE_FILES = ("DEFAULT_FASTDDS_PROFILES.xml", "DEFAULT_FASTRTPS_PROFILES.xml")  # read from the working directory
WRITER_PROFILE = f"""<?xml version="1.0" encoding="UTF-8"?>
<dds xmlns="http://www.eprosima.com">
  <profiles>
    <data_writer profile_name="maglev_bag_player" is_default_profile="true">
      <times>
        <heartbeat_period><sec>0</sec><nanosec>{HEARTBEAT_PERIOD_NS}</nanosec></heartbeat_period>
      </times>
    </data_writer>
  </profiles>
</dds>
"""
RESUME_TYPE = "maglev_bag_interfaces/srv/Resume"
ADVICE = ("a subscriber is stuck or gone; if it is only slow, raise --wait-for-all-acked "
          "(ms without any acknowledgement) or give 0 to wait as long as it takes")


class AckWindow:
    """What one reliable publisher has published since its subscribers last acknowledged everything.

    rclpy gives no count of unacknowledged samples, only "all acknowledged"
    (``wait_for_all_acked``); the messages published since that was last
    true are an upper bound of those in flight, and waiting whenever the
    bound reaches :data:`ACK_WINDOW` turns every acknowledged window into
    visible progress of the subscribers.
    """

    def __init__(self, topic: str, publisher: Publisher) -> None:
        self.topic = topic
        self.publisher = publisher
        self.unacked = 0

    def acked(self, timeout: Duration) -> bool:
        """Whether every subscriber acknowledged every sample, waiting up to ``timeout`` (0: just look)."""
        if self.unacked and not self.publisher.wait_for_all_acked(timeout):
            return False
        self.unacked = 0
        return True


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
        duration = float(declare(self, "playback_duration", -1.0))  # rosbag2's: negative = the whole bag
        self._duration_ns = int(duration * 1e9) if duration >= 0 else None
        self._playing = threading.Event()
        if not bool(declare(self, "start_paused", False)):
            self._playing.set()
        self._acked_timeout_ms = int(declare(
            self, "wait_acked_timeout", DEFAULT_ACKED_TIMEOUT_MS, lambda v: v >= -1,
            "must be >= -1 ms without acknowledgement (-1: do not wait at the end, 0: wait as long as it takes)"))
        # -1 is about the end only: during playback a window must still be acknowledged to go on losslessly.
        self._stall_ms = self._acked_timeout_ms if self._acked_timeout_ms >= 0 else DEFAULT_ACKED_TIMEOUT_MS
        try:
            self._reader = BagReader(path)
        except BagError as error:
            raise StartupError(str(error)) from None
        self._replayed = self._select(declare_string_list(self, "topics"))
        self._outputs: dict[str, Publisher] = {}
        self._windows: dict[str, AckWindow] = {}  # reliable topics only: best-effort ones acknowledge nothing
        for name in self._replayed:
            self._add_output(name)
        self._clock = self.create_publisher(Clock, "/clock", CLOCK_QOS) if clock_hz else None
        self._clock_period = 1.0 / clock_hz if clock_hz else 0.0
        self._stop = threading.Event()
        self._announced: set[str] = set()
        self._held_back = False
        self.played = 0
        self._add_services()
        if not self._playing.is_set():
            self.get_logger().info(f"Playback paused at start; resume it with `ros2 service call "
                                   f"{self.get_fully_qualified_name()}/resume {RESUME_TYPE}`")
        self._thread = threading.Thread(target=self._run, name="playback", daemon=True)
        self._thread.start()

    def _add_services(self) -> None:
        """rosbag2's pause/resume/toggle_paused/is_paused services, under the node's name."""
        def pause(_request: object, response: object) -> object:
            self._set_playing(False)
            return response

        def resume(_request: object, response: object) -> object:
            self._set_playing(True)
            return response

        def toggle(_request: object, response: object) -> object:
            self._set_playing(not self._playing.is_set())
            return response

        def is_paused(_request: object, response: IsPaused.Response) -> IsPaused.Response:
            response.paused = not self._playing.is_set()
            return response

        for kind, name, handler in ((Pause, "pause", pause), (Resume, "resume", resume),
                                    (TogglePaused, "toggle_paused", toggle), (IsPaused, "is_paused", is_paused)):
            self.create_service(kind, f"~/{name}", handler)

    def _set_playing(self, playing: bool) -> None:
        if playing != self._playing.is_set():
            (self._playing.set if playing else self._playing.clear)()
            self.get_logger().info("Playback resumed" if playing else "Playback paused")

    def _select(self, wanted: list[str]) -> list[str]:
        recorded = self._reader.topics
        names = [t if t.startswith("/") else f"/{t}" for t in wanted] or list(recorded)
        unknown = [t for t in names if t not in recorded]
        if unknown:
            raise StartupError(f"parameter 'topics': not in the bag: {', '.join(unknown)}")
        return names

    def _add_output(self, topic: str) -> None:
        """The topic's publisher, and its acknowledgement window if it is reliable."""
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
        self._outputs[topic] = self.create_publisher(cls, topic, profile)
        if profile.reliability == ReliabilityPolicy.RELIABLE:
            self._windows[topic] = AckWindow(topic, self._outputs[topic])

    # -- playback thread -------------------------------------------------------

    def _subscribers_matched(self) -> bool:
        """Wait until every replayed topic has a matched subscription; False if stopped first."""
        unmatched = list(self._outputs)
        self.get_logger().info(f"Waiting for subscribers on {len(unmatched)} topic(s)...")
        report_at = time.monotonic() + UNMATCHED_REPORT
        while unmatched:
            unmatched = [t for t in unmatched if self._outputs[t].get_subscription_count() == 0]
            if unmatched and time.monotonic() >= report_at:
                report_at = math.inf
                self.get_logger().warning(f"Still no subscriber after {UNMATCHED_REPORT:.0f} s on: "
                                          f"{', '.join(unmatched)}; playback starts once each has one")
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
                self._finish()
        except BagError as error:
            self.get_logger().error(str(error))
            request_stop(1, "bag unreadable")

    def _finish(self) -> None:
        """Exit 0 once every sample is acknowledged, 1 (saying what is at stake) if they stop coming."""
        pending = [window for window in self._windows.values() if window.unacked]
        if self._acked_timeout_ms < 0:  # rosbag2's "do not wait", but not blind: one look
            pending = [window for window in pending if not window.acked(NO_WAIT)]
            why = "at the end of playback (--wait-for-all-acked -1 does not wait for them)"
        else:
            pending = self._await_acks(pending, self._acked_timeout_ms)
            why = f"at the end of playback, after {self._acked_timeout_ms} ms without any acknowledgement"
        if self._stop.is_set():
            return
        if pending:
            self._report(pending, why)
            self._give_up()
        else:
            request_stop(0, "playback finished")

    def _await_acks(self, windows: list[AckWindow], timeout_ms: int) -> list[AckWindow]:
        """Wait until each window is acknowledged; those still pending once stopped or stalled.

        Stalled means ``timeout_ms`` (0: never) without any window completing:
        the wait lasts as long as the subscribers make progress, however slow
        the machine, and ends soon after they stop.
        """
        limit = timeout_ms / 1000.0 if timeout_ms > 0 else math.inf
        progress = time.monotonic()
        pending = [window for window in windows if window.unacked]
        while pending and not self._stop.is_set():
            still = [window for window in pending if not window.acked(ACK_POLL)]
            now = time.monotonic()
            if len(still) < len(pending):
                progress = now
            elif now - progress >= limit:
                break
            else:
                self._note_held_back(still)
            pending = still
        return pending

    def _note_held_back(self, pending: list[AckWindow]) -> None:
        """Say once that playback is held back: a --fast run that slows down is the subscribers' doing."""
        if not self._held_back:
            self._held_back = True
            topics = ", ".join(f"'{window.topic}'" for window in pending)
            self.get_logger().info(f"A subscriber of {topics} is behind; playback waits for its acknowledgements")

    def _report(self, pending: list[AckWindow], why: str) -> None:
        """An ERROR per topic: how many messages its subscribers may not have, and what to do about it."""
        for window in pending:
            self.get_logger().error(f"'{window.topic}': up to {window.unacked} messages not acknowledged {why}; "
                                    f"{ADVICE}")

    def _give_up(self) -> None:
        """End playback and the process with status 1: a caller relying on status 0 must not miss the loss."""
        self._stop.set()
        request_stop(1, "messages not acknowledged")

    def _play_once(self) -> None:
        start_ns = self._reader.metadata.starting_time_ns + self._offset_ns
        end_ns = start_ns + self._duration_ns if self._duration_ns is not None else math.inf
        self._wall_start = time.monotonic()
        self._next_clock = self._wall_start
        if not self._hold_while_paused():
            return
        for message in self._latched_before(start_ns):
            if not self._publish(message):
                return
        for message in self._reader.messages(self._replayed, start_ns):
            if message.timestamp_ns > end_ns:
                return
            if not self._wait_until((message.timestamp_ns - start_ns) / 1e9 / self._rate, start_ns) \
                    or not self._publish(message):
                return

    def _latched_before(self, start_ns: int) -> list[BagMessage]:
        """The latched topics' last messages (up to their depth) before ``start_ns``, oldest first.

        A transient-local topic's last message holds from then on (a layout, an
        alarm level): playback from an offset delivers it first, as the recording
        network would have to a subscriber that joined at that moment.
        """
        if not self._offset_ns:
            return []
        kept: dict[str, deque[BagMessage]] = {}
        for topic in self._replayed:
            offered = self._reader.topics[topic].offered_qos_profiles
            if qos.all_have(offered, "durability", "transient_local"):
                kept[topic] = deque(maxlen=max(1, *(int(p.get("depth") or 0) for p in offered)))
        for message in self._reader.messages(list(kept), None) if kept else []:
            if message.timestamp_ns >= start_ns:
                break
            kept[message.topic].append(message)
        return sorted((m for queue in kept.values() for m in queue), key=lambda m: m.timestamp_ns)

    def _hold_while_paused(self) -> bool:
        """Wait while paused, moving the playback's wall-clock origin on by the pause; False once stopped."""
        if self._playing.is_set():
            return not self._stop.is_set()
        began = time.monotonic()
        while not self._playing.wait(MATCH_POLL):
            if self._stop.is_set():
                return False
        self._wall_start += time.monotonic() - began
        return not self._stop.is_set()

    def _wait_until(self, offset: float, start_ns: int) -> bool:
        """Sleep until ``offset`` s of playback (unless fast or paused), ticking /clock; False once stopped."""
        while True:
            if not self._hold_while_paused():
                return False
            now, target = time.monotonic(), self._wall_start + offset
            if self._clock is not None and now >= self._next_clock:
                bag_ns = start_ns + int((now - self._wall_start) * self._rate * 1e9)
                self._clock.publish(Clock(clock=_time_msg(bag_ns)))
                self._next_clock = max(self._next_clock + self._clock_period, now)
            if self._fast or now >= target:
                return not self._stop.is_set()
            wake = min(target, self._next_clock) if self._clock is not None else target
            if self._stop.wait(min(max(0.0, wake - now), PAUSE_POLL)):
                return False

    def _publish(self, message: BagMessage) -> bool:
        """Publish one message, once its reliable subscribers caught up with a full window; False to stop."""
        window = self._windows.get(message.topic)
        if window is not None and window.unacked >= ACK_WINDOW and not self._window_acked(window):
            return False
        if not self._send(self._outputs[message.topic], window, message.data):
            return False
        self.played += 1
        if window is not None:
            window.unacked += 1
        if message.topic not in self._announced:
            self._announced.add(message.topic)
            self.get_logger().info(f"Published first message on '{message.topic}'")
        return True

    def _send(self, publisher: Publisher, window: AckWindow | None, data: bytes) -> bool:
        """``publish``, again while a reliable writer's history is full of unacknowledged samples; False to stop."""
        while True:
            try:
                publisher.publish(data)
                return True
            except _rclpy.RCLError:  # Fast DDS's keep-all limit (5000 in flight): wait for room
                if window is not None and not self._window_acked(window):
                    return False
                if not self.context.ok() or self._stop.wait(FULL_HISTORY_RETRY):
                    return False

    def _window_acked(self, window: AckWindow) -> bool:
        """Hold playback until ``window`` is acknowledged; False (the process ends) if stalled or stopped.

        Giving up also reports the other reliable topics whose last messages
        are not acknowledged yet: ending the process takes them along too.
        """
        pending = self._await_acks([window], self._stall_ms)
        if pending and not self._stop.is_set():
            self._report(pending, f"after {self._stall_ms} ms without any acknowledgement, "
                                  f"playback stopped after {self.played} messages")
            others = [other for other in self._windows.values() if other is not window and not other.acked(NO_WAIT)]
            self._report(others, "when playback stopped")
            self._give_up()
        return not pending

    def close(self) -> None:
        self._stop.set()
        self._thread.join(timeout=5.0)


def _time_msg(nanoseconds: int) -> Time:
    sec, nanosec = divmod(nanoseconds, 10**9)
    return Time(sec=sec, nanosec=nanosec)


def _fast_dds_configured_elsewhere() -> bool:
    """Whether another RMW runs, or the user gave Fast DDS a profile file: then theirs stays in charge."""
    return not os.environ.get("RMW_IMPLEMENTATION", "rmw_fastrtps_cpp").startswith("rmw_fastrtps") or \
        any(os.environ.get(name) for name in PROFILE_VARIABLES) or any(Path(f).is_file() for f in PROFILE_FILES)


@contextlib.contextmanager
def prompt_acknowledgements() -> Iterator[None]:
    """Make Fast DDS heartbeat every :data:`HEARTBEAT_PERIOD_NS` while this process's participant is created.

    Through a profile file for the process (rclpy cannot set DDS times; Fast
    DDS reads the file when the participant is created, inside ``run_nodes``),
    unless :func:`_fast_dds_configured_elsewhere`.
    """
    if _fast_dds_configured_elsewhere():
        yield
        return
    descriptor, name = tempfile.mkstemp(prefix="maglev-bag-player-", suffix=".xml")
    try:
        with os.fdopen(descriptor, "w") as file:
            file.write(WRITER_PROFILE)
        os.environ[PROFILE_VARIABLES[0]] = name
        yield
    finally:
        os.environ.pop(PROFILE_VARIABLES[0], None)
        Path(name).unlink(missing_ok=True)


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of ``ros2 run maglev_bag player`` (and ``ros2 bag play``)."""
    with prompt_acknowledgements():
        return run_nodes(lambda _args: [Player()], argv)
