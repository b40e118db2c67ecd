"""``ros2 run <package> <executable> [args ...]``."""

from __future__ import annotations

import argparse
import sys
from collections.abc import Sequence

from maglev_ros2.packages import LookupError_, executable_path
from maglev_ros2.processes import run_forwarding_signals

USAGE = "ros2 run [-h] [--prefix PREFIX] package_name executable_name ..."


def add_arguments(verbs: argparse._SubParsersAction) -> None:
    parser = verbs.add_parser("run", help="Run a package specific executable", usage=USAGE)
    parser.add_argument("package_name", help="Name of the ROS package")
    parser.add_argument("executable_name", help="Name of the executable")
    parser.add_argument("argv", nargs=argparse.REMAINDER, help="Pass arbitrary arguments to the executable")
    parser.add_argument("--prefix", help="Prefix command, which should go before the executable")


def main_from_argv(argv: Sequence[str]) -> int:
    """Parse by hand: everything after the executable name is the node's."""
    args = list(argv)
    prefix: list[str] = []
    if args[:1] in (["-h"], ["--help"]):
        print(f"usage: {USAGE}")
        return 0
    if args[:1] == ["--prefix"] and len(args) > 1:
        prefix, args = args[1].split(), args[2:]
    if len(args) < 2:
        print(
            f"usage: {USAGE}\nros2 run: error: the following arguments are required: package_name, executable_name",
            file=sys.stderr,
        )
        return 2
    package, executable, node_args = args[0], args[1], args[2:]
    try:
        path = executable_path(package, executable)
    except LookupError_ as error:
        print(error, file=sys.stderr)
        return 1
    return run_forwarding_signals([*prefix, str(path), *node_args])
