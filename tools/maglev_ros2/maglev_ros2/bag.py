"""``ros2 bag``: the verb is reserved; recording and replay arrive with the bag tools."""

from __future__ import annotations

import argparse
import sys


def add_arguments(verbs: argparse._SubParsersAction) -> None:
    parser = verbs.add_parser("bag", help="Various rosbag related sub-commands")
    parser.add_argument("bag_verb", nargs="?", help="record | play | info")
    parser.add_argument("rest", nargs=argparse.REMAINDER)
    parser.set_defaults(handler=main)


def main(options: argparse.Namespace) -> int:
    print("ros2 bag: not available yet in this workspace", file=sys.stderr)
    return 1
