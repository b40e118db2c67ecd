"""``ros2 node list|info`` with ros2node's output layout."""

from __future__ import annotations

import argparse
import sys

from rclpy.action.graph import get_action_client_names_and_types_by_node, get_action_server_names_and_types_by_node

from maglev_ros2.graph import DEFAULT_SPIN_TIME, graph_node, is_own, visible, wait_for_node


def add_arguments(verbs: argparse._SubParsersAction) -> None:
    parser = verbs.add_parser("node", help="Various node related sub-commands")
    commands = parser.add_subparsers(
        title="Commands", dest="node_verb", metavar="Call `ros2 node <command> -h` for more detailed usage."
    )
    parser.set_defaults(handler=lambda _options: parser.print_help() or 0)
    listing = commands.add_parser("list", help="Output a list of available nodes")
    listing.add_argument("-a", "--all", action="store_true", help="Display all nodes even hidden ones")
    listing.add_argument("-c", "--count-nodes", action="store_true", help="Only display the number of nodes discovered")
    listing.add_argument(
        "--spin-time", type=float, default=DEFAULT_SPIN_TIME, help="Spin time in seconds to wait for discovery"
    )
    listing.set_defaults(handler=node_list)
    info = commands.add_parser("info", help="Output information about a node")
    info.add_argument("node_name", help="Fully qualified node name to request information")
    info.add_argument("--include-hidden", action="store_true",
                      help="Display hidden topics, services, and actions as well")
    info.add_argument(
        "--spin-time", type=float, default=DEFAULT_SPIN_TIME, help="Spin time in seconds to wait for discovery"
    )
    info.set_defaults(handler=node_info)


def full_name(name: str, namespace: str) -> str:
    return f"{namespace.rstrip('/')}/{name}"


SHARED_NAME_WARNING = ("WARNING: Be aware that there are nodes in the graph that share an exact name, which can "
                       "have unintended side effects.")  # ros2node's text


def node_list(options: argparse.Namespace) -> int:
    """One line per node, as ros2node: two nodes sharing a name are both listed, with a warning, since
    services and parameters addressed by that name reach either of them."""
    with graph_node(options.spin_time) as node:
        names = sorted(full_name(n, ns) for n, ns in node.get_node_names_and_namespaces()
                       if not is_own(node, n) and (options.all or not n.startswith("_")))
    if options.count_nodes:
        print(len(names))
        return 0
    if len(set(names)) < len(names):
        print(SHARED_NAME_WARNING, file=sys.stderr, flush=True)
    for name in names:
        print(name)
    return 0


def _split_name(full: str) -> tuple[str, str]:
    namespace, _, name = full.rpartition("/")
    return name, namespace or "/"


def _print_section(title: str, entries: list[tuple[str, list[str]]]) -> None:
    print(f"  {title}:")
    for name, types in entries:
        print(f"    {name}: {', '.join(types)}")


def node_info(options: argparse.Namespace) -> int:
    with graph_node(options.spin_time) as node:
        wanted = options.node_name
        wait_for_node(node, wanted)
        count = [full_name(n, ns) for n, ns in node.get_node_names_and_namespaces()].count(wanted)
        if not count:
            print(f"Unable to find node '{wanted}'", file=sys.stderr)
            return 1
        if count > 1:
            print(f"There are {count} nodes in the graph with the exact name \"{wanted}\". You are seeing "
                  "information about only one of them.", file=sys.stderr)
        name, namespace = _split_name(wanted)
        hidden = options.include_hidden
        sections = (
            ("Subscribers", visible(node.get_subscriber_names_and_types_by_node(name, namespace), hidden)),
            ("Publishers", visible(node.get_publisher_names_and_types_by_node(name, namespace), hidden)),
            ("Service Servers", visible(node.get_service_names_and_types_by_node(name, namespace), hidden)),
            ("Service Clients", visible(node.get_client_names_and_types_by_node(name, namespace), hidden)),
            ("Action Servers", sorted(get_action_server_names_and_types_by_node(node, name, namespace))),
            ("Action Clients", sorted(get_action_client_names_and_types_by_node(node, name, namespace))),
        )
    print(wanted)
    for title, entries in sections:
        _print_section(title, entries)
    return 0
