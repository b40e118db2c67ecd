"""``ros2 bag record|play|info|reindex`` with ros2bag's options and output.

record and play become the maglev_bag recorder/player node (``exec``, so the
PID the user signals is the node's and SIGINT/SIGTERM close the bag
properly); info and reindex run here with the maglev_bag library.
"""

from __future__ import annotations

import argparse
import json
import os
import sys
from collections.abc import Sequence

from maglev_ros2.arguments import non_negative_float, non_negative_int, positive_float
from maglev_ros2.packages import LookupError_, executable_path

PACKAGE = "maglev_bag"


def _acked_timeout(text: str) -> int:
    """rosbag2's TIMEOUT: ms, or 0 (forever) or -1 (do not wait); caught here rather than by the node."""
    value = int(text)
    if value < -1:
        raise argparse.ArgumentTypeError(f"must be >= -1 ms, got {text}")
    return value


def add_arguments(verbs: argparse._SubParsersAction) -> None:
    parser = verbs.add_parser("bag", help="Various rosbag related sub-commands")
    commands = parser.add_subparsers(title="Commands", dest="bag_verb",
                                     metavar="Call `ros2 bag <command> -h` for more detailed usage.")
    parser.set_defaults(handler=lambda _options: parser.print_help() or 0)
    _add_record(commands)
    _add_play(commands)
    info = commands.add_parser("info", help="Print information about a bag to the screen")
    info.add_argument("bag_path", help="Bag to open")
    info.add_argument("-s", "--storage", default="mcap", choices=("mcap",), help="Storage implementation of bag")
    info.set_defaults(handler=bag_info)
    reindex = commands.add_parser("reindex", help="Reconstruct metadata file for a bag")
    reindex.add_argument("bag_path", help="Bag to reindex")
    reindex.add_argument("-s", "--storage", default="mcap", choices=("mcap",), help="Storage implementation of bag")
    reindex.set_defaults(handler=bag_reindex)


def _add_record(commands: argparse._SubParsersAction) -> None:
    record = commands.add_parser("record", help="Record ROS data to a bag")
    record.add_argument("topics", nargs="*", help="List of topics to record")
    record.add_argument("-a", "--all", "--all-topics", dest="all", action="store_true", help="Record all topics")
    record.add_argument("-e", "--regex", default="", help="Record only topics matching the regular expression")
    record.add_argument("-x", "--exclude-regex", default="",
                        help="Exclude topics matching the regular expression; works on top of --all or --regex")
    record.add_argument("-o", "--output", default="", help="Destination of the bagfile to create "
                        "(default: a timestamped folder rosbag2_YYYY_MM_DD-HH_MM_SS)")
    record.add_argument("-s", "--storage", default="mcap", choices=("mcap",), help="Storage identifier")
    record.add_argument("-b", "--max-bag-size", type=non_negative_int, default=0,
                        help="Maximum size in bytes before the bagfile will be split (0: no split)")
    record.add_argument("-d", "--max-bag-duration", type=non_negative_float, default=0.0,
                        help="Maximum duration in seconds before the bagfile will be split (0: no split)")
    record.add_argument("-p", "--polling-interval", type=positive_float, default=100.0,
                        help="Time in ms to wait between querying available topics for recording")
    record.add_argument("--compression", default="zstd", choices=("zstd", "lz4", "none"),
                        help="MCAP chunk compression")
    record.set_defaults(handler=bag_record)


def _add_play(commands: argparse._SubParsersAction) -> None:
    play = commands.add_parser("play", help="Play back ROS data from a bag")
    play.add_argument("bag_path", help="Bag to open")
    play.add_argument("-s", "--storage", default="mcap", choices=("mcap",), help="Storage implementation of bag")
    play.add_argument("-r", "--rate", type=positive_float, default=1.0, help="Rate at which to play back messages")
    play.add_argument("--fast", action="store_true", help="Publish as fast as possible, ignoring recorded timing")
    play.add_argument("-l", "--loop", action="store_true", help="Enables loop playback when playing a bagfile")
    play.add_argument("--topics", nargs="+", default=[], help="Topics to replay (default: all recorded topics)")
    play.add_argument("--clock", type=non_negative_float, nargs="?", const=40.0, default=0.0,
                      help="Publish to /clock at a specific frequency in Hz, to act as a ROS Time Source "
                           "(40 Hz when given without a value)")
    play.add_argument("--start-offset", type=non_negative_float, default=0.0,
                      help="Start the playback player this many seconds into the bag file")
    play.add_argument("--playback-duration", type=float, default=-1.0,
                      help="Playback duration, in seconds. Negative durations mark an infinite playback. "
                           "Default is -1.")
    play.add_argument("-p", "--start-paused", action="store_true",
                      help="Start the playback player in a paused state (resume: ros2 service call "
                           "/rosbag2_player/resume maglev_bag_interfaces/srv/Resume)")
    play.add_argument("-d", "--delay", type=non_negative_float, default=0.0,
                      help="Sleep duration before play (each loop), in seconds")
    play.add_argument("-m", "--remap", nargs="+", default=[], metavar="OLD:=NEW",
                      help="list of topics to be remapped: in the form 'old_topic1:=new_topic1 ...'")
    play.add_argument("--wait-for-subscribers", action="store_true",
                      help="Hold playback until every replayed topic has a subscriber, so none misses the start")
    play.add_argument("--wait-for-all-acked", type=_acked_timeout, default=10_000, metavar="TIMEOUT",
                      help="How long to wait for acknowledgements, in ms WITHOUT any: playback waits for the "
                           "reliable subscribers every 100 messages and at the end, as long as they keep "
                           "acknowledging; after TIMEOUT ms without any, the player reports the messages at stake "
                           "and exits 1 (default 10000: 10 s without any acknowledgement; 0: wait as long as it "
                           "takes; -1: do not wait at the end, only check)")
    play.set_defaults(handler=bag_play)


def _param(name: str, value: object) -> list[str]:
    """``-p name:=value`` with the value as YAML that rcl reads back unchanged (JSON is YAML)."""
    return ["-p", f"{name}:={json.dumps(value)}"]


def record_arguments(options: argparse.Namespace) -> list[str]:
    """The recorder's --ros-args for a ``ros2 bag record`` command line."""
    args = [*_param("all", options.all), *_param("regex", options.regex),
            *_param("exclude_regex", options.exclude_regex), *_param("output", options.output),
            *_param("max_bag_size", options.max_bag_size),
            *_param("max_bag_duration", float(options.max_bag_duration)),
            *_param("polling_interval", options.polling_interval / 1000.0),
            *_param("compression", options.compression)]
    if options.topics:
        args += _param("topics", list(options.topics))
    return args


def play_arguments(options: argparse.Namespace) -> list[str]:
    """The player's --ros-args for a ``ros2 bag play`` command line; remaps become ROS remap rules."""
    args = [*_param("bag", options.bag_path), *_param("rate", options.rate), *_param("fast", options.fast),
            *_param("loop", options.loop), *_param("clock", float(options.clock)),
            *_param("start_offset", float(options.start_offset)), *_param("delay", float(options.delay)),
            *_param("wait_for_subscribers", options.wait_for_subscribers),
            *_param("start_paused", options.start_paused),
            *_param("playback_duration", float(options.playback_duration)),
            *_param("wait_acked_timeout", options.wait_for_all_acked)]
    if options.topics:
        args += _param("topics", list(options.topics))
    for rule in options.remap:
        if ":=" not in rule:
            raise ValueError(f"--remap '{rule}' is not of the form old_topic:=new_topic")
        args += ["-r", rule]
    return args


def _exec_node(executable: str, ros_args: Sequence[str]) -> int:
    try:
        path = str(executable_path(PACKAGE, executable))
    except LookupError_ as error:
        print(f"ros2 bag: {error} ({PACKAGE} {executable}); is the workspace built and sourced?", file=sys.stderr)
        return 1
    sys.stdout.flush()
    sys.stderr.flush()
    os.execv(path, [path, "--ros-args", *ros_args])
    return 1  # not reached


def bag_record(options: argparse.Namespace) -> int:
    if not (options.all or options.topics or options.regex):
        print("ros2 bag record: error: need to specify at least one option out of "
              "--all, --regex or topics", file=sys.stderr)
        return 2
    return _exec_node("recorder", record_arguments(options))


def bag_play(options: argparse.Namespace) -> int:
    try:
        args = play_arguments(options)
    except ValueError as error:
        print(f"ros2 bag play: error: {error}", file=sys.stderr)
        return 2
    return _exec_node("player", args)


def _library():
    """maglev_bag from the built workspace, or None with an explanation printed."""
    try:
        import maglev_bag
    except ImportError:
        print(f"ros2 bag: the {PACKAGE} package is not on PYTHONPATH; build the workspace and source it",
              file=sys.stderr)
        return None
    return maglev_bag


def bag_info(options: argparse.Namespace) -> int:
    library = _library()
    if library is None:
        return 1
    try:
        print(library.summary(options.bag_path))
    except library.BagError as error:
        print(f"[ERROR] [ros2bag]: {error}", file=sys.stderr)
        return 1
    return 0


def bag_reindex(options: argparse.Namespace) -> int:
    library = _library()
    if library is None:
        return 1
    try:
        metadata, reports = library.reindex(options.bag_path)
    except library.BagError as error:
        print(f"[ERROR] [ros2bag]: {error}", file=sys.stderr)
        return 1
    for report in reports:
        state = f"repaired ({report.problem})" if report.repaired else "complete"
        print(f"{report.path.name}: {report.messages} messages, {state}")
    print(f"Reindexed '{options.bag_path}': {metadata.message_count} messages in {len(reports)} file(s)")
    return 0


def main(options: argparse.Namespace) -> int:
    """Dispatch is by subparser handler; kept for callers of the former placeholder."""
    return int(options.handler(options) or 0)
