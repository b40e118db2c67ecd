"""``ros2 topic list|echo|hz|info`` with ros2cli's output layout."""

from __future__ import annotations

import argparse
import math
import sys
import time
from collections import deque

import rclpy
import yaml
from rclpy.executors import ExternalShutdownException
from rclpy.impl.implementation_singleton import rclpy_implementation
from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy

from maglev_ros2.graph import (
    DEFAULT_SPIN_TIME,
    MAX_EXTRA_TIME,
    compatible_qos,
    graph_node,
    is_own,
    message_class,
    print_names_and_types,
    to_plain,
    topic_types,
    wait_for_topic,
)
from maglev_ros2.pub import add_pub
from maglev_ros2.values import message_to_csv

RCLError = rclpy_implementation.RCLError  # what an rcl call raises once the context is shut down


def add_arguments(verbs: argparse._SubParsersAction) -> None:
    parser = verbs.add_parser("topic", help="Various topic related sub-commands")
    commands = parser.add_subparsers(
        title="Commands", dest="topic_verb", metavar="Call `ros2 topic <command> -h` for more detailed usage."
    )
    parser.set_defaults(handler=lambda _options: parser.print_help() or 0)

    listing = commands.add_parser("list", help="Output a list of available topics")
    listing.add_argument("-t", "--show-types", action="store_true", help="Additionally show the topic type")
    listing.add_argument(
        "-c", "--count-topics", action="store_true", help="Only display the number of topics discovered"
    )
    listing.add_argument(
        "--spin-time", type=float, default=DEFAULT_SPIN_TIME, help="Spin time in seconds to wait for discovery"
    )
    listing.set_defaults(handler=topic_list)

    echo = commands.add_parser("echo", help="Output messages from a topic")
    echo.add_argument("topic_name", help="Name of the ROS topic to listen to (e.g. '/chatter')")
    echo.add_argument("message_type", nargs="?", help="Type of the ROS message (e.g. 'std_msgs/msg/String')")
    echo.add_argument("--once", action="store_true", help="Print the first message received and then exit")
    echo.add_argument("--timeout", type=float, help="Stop after this many seconds without the requested messages")
    echo.add_argument("--field", help="Echo a selected field of a message, e.g. 'header.stamp'")
    echo.add_argument("--csv", action="store_true", help="Output all recursive fields separated by commas "
                      "(e.g. for plotting)")
    echo.add_argument(
        "--qos-reliability", choices=("reliable", "best_effort"), help="Quality of service reliability setting"
    )
    echo.add_argument(
        "--qos-durability", choices=("volatile", "transient_local"), help="Quality of service durability setting"
    )
    echo.add_argument(
        "--spin-time", type=float, default=DEFAULT_SPIN_TIME, help="Spin time in seconds to wait for discovery"
    )
    echo.set_defaults(handler=topic_echo)

    add_pub(commands)

    hz = commands.add_parser("hz", help="Print the average receiving rate to screen")
    hz.add_argument("topic_name", help="Name of the ROS topic to listen to (e.g. '/chatter')")
    hz.add_argument(
        "-w", "--window", type=int, default=10000, help="window size, in # of messages, for calculating rate"
    )
    hz.add_argument(
        "--spin-time", type=float, default=DEFAULT_SPIN_TIME, help="Spin time in seconds to wait for discovery"
    )
    hz.set_defaults(handler=topic_hz)

    info = commands.add_parser("info", help="Print information about a topic")
    info.add_argument("topic_name", help="Name of the ROS topic to get info (e.g. '/chatter')")
    info.add_argument(
        "-v",
        "--verbose",
        action="store_true",
        help="Prints detailed information like the node name, node namespace, topic type, GUID "
        "and QoS Profile of the publishers and subscribers to this topic",
    )
    info.add_argument(
        "--spin-time", type=float, default=DEFAULT_SPIN_TIME, help="Spin time in seconds to wait for discovery"
    )
    info.set_defaults(handler=topic_info)


def topic_list(options: argparse.Namespace) -> int:
    with graph_node(options.spin_time) as node:
        topics = sorted(topic_types(node).items())
    return print_names_and_types(topics, options.count_topics, options.show_types)


def _resolve_type(node: Node, topic: str, given: str | None, timeout: float) -> type | None:
    if given:
        return message_class(given)
    types = wait_for_topic(node, topic, timeout)
    if not types:
        print(
            f"WARNING: topic [{topic}] does not appear to be published yet\n"
            "Could not determine the type for the passed topic",
            file=sys.stderr,
        )
        return None
    return message_class(types[0])


def _type_name(cls: type) -> str:
    """``pkg/msg/Type`` of a message class (its module is ``pkg.msg._type``)."""
    package, kind = cls.__module__.split(".")[:2]
    return f"{package}/{kind}/{cls.__name__}"


def _type_mismatch(node: Node, topic: str, wanted: str) -> str | None:
    """Why ``topic`` cannot be echoed as ``wanted``: its other endpoints all have another type, and DDS
    never matches endpoints of different types, so the echo would wait in silence for ever."""
    endpoints = [*node.get_publishers_info_by_topic(topic), *node.get_subscriptions_info_by_topic(topic)]
    types = sorted({e.topic_type for e in endpoints if not is_own(node, e.node_name)})
    if not types or wanted in types:
        return None
    return f"Cannot echo topic '{topic}' as type '{wanted}', as it has another type: [{', '.join(types)}]"


def _select_field(message: object, path: str | None) -> object:
    for part in path.split(".") if path else []:
        message = getattr(message, part)
    return message


def _echo_qos(node: Node, options: argparse.Namespace) -> QoSProfile:
    qos = compatible_qos(node, options.topic_name)
    if options.qos_reliability:
        qos.reliability = ReliabilityPolicy[options.qos_reliability.upper()]
    if options.qos_durability:
        qos.durability = DurabilityPolicy[options.qos_durability.upper()]
    return qos


def topic_echo(options: argparse.Namespace) -> int:
    received = 0
    try:
        with graph_node(options.spin_time) as node:
            cls = _resolve_type(node, options.topic_name, options.message_type, options.timeout or 5.0)
            if cls is None:
                return 1

            def show(message: object) -> None:
                nonlocal received
                received += 1
                selected = _select_field(message, options.field)
                if options.csv:
                    sys.stdout.write((message_to_csv(selected) if hasattr(selected, "get_fields_and_field_types")
                                      else str(to_plain(selected))) + "\n")
                    sys.stdout.flush()
                    return
                value = to_plain(selected)
                text = (
                    yaml.safe_dump(value, sort_keys=False, default_flow_style=False)
                    if isinstance(value, (dict, list))
                    else f"{value}\n"
                )
                sys.stdout.write(text + "---\n")
                sys.stdout.flush()

            def mismatch() -> str | None:
                """None while the given type fits the graph (or has brought a message)."""
                checked = options.message_type and not received
                return _type_mismatch(node, options.topic_name, _type_name(cls)) if checked else None

            if (mismatched := mismatch()) is None:
                node.create_subscription(cls, options.topic_name, show, _echo_qos(node, options))
            deadline = time.monotonic() + options.timeout if options.timeout else math.inf
            while mismatched is None and rclpy.ok() and not (options.once and received) and time.monotonic() < deadline:
                rclpy.spin_once(node, timeout_sec=0.1)
                mismatched = mismatch()  # endpoints discovered later count too: a fresh participant learns piecewise
            if mismatched is not None:
                print(mismatched, file=sys.stderr)
                return 1
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    except RCLError:  # a graph query under a signal's shutdown of the context: ended as by the signal
        if rclpy.ok():
            raise
    except ValueError as error:
        print(error, file=sys.stderr)
        return 1
    return 0 if received or not (options.once or options.timeout) else 1


def _hz_report(stamps: deque[float]) -> str:
    intervals = [b - a for a, b in zip(list(stamps)[:-1], list(stamps)[1:], strict=True)]
    mean = sum(intervals) / len(intervals)
    std = math.sqrt(sum((i - mean) ** 2 for i in intervals) / len(intervals))
    return (
        f"average rate: {1.0 / mean:.3f}\n"
        f"\tmin: {min(intervals):.3f}s max: {max(intervals):.3f}s std dev: {std:.5f}s window: {len(stamps)}"
    )


def topic_hz(options: argparse.Namespace) -> int:
    """The average rate over the window, once a second; "no new messages" for a second without any, as
    rostopic did: the window's old average would look like a live publisher that has in fact stopped."""
    stamps: deque[float] = deque(maxlen=options.window)
    arrived = 0  # messages in all (the window forgets its oldest)

    def on_message(_raw: bytes) -> None:
        nonlocal arrived
        stamps.append(time.monotonic())
        arrived += 1

    try:
        with graph_node(options.spin_time) as node:
            types = wait_for_topic(node, options.topic_name, 5.0)
            if not types:
                print(f"WARNING: topic [{options.topic_name}] does not appear to be published yet", file=sys.stderr)
                return 1
            node.create_subscription(message_class(types[0]), options.topic_name, on_message,
                                     compatible_qos(node, options.topic_name), raw=True)
            next_report, reported = time.monotonic() + 1.0, 0
            while rclpy.ok():
                rclpy.spin_once(node, timeout_sec=0.05)
                if time.monotonic() >= next_report:
                    next_report += 1.0
                    fresh = arrived > reported and len(stamps) > 1
                    print(_hz_report(stamps) if fresh else "no new messages", flush=True)
                    reported = arrived
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    return 0


def _format_duration(duration: object) -> str:
    nanoseconds = getattr(duration, "nanoseconds", 0)
    infinite = nanoseconds in (0, 0x7FFFFFFFFFFFFFFF) or nanoseconds >= 2**63 - 1
    return "Infinite" if infinite else f"{nanoseconds} nanoseconds"


def _format_endpoint(info: object) -> str:
    qos = info.qos_profile
    kind = info.endpoint_type.name
    gid = ".".join(f"{b:02x}" for b in info.endpoint_gid)
    return "\n".join(
        [
            f"Node name: {info.node_name}",
            f"Node namespace: {info.node_namespace}",
            f"Topic type: {info.topic_type}",
            f"Topic type hash: {getattr(info, 'topic_type_hash', 'INVALID')}",
            f"Endpoint type: {kind}",
            f"GID: {gid}",
            "QoS profile:",
            f"  Reliability: {qos.reliability.name}",
            f"  History (Depth): {qos.history.name} ({qos.depth})",
            f"  Durability: {qos.durability.name}",
            f"  Lifespan: {_format_duration(qos.lifespan)}",
            f"  Deadline: {_format_duration(qos.deadline)}",
            f"  Liveliness: {qos.liveliness.name}",
            f"  Liveliness lease duration: {_format_duration(qos.liveliness_lease_duration)}",
            "",
        ]
    )


def topic_info(options: argparse.Namespace) -> int:
    with graph_node(options.spin_time) as node:
        types = wait_for_topic(node, options.topic_name, MAX_EXTRA_TIME)
        if not types:
            print(f"Unknown topic '{options.topic_name}'", file=sys.stderr)
            return 1
        publishers = [p for p in node.get_publishers_info_by_topic(options.topic_name) if not is_own(node, p.node_name)]
        subscriptions = [
            s for s in node.get_subscriptions_info_by_topic(options.topic_name) if not is_own(node, s.node_name)
        ]
    separator = "\n" if options.verbose else ""
    print(f"Type: {', '.join(types)}{separator}")
    print(f"Publisher count: {len(publishers)}{separator}")
    if options.verbose:
        for endpoint in publishers:
            print(_format_endpoint(endpoint))
    print(f"Subscription count: {len(subscriptions)}{separator if subscriptions else ''}")
    if options.verbose:
        for endpoint in subscriptions:
            print(_format_endpoint(endpoint))
    return 0
