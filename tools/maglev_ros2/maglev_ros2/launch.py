"""``ros2 launch <package> <file.launch.yaml> [name:=value ...]``.

Starts every node of the file, prefixes their output as ``ros2 launch``
does (``[simulator-1] ...``), writes each node's output to the launch log
directory, and stops all of them cleanly on Ctrl-C / SIGTERM or when a node
marked ``on_exit: shutdown`` ends.
"""

from __future__ import annotations

import argparse
import datetime
import os
import signal
import socket
import subprocess
import sys
import threading
import time
from collections import Counter
from pathlib import Path
from typing import TextIO

from maglev_ros2 import launch_file
from maglev_ros2.packages import LookupError_, package_share
from maglev_ros2.processes import child_environment, ending_with_parent, stop

_print_lock = threading.Lock()


def add_arguments(verbs: argparse._SubParsersAction) -> None:
    parser = verbs.add_parser("launch", help="Run a launch file")
    parser.add_argument(
        "package_name", help="Name of the ROS package which contains the launch file, or the launch file path"
    )
    parser.add_argument("launch_file_name", nargs="?", help="Name of the launch file")
    parser.add_argument("launch_arguments", nargs="*", help="Arguments to the launch file; '<name>:=<value>'")
    parser.add_argument(
        "-s",
        "--show-args",
        "--show-arguments",
        action="store_true",
        help="Show arguments that may be given to the launch file",
    )
    parser.add_argument(
        "-p",
        "--print",
        "--print-description",
        action="store_true",
        help="Print the launch description to the console without launching it",
    )
    parser.set_defaults(handler=main)


def log(level: str, source: str, text: str, stream: TextIO | None = None) -> None:
    with _print_lock:
        print(f"[{level}] [{source}]: {text}", file=stream or sys.stdout, flush=True)


def _find_file(package_or_path: str, file_name: str | None) -> Path:
    if file_name is None or Path(package_or_path).is_file():
        path = Path(package_or_path)
        if not path.is_file():
            raise LookupError_(f"file '{package_or_path}' was not found")
        return path
    share = package_share(package_or_path)
    candidates = sorted(p for p in share.rglob(file_name) if p.is_file())
    if not candidates:
        raise LookupError_(
            f"file '{file_name}' was not found in the share directory of package "
            f"'{package_or_path}' which is at '{share}'"
        )
    return candidates[0]


def _split_arguments(pairs: list[str]) -> dict[str, str]:
    arguments = {}
    for pair in pairs:
        name, separator, value = pair.partition(":=")
        if not separator or not name:
            raise LookupError_(f"malformed launch argument '{pair}', expected format '<name>:=<value>'")
        arguments[name] = value
    return arguments


def _log_directory() -> Path:
    base = Path(os.environ.get("ROS_LOG_DIR") or Path(os.environ.get("ROS_HOME", Path.home() / ".ros")) / "log")
    stamp = datetime.datetime.now().strftime("%Y-%m-%d-%H-%M-%S-%f")
    directory = base / f"{stamp}-{socket.gethostname()}-{os.getpid()}"
    directory.mkdir(parents=True, exist_ok=True)
    return directory


class _Process:
    """One running node and the threads that copy its output."""

    def __init__(self, spec: launch_file.NodeSpec, label: str, log_dir: Path, env: dict[str, str]) -> None:
        self.spec, self.label = spec, label
        self.popen = subprocess.Popen(
            spec.command,
            env=child_environment({**env, **spec.env}),
            stdout=subprocess.PIPE,
            stderr=subprocess.PIPE,
            text=True,
            bufsize=1,
            preexec_fn=ending_with_parent(),
        )
        self.threads = [
            threading.Thread(
                target=self._copy,
                args=(self.popen.stdout, log_dir / f"{label}-stdout.log", spec.output != "log", sys.stdout),
                daemon=True,
            ),
            threading.Thread(
                target=self._copy,
                args=(self.popen.stderr, log_dir / f"{label}-stderr.log", True, sys.stderr),
                daemon=True,
            ),
        ]
        for thread in self.threads:
            thread.start()

    def _copy(self, pipe: TextIO, log_path: Path, to_screen: bool, screen: TextIO) -> None:
        with log_path.open("w", encoding="utf-8") as log_file:
            for line in pipe:
                log_file.write(line)
                log_file.flush()
                if to_screen:
                    with _print_lock:
                        screen.write(f"[{self.label}] {line}")
                        screen.flush()

    def finish(self) -> int:
        for thread in self.threads:
            thread.join(timeout=2.0)
        return self.popen.wait()


def _report_exit(process: _Process, code: int) -> None:
    pid = process.popen.pid
    if code == 0:
        log("INFO", process.label, f"process has finished cleanly [pid {pid}]")
    else:
        log(
            "ERROR",
            process.label,
            f"process has died [pid {pid}, exit code {code}, cmd '{' '.join(process.spec.command)}'].",
            sys.stderr,
        )


def execute(description: launch_file.LaunchDescription) -> int:
    """Run every node until all end, a shutdown node ends, or a signal arrives."""
    log_dir = _log_directory()
    log("INFO", "launch", f"All log files can be found below {log_dir}")
    log("INFO", "launch", "Default logging verbosity is set to INFO")
    stopping = threading.Event()

    def on_signal(signum: int, _frame: object) -> None:
        if not stopping.is_set():
            name = signal.Signals(signum).name
            log(
                "WARNING",
                "launch",
                f"user interrupted with ctrl-c ({name})" if signum == signal.SIGINT else f"received {name}",
            )
            stopping.set()

    for signum in (signal.SIGINT, signal.SIGTERM):
        signal.signal(signum, on_signal)
    counts: Counter[str] = Counter()
    running: list[_Process] = []
    for spec in description.nodes:
        counts[spec.executable] += 1
        process = _Process(spec, f"{spec.executable}-{counts[spec.executable]}", log_dir, description.environment)
        log("INFO", process.label, f"process started with pid [{process.popen.pid}]")
        running.append(process)
    status = 0
    while running:
        for process in [p for p in running if p.popen.poll() is not None]:
            code = process.finish()
            _report_exit(process, code)
            running.remove(process)
            if code != 0 and not stopping.is_set():
                status = 1
            if process.spec.shutdown_on_exit and not stopping.is_set():
                stopping.set()
        if stopping.is_set():
            break
        time.sleep(0.05)
    for process in running:
        process.popen.send_signal(signal.SIGINT)
    for process in running:
        code = stop(process.popen)
        process.finish()
        _report_exit(process, code)
    return status


def main(options: argparse.Namespace) -> int:
    try:
        launch_arguments = list(options.launch_arguments)
        file_name = options.launch_file_name
        if file_name is not None and ":=" in file_name:
            launch_arguments.insert(0, file_name)
            file_name = None
        path = _find_file(options.package_name, file_name)
        description = launch_file.load(path, _split_arguments(launch_arguments))
    except (LookupError_, launch_file.LaunchFileError) as error:
        print(f"[ERROR] [launch]: {error}", file=sys.stderr)
        return 1
    if options.show_args:
        print("Arguments (pass arguments as '<name>:=<value>'):\n")
        for argument in description.arguments:
            print(f"    '{argument.name}':\n        {argument.description or 'no description given'}")
            print(f"        (default: '{argument.default}')\n" if argument.default is not None else "")
        return 0
    if options.print:
        for spec in description.nodes:
            print(" ".join(spec.command))
        return 0
    return execute(description)
