"""``ros2 service list|call`` with ros2service's options and output."""

from __future__ import annotations

import argparse
import importlib
import sys
import time

import rclpy
import yaml
from rclpy.executors import ExternalShutdownException
from rclpy.impl.implementation_singleton import rclpy_implementation
from rclpy.node import Node

from maglev_ros2.graph import DEFAULT_SPIN_TIME, graph_node, print_names_and_types, visible
from maglev_ros2.values import set_message_fields

RCLError = rclpy_implementation.RCLError  # what an rcl call raises once the context is shut down


def add_arguments(verbs: argparse._SubParsersAction) -> None:
    parser = verbs.add_parser("service", help="Various service related sub-commands")
    commands = parser.add_subparsers(title="Commands", dest="service_verb",
                                     metavar="Call `ros2 service <command> -h` for more detailed usage.")
    parser.set_defaults(handler=lambda _options: parser.print_help() or 0)
    listing = commands.add_parser("list", help="Output a list of available services")
    listing.add_argument("-t", "--show-types", action="store_true", help="Additionally show the service type")
    listing.add_argument("-c", "--count-services", action="store_true",
                         help="Only display the number of services discovered")
    listing.add_argument("--spin-time", type=float, default=DEFAULT_SPIN_TIME,
                         help="Spin time in seconds to wait for discovery")
    listing.add_argument("--include-hidden-services", action="store_true", help="Display hidden services")
    listing.set_defaults(handler=service_list)
    caller = commands.add_parser("call", help="Call a service")
    caller.add_argument("service_name", help="Name of the ROS service to call to (e.g. '/add_two_ints')")
    caller.add_argument("service_type", help="Type of the ROS service (e.g. 'std_srvs/srv/Empty')")
    caller.add_argument("values", nargs="?", default="{}",
                        help="Values to fill the service request with in YAML format (e.g. '{a: 1, b: 2}'), "
                             "otherwise the service request will be published with default values")
    caller.add_argument("-r", "--rate", metavar="N", type=float, help="Repeat the call at a specific rate in Hz")
    caller.set_defaults(handler=service_call)


def service_list(options: argparse.Namespace) -> int:
    with graph_node(options.spin_time) as node:
        services = visible(node.get_service_names_and_types(), options.include_hidden_services)
    return print_names_and_types(services, options.count_services, options.show_types)


def service_class(type_name: str) -> type:
    parts = type_name.split("/")
    if len(parts) == 2:
        parts = [parts[0], "srv", parts[1]]
    try:
        cls = getattr(importlib.import_module(".".join(parts[:-1])), parts[-1])
    except (ImportError, AttributeError, ValueError):
        raise ValueError("The passed service type is invalid") from None
    if not (hasattr(cls, "Request") and hasattr(cls, "Response")):
        raise ValueError("The passed type is not a service")
    return cls


def service_call(options: argparse.Namespace) -> int:
    if options.rate is not None and options.rate <= 0:
        print("rate must be greater than zero", file=sys.stderr)
        return 1
    try:
        cls = service_class(options.service_type)
        request = cls.Request()
        set_message_fields(request, yaml.safe_load(options.values) or {})
    except ValueError as error:
        print(error, file=sys.stderr)
        return 1
    except (AttributeError, TypeError) as error:
        print(f"Failed to populate field: {error}", file=sys.stderr)
        return 1
    # SIGTERM ends the call as SIGINT does: quietly, status 0, not 143. rclpy.init() installs handlers for
    # both that shut the context down instead of killing the process, so rclpy-based tools (ros2cli's verbs,
    # and topic echo/hz here) end their loop and return normally; 143 is the shell's code for a process the
    # signal killed, which this one is not, and a supervisor stopping a call (launch, systemd) is no error.
    try:
        with graph_node(0.0) as node:
            try:
                return _call(node, cls, request, options)
            except RCLError:
                if node.context.ok():
                    raise
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    return 0


def _call(node: Node, cls: type, request: object, options: argparse.Namespace) -> int:
    """Wait for the service, call it (at ``--rate``); 0 also when a signal shut the context down meanwhile."""
    client = node.create_client(cls, options.service_name)
    if not client.service_is_ready():
        print("waiting for service to become available...", flush=True)
        while rclpy.ok() and not client.wait_for_service(timeout_sec=0.5):
            pass
    while rclpy.ok():
        print(f"requester: making request: {request!r}\n", flush=True)
        last_call = time.monotonic()
        future = client.call_async(request)
        rclpy.spin_until_future_complete(node, future)
        if not future.done() and not rclpy.ok():
            return 0  # interrupted while waiting for the response
        if future.result() is None:
            print(f"Exception while calling service: {future.exception()!r}", file=sys.stderr)
            return 1
        print(f"response:\n{future.result()!r}\n", flush=True)
        if options.rate is None:
            break
        next_call = last_call + 1.0 / options.rate
        while rclpy.ok() and time.monotonic() < next_call:  # slices: a signal ends a long period at once
            time.sleep(min(0.05, max(0.0, next_call - time.monotonic())))
    return 0
