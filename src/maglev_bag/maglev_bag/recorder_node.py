"""``recorder``: records topics as raw CDR into a rosbag2 directory (MCAP storage).

Messages are never deserialized: the subscription hands over the CDR bytes
and they go to the bag as they are, stamped with the time the middleware
received them (kept increasing within a topic, so a message the middleware
repaired late keeps its place). The subscriptions live on a hidden node that no executor
watches, and a timer takes what has arrived every ``TAKE_PERIOD_S``: a
message then costs no wake-up of this process, which would otherwise compete
with the nodes it records for the CPU at every sample of a 1 kHz topic.
Topics are discovered by polling the
graph, so publishers that appear after the start are recorded too. Each
topic is subscribed with a QoS every publisher can serve (transient-local
when all publishers latch, so latched messages are captured) and the
publishers' offered QoS goes into the bag, so that a replay latches them
again. SIGINT/SIGTERM close the bag properly; a flush timer bounds what a
SIGKILL can lose (``ros2 bag reindex`` recovers the rest).
"""

from __future__ import annotations

import re
from collections.abc import Iterator, Sequence
from datetime import datetime

from rclpy.experimental import EventsExecutor
from rclpy.node import Node
from rclpy.subscription import Subscription

from maglev_bag import msgdef
from maglev_bag.errors import BagError
from maglev_bag.metadata import TopicInfo
from maglev_bag.ordering import merge_taken
from maglev_bag.ros_params import declare, declare_string_list, matching_qos, message_class, profile_dict
from maglev_bag.writer import BagWriter
from maglev_common.counting import PublisherMatches
from maglev_common.runtime import StartupError, run_nodes
from maglev_common.timers import create_timer

SUBSCRIPTION_DEPTH = 1000  # absorbs bursts while the writer is busy
TAKE_PERIOD_S = 0.01  # how often arrived messages are taken and written
INBOX_NODE = "_rosbag2_recorder_inbox"  # hidden (leading underscore): holds the subscriptions


def default_bag_name() -> str:
    """rosbag2's default output name."""
    return datetime.now().strftime("rosbag2_%Y_%m_%d-%H_%M_%S")


class Recorder(Node):
    """Subscribes to the selected topics and writes what arrives to a BagWriter."""

    def __init__(self) -> None:
        super().__init__("rosbag2_recorder")
        self._all = bool(declare(self, "all", False))
        self._names = {name if name.startswith("/") else f"/{name}" for name in declare_string_list(self, "topics")}
        self._regex = self._compile("regex", str(declare(self, "regex", "")))
        self._exclude = self._compile("exclude_regex", str(declare(self, "exclude_regex", "")))
        if not (self._all or self._names or self._regex):
            raise StartupError("nothing to record: set parameter 'all', 'topics' or 'regex'")
        output = str(declare(self, "output", "")) or default_bag_name()
        max_size = int(declare(self, "max_bag_size", 0, lambda v: v >= 0, "must be >= 0 bytes"))
        max_duration = float(declare(self, "max_bag_duration", 0.0, lambda v: v >= 0, "must be >= 0 s"))
        polling = float(declare(self, "polling_interval", 0.1, lambda v: v > 0, "must be > 0 s"))
        flush = float(declare(self, "flush_interval", 0.5, lambda v: v > 0, "must be > 0 s"))
        compression = str(declare(self, "compression", "zstd", lambda v: v in ("zstd", "lz4", "none"),
                                  "must be zstd, lz4 or none"))
        try:
            self._writer = BagWriter(output, max_bag_size=max_size,
                                     max_bag_duration_ns=int(max_duration * 1e9), compression=compression)
        except BagError as error:
            raise StartupError(str(error)) from None
        self._inbox = Node(INBOX_NODE, context=self.context)  # never added to an executor: polled
        self._recorded: dict[str, Subscription] = {}
        self._matches = PublisherMatches(self.get_logger())
        self._skipped: set[str] = set()
        self._closed = False
        self._last_stamp: dict[str, int] = {}  # per topic: its stamps increase in the order taken
        create_timer(self, polling, self._discover)
        create_timer(self, TAKE_PERIOD_S, self._take_arrived)
        create_timer(self, flush, self._writer.flush)
        self.get_logger().info(f"Recording to '{output}'; listening for topics...")
        self._discover()

    @staticmethod
    def _compile(name: str, pattern: str) -> re.Pattern[str] | None:
        try:
            return re.compile(pattern) if pattern else None
        except re.error as error:
            raise StartupError(f"parameter '{name}' is not a valid regular expression ({error}): {pattern!r}") from None

    def _wanted(self, topic: str) -> bool:
        """Named topics always; those of ``all``/``regex`` unless ``exclude_regex`` matches (rosbag2's rule)."""
        if topic in self._names:
            return True
        selected = self._all or bool(self._regex and self._regex.search(topic))
        return selected and not (self._exclude and self._exclude.search(topic))

    def _discover(self) -> None:
        """Subscribe to every wanted topic that has publishers and is not recorded yet."""
        self._report_matches()
        for topic, types in self.get_topic_names_and_types():
            if topic in self._recorded or topic in self._skipped or not self._wanted(topic):
                continue
            publishers = self.get_publishers_info_by_topic(topic)
            if publishers:
                self._subscribe(topic, types[0], publishers)

    def _report_matches(self) -> None:
        """Log when a recorded topic's reader connects to more publishers (its traffic reaches the bag)."""
        self._matches.report(self._recorded)

    def _subscribe(self, topic: str, type_name: str, publishers: Sequence[object]) -> None:
        try:
            cls = message_class(type_name)
        except LookupError as error:
            self._skipped.add(topic)
            self.get_logger().warning(f"not recording '{topic}': {error}")
            return
        offered = [profile_dict(p.qos_profile) for p in publishers]
        type_hash = str(getattr(publishers[0], "topic_type_hash", "") or "")
        self._writer.add_topic(TopicInfo(topic, type_name, offered, type_hash), self._definition(type_name))
        self._recorded[topic] = self._inbox.create_subscription(
            cls, topic, _taken_by_poll, matching_qos(offered, SUBSCRIPTION_DEPTH, keep_all=True), raw=True)
        self.get_logger().info(f"Subscribed to topic '{topic}'")

    def _take_arrived(self) -> None:
        """Write every message that has arrived, all topics merged by receive time (see ``maglev_bag.ordering``)."""
        taken = [(topic, [(info["received_timestamp"], data) for data, info in _take_all(subscription)])
                 for topic, subscription in self._recorded.items()]
        for stamp, topic, data in merge_taken(taken, self._last_stamp):
            self._writer.write(topic, stamp, data)

    def _definition(self, type_name: str) -> str:
        try:
            return msgdef.full_definition(type_name)
        except BagError as error:  # record anyway, as rosbag2 does; readers then lack the schema text
            self.get_logger().warning(str(error))
            return ""

    def close(self) -> None:
        """Finish the bag (summary, metadata.yaml) and report what was recorded."""
        if self._closed:
            return
        self._closed = True
        self._take_arrived()
        for subscription in self._recorded.values():
            self._inbox.destroy_subscription(subscription)
        self._inbox.destroy_node()
        metadata = self._writer.close()
        counts = ", ".join(f"{t.name}: {t.message_count}" for t in metadata.topics) or "no topics"
        self.get_logger().info(f"Recorded {metadata.message_count} messages in {len(metadata.files)} "
                               f"file(s) of '{self._writer.path}' ({counts})")


def _taken_by_poll(_data: bytes) -> None:
    """The inbox's subscriptions are drained by ``Recorder._take_arrived``, never called back."""


def _take_all(subscription: Subscription) -> Iterator[tuple[bytes, dict]]:
    """Take the subscription's waiting messages (serialized) with their message info."""
    with subscription.handle:
        while (taken := subscription.handle.take_message(subscription.msg_type, True)) is not None:
            yield taken


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of ``ros2 run maglev_bag recorder`` (and ``ros2 bag record``)."""
    return run_nodes(lambda _args: [Recorder()], argv, executor=EventsExecutor())
