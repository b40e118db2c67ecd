"""``ros2 node list``."""

from __future__ import annotations

import argparse

from maglev_ros2.graph import DEFAULT_SPIN_TIME, graph_node, is_own


def add_arguments(verbs: argparse._SubParsersAction) -> None:
    parser = verbs.add_parser("node", help="Various node related sub-commands")
    commands = parser.add_subparsers(
        title="Commands", dest="node_verb", metavar="Call `ros2 node <command> -h` for more detailed usage."
    )
    parser.set_defaults(handler=lambda _options: parser.print_help() or 0)
    listing = commands.add_parser("list", help="Output a list of available nodes")
    listing.add_argument("-c", "--count-nodes", action="store_true", help="Only display the number of nodes discovered")
    listing.add_argument(
        "--spin-time", type=float, default=DEFAULT_SPIN_TIME, help="Spin time in seconds to wait for discovery"
    )
    listing.set_defaults(handler=node_list)


def full_name(name: str, namespace: str) -> str:
    return f"{namespace.rstrip('/')}/{name}"


def node_list(options: argparse.Namespace) -> int:
    with graph_node(options.spin_time) as node:
        names = sorted({full_name(n, ns) for n, ns in node.get_node_names_and_namespaces() if not is_own(node, n)})
    if options.count_nodes:
        print(len(names))
    else:
        for name in names:
            print(name)
    return 0
