"""Entry point of the ``ros2`` command: verb dispatch with ros2cli's syntax."""

from __future__ import annotations

import argparse
import faulthandler
import os
import shutil
import sys
from collections.abc import Sequence
from pathlib import Path

VERBS = ("run", "launch", "topic", "node", "param", "service", "interface", "bag")


def real_ros2cli() -> str | None:
    """A ros2cli ``ros2`` further down PATH (a sourced distro), if any.

    The distro's command must win, because it knows every verb and every
    middleware; this one only stands in where ros2cli is absent.
    """
    me = Path(sys.argv[0]).resolve() if sys.argv and sys.argv[0] else None
    for directory in os.environ.get("PATH", "").split(os.pathsep):
        candidate = shutil.which("ros2", path=directory)
        if candidate and (me is None or Path(candidate).resolve() != me) and _is_ros2cli(candidate):
            return candidate
    return None


def _is_ros2cli(executable: str) -> bool:
    """ros2cli's entry script imports ``ros2cli``; ours imports ``maglev_ros2``."""
    try:
        head = Path(executable).read_text(encoding="utf-8", errors="replace")[:4096]
    except OSError:
        return False
    return "maglev_ros2" not in head


def build_parser() -> argparse.ArgumentParser:
    from maglev_ros2 import bag, interface, launch, node, param, run, service, topic

    parser = argparse.ArgumentParser(
        prog="ros2",
        description="ros2 is an extensible command-line tool for ROS 2 (maglev stand-in for ros2cli).",
    )
    verbs = parser.add_subparsers(
        title="Commands", dest="verb", metavar="Call `ros2 <command> -h` for more detailed usage."
    )
    for module in (run, launch, topic, node, param, service, interface, bag):
        module.add_arguments(verbs)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Run a verb; hand over to a real ros2cli when one is on PATH."""
    args = list(sys.argv[1:] if argv is None else argv)
    if os.environ.get("MAGLEV_ROS2_FRONT") != "1":
        real = real_ros2cli()
        if real is not None:
            os.execv(real, [real, *args])
    parser = build_parser()
    if args[:1] == ["run"]:
        # Everything after the executable belongs to it, --ros-args included.
        from maglev_ros2 import run

        return run.main_from_argv(args[1:])
    _report_crashes()
    options = parser.parse_args(args)
    if options.verb is None:
        parser.print_help()
        return 0
    return int(options.handler(options) or 0)


def _report_crashes() -> None:
    """Keep what a verb printed, and say where it was, should the middleware crash under it.

    A short-lived DDS participant can die by a signal inside the C layers
    (rare, under load); line-buffered output survives that, and the Python
    traceback of every thread tells the operator what the verb was doing.
    """
    faulthandler.enable()
    sys.stdout.reconfigure(line_buffering=True)


if __name__ == "__main__":
    sys.exit(main())
