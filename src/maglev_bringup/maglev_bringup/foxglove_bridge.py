"""``foxglove_bridge``: the maglev topics, live, on a Foxglove WebSocket server.

Thin by design: the subscriptions are raw (the CDR bytes are never
deserialized) and each message goes out unchanged on a ``cdr`` channel whose
``ros2msg`` schema (:mod:`maglev_bringup.live_view`) lets Foxglove or
Lichtblick decode it. Topics are found by polling the graph, as the recorder
does, so the bridge may start before or after the network, and each is
subscribed with a QoS every publisher serves (latched topics stay latched).

A latched topic (every publisher transient-local: the layout, the events,
the alarms) keeps its last messages here (up to ``LATCHED_MOST``: DDS
discovery does not carry a writer's history depth), and a client that
subscribes to it later gets them first, to itself alone: a viewer that
connects in the middle of a run sees the layout, the events so far and the
level each alarm source holds, as a late ROS reader would.
"""

from __future__ import annotations

import threading
import time
from collections import deque
from collections.abc import Sequence

import foxglove
from foxglove.websocket import ChannelView, Client, ServerListener
from rclpy.experimental import EventsExecutor
from rclpy.node import Node

from maglev_bag.ros_params import declare, declare_string_list, matching_qos, message_class, profile_dict
from maglev_bringup import live_view
from maglev_common.counting import PublisherMatches
from maglev_common.runtime import StartupError, run_nodes

SUBSCRIPTION_DEPTH = 1000
LATCHED_MOST = 1000  #: the most messages kept of one latched topic for late clients


class LatchedHistory(ServerListener):
    """The last messages of each latched topic, sent to each client that subscribes to it."""

    def __init__(self) -> None:
        self._lock = threading.Lock()  # the SDK calls on_subscribe from its own thread
        self._kept: dict[str, tuple[foxglove.Channel, deque[tuple[bytes, int]]]] = {}

    def keep(self, topic: str, channel: foxglove.Channel) -> None:
        with self._lock:
            self._kept[topic] = (channel, deque(maxlen=LATCHED_MOST))

    def log(self, topic: str, channel: foxglove.Channel, data: bytes, log_time: int) -> None:
        """Send to every subscribed client and, for a latched topic, keep for the later ones."""
        with self._lock:
            kept = self._kept.get(topic)
            if kept is not None:
                kept[1].append((data, log_time))
            channel.log(data, log_time=log_time)

    def on_subscribe(self, client: Client, channel: ChannelView) -> None:
        with self._lock:
            kept = self._kept.get(channel.topic)
            if kept is None:
                return
            for data, log_time in kept[1]:
                kept[0].log(data, log_time=log_time, sink_id=client.id)


class FoxgloveBridge(Node):
    """Relays the selected topics to every connected Foxglove client."""

    def __init__(self) -> None:
        super().__init__("foxglove_bridge")
        host = str(declare(self, "address", "127.0.0.1", bool, "must name an address to listen on"))
        port = int(declare(self, "port", 8765, lambda v: 0 <= v <= 65535, "must be a TCP port (0 = any free one)"))
        backlog = int(declare(self, "message_backlog", 4096, lambda v: v > 0, "must be > 0 messages"))
        self._log_time = str(declare(self, "log_time", "receive", lambda v: v in live_view.LOG_TIMES,
                                     f"must be one of {', '.join(live_view.LOG_TIMES)}"))
        polling = float(declare(self, "polling_interval", 0.1, lambda v: v > 0, "must be > 0 s"))
        self._topics = live_view.normalise_topics(declare_string_list(self, "topics"))
        self._relayed: dict[str, object] = {}
        self._matches = PublisherMatches(self.get_logger())
        self._skipped: set[str] = set()
        self._channels: list[foxglove.Channel] = []
        self._history = LatchedHistory()
        try:
            self._server = foxglove.start_server(name="maglev", host=host, port=port, message_backlog_size=backlog,
                                                 server_listener=self._history)
        except Exception as error:  # the SDK raises its own error types for a taken port or a bad address
            raise StartupError(f"cannot listen on {host}:{port}: {error}") from None
        self.get_logger().info(f"Foxglove WebSocket server on ws://{host}:{self._server.port} "
                               f"(log time: {self._log_time})")
        self.create_timer(polling, self._discover)
        self._discover()

    def _discover(self) -> None:
        """Relay every selected topic that has publishers and is not relayed yet."""
        self._report_matches()
        names_and_types = dict(self.get_topic_names_and_types())
        for topic in self._topics:
            if topic in self._relayed or topic in self._skipped or topic not in names_and_types:
                continue
            publishers = self.get_publishers_info_by_topic(topic)
            if publishers:
                self._relay(topic, names_and_types[topic][0], publishers)

    def _report_matches(self) -> None:
        """Log when a relayed topic's reader connects to more publishers (from then on its traffic flows)."""
        self._matches.report(self._relayed)

    def _relay(self, topic: str, type_name: str, publishers: Sequence[object]) -> None:
        try:
            cls = message_class(type_name)
            spec = live_view.channel_spec(topic, type_name)
        except (LookupError, live_view.LiveViewError) as error:
            self._skipped.add(topic)
            self.get_logger().warning(f"not relaying '{topic}': {error}")
            return
        schema = foxglove.Schema(name=spec.schema_name, encoding=live_view.SCHEMA_ENCODING, data=spec.schema_data)
        channel = foxglove.Channel(topic, schema=schema, message_encoding=live_view.MESSAGE_ENCODING)
        self._channels.append(channel)
        offered = [profile_dict(p.qos_profile) for p in publishers]
        if offered and all(o["durability"] == "transient_local" for o in offered):
            self._history.keep(topic, channel)

        def forward(data: bytes) -> None:
            self._history.log(topic, channel, data,
                              live_view.log_time_ns(self._log_time, spec, data, time.time_ns()))

        self._relayed[topic] = self.create_subscription(
            cls, topic, forward, matching_qos(offered, SUBSCRIPTION_DEPTH), raw=True)
        self.get_logger().info(f"Relaying topic '{topic}' ({spec.schema_name})")

    def close(self) -> None:
        """Stop the server (clients see the connection close) and the channels."""
        for subscription in self._relayed.values():
            self.destroy_subscription(subscription)
        self._relayed.clear()
        for channel in self._channels:
            channel.close()
        self._server.stop()


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of ``ros2 run maglev_bringup foxglove_bridge``."""
    return run_nodes(lambda _args: [FoxgloveBridge()], argv, executor=EventsExecutor())
