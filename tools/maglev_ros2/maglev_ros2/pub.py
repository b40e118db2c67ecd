"""``ros2 topic pub`` with ros2cli's options (rate, once/times, waiting for subscribers, QoS) and output."""

from __future__ import annotations

import argparse
import sys
import time

import rclpy
import yaml
from rclpy.executors import ExternalShutdownException
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSPresetProfiles, QoSProfile, ReliabilityPolicy

from maglev_ros2.arguments import non_negative_int, positive_float
from maglev_ros2.graph import graph_node, message_class
from maglev_ros2.values import set_message_fields

PRESETS = ("system_default", "sensor_data", "services_default", "parameters", "parameter_events",
           "action_status_default")


def add_qos_arguments(parser: argparse.ArgumentParser, verb: str, default_preset: str) -> None:
    """ros2cli's ``--qos-*`` options; given ones override the preset's policies."""
    parser.add_argument("--qos-profile", choices=PRESETS, default=default_preset,
                        help=f"Quality of service preset profile to {verb} with (default: {default_preset})")
    parser.add_argument("--qos-depth", metavar="N", type=int, default=-1,
                        help=f"Queue size setting to {verb} with (overrides depth value of --qos-profile option)")
    parser.add_argument("--qos-history", choices=("system_default", "keep_last", "keep_all"),
                        help=f"History of samples setting to {verb} with (overrides history value of "
                             "--qos-profile option)")
    parser.add_argument("--qos-reliability", choices=("system_default", "reliable", "best_effort"),
                        help=f"Quality of service reliability setting to {verb} with (overrides reliability "
                             "value of --qos-profile option)")
    parser.add_argument("--qos-durability", choices=("system_default", "transient_local", "volatile"),
                        help=f"Quality of service durability setting to {verb} with (overrides durability "
                             "value of --qos-profile option)")


def qos_from_options(options: argparse.Namespace) -> QoSProfile:
    profile = QoSPresetProfiles.get_from_short_key(options.qos_profile)
    if options.qos_history:
        profile.history = HistoryPolicy.get_from_short_key(options.qos_history)
    if options.qos_reliability:
        profile.reliability = ReliabilityPolicy.get_from_short_key(options.qos_reliability)
    if options.qos_durability:
        profile.durability = DurabilityPolicy.get_from_short_key(options.qos_durability)
    if options.qos_depth >= 0:
        profile.depth = options.qos_depth
    elif profile.history in (HistoryPolicy.KEEP_LAST, HistoryPolicy.SYSTEM_DEFAULT) and profile.depth == 0:
        profile.depth = 10  # a keep-last history needs a depth; system_default's is 0
    return profile


def add_pub(commands: argparse._SubParsersAction) -> None:
    pub = commands.add_parser("pub", help="Publish a message to a topic")
    pub.add_argument("topic_name", help="Name of the ROS topic to publish to (e.g. '/chatter')")
    pub.add_argument("message_type", help="Type of the ROS message (e.g. 'std_msgs/String')")
    pub.add_argument("values", nargs="?", default="{}",
                     help="Values to fill the message with in YAML format (e.g. 'data: Hello World'), "
                          "otherwise the message will be published with default values")
    pub.add_argument("-r", "--rate", metavar="N", type=positive_float, default=1.0,
                     help="Publishing rate in Hz (default: 1)")
    pub.add_argument("-p", "--print", metavar="N", type=int, default=1,
                     help="Only print every N-th published message (default: 1)")
    group = pub.add_mutually_exclusive_group()
    group.add_argument("-1", "--once", action="store_true", help="Publish one message and exit")
    group.add_argument("-t", "--times", type=non_negative_int, default=0,
                       help="Publish this number of times and then exit")
    pub.add_argument("-w", "--wait-matching-subscriptions", type=non_negative_int, default=None,
                     help="Wait until finding the specified number of matching subscriptions. Defaults to 1 "
                          "when using '-1'/'--once'/'--times', otherwise defaults to 0.")
    pub.add_argument("--keep-alive", metavar="N", type=positive_float, default=0.1,
                     help="Keep publishing node alive for N seconds after the last msg (default: 0.1)")
    pub.add_argument("-n", "--node-name", help="Name of the created publishing node")
    add_qos_arguments(pub, "publish", "system_default")
    pub.set_defaults(handler=topic_pub)


def _message(options: argparse.Namespace) -> object:
    values = yaml.safe_load(options.values)
    if values is None:
        values = {}
    if not isinstance(values, dict):
        raise ValueError("The passed value needs to be a dictionary in YAML format")
    try:
        return set_message_fields(message_class(options.message_type)(), values)
    except (AttributeError, TypeError, ValueError) as error:
        if "message type" in str(error):
            raise
        raise ValueError(f"Failed to populate field: {error}") from None


def topic_pub(options: argparse.Namespace) -> int:
    times = 1 if options.once else options.times
    wait_for = options.wait_matching_subscriptions
    if wait_for is None:
        wait_for = 1 if times else 0
    try:
        message = _message(options)
        with graph_node(0.0, options.node_name) as node:
            publisher = node.create_publisher(type(message), options.topic_name, qos_from_options(options))
            if wait_for:
                print(f"Waiting for at least {wait_for} matching subscription(s)...", flush=True)
                while rclpy.ok() and publisher.get_subscription_count() < wait_for:
                    rclpy.spin_once(node, timeout_sec=0.1)
            print("publisher: beginning loop", flush=True)
            count = 0

            def publish() -> None:
                nonlocal count
                count += 1
                if options.print and count % options.print == 0:
                    print(f"publishing #{count}: {message!r}\n", flush=True)
                publisher.publish(message)

            publish()  # the first at once, as ros2cli's timer-driven loop nearly does
            node.create_timer(1.0 / options.rate, lambda: (times == 0 or count < times) and publish())
            while rclpy.ok() and (times == 0 or count < times):
                rclpy.spin_once(node, timeout_sec=0.1)
            time.sleep(options.keep_alive)  # the last message must reach the wire before the node goes
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    except (ValueError, yaml.YAMLError) as error:
        print(error, file=sys.stderr)
        return 1
    return 0
