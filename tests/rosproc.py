"""Real ROS processes for system tests: start, watch output, stop by PID.

Tests wait on conditions (a line of output, a message) with timeouts, never
on fixed sleeps, and every process a test starts is ended by its PID when
the test finishes, whatever happened. Timeouts scale with the machine's
measured pace, and a wait on a process lasts as long as it keeps printing
(see :mod:`pace`).
"""

from __future__ import annotations

import os
import re
import signal
import subprocess
import threading
import time
import warnings
from collections.abc import Callable, Sequence
from pathlib import Path

from pace import Patience

REPO = Path(__file__).resolve().parent.parent

#: The processes started by the current test and those still running, in order (see conftest's report hook).
STARTED: list[RosProcess] = []


class ProcessStalled(subprocess.TimeoutExpired):
    """A wait on a process that stopped making progress; its text ends with the process's output."""

    def __str__(self) -> str:
        return f"{super().__str__()}; its output:\n{self.output}"


class RosProcess:
    """A child process whose combined output is collected line by line."""

    def __init__(self, command: Sequence[str], env: dict[str, str] | None = None, cwd: Path | None = None) -> None:
        self.command = list(command)
        self.lines: list[str] = []
        self._changed = threading.Condition()
        self.popen = subprocess.Popen(
            self.command,
            stdout=subprocess.PIPE,
            stderr=subprocess.STDOUT,
            text=True,
            bufsize=1,
            env={**os.environ, "PYTHONUNBUFFERED": "1", **(env or {})},
            cwd=cwd,
            start_new_session=True,  # its own process group, led by this PID: see stop()
        )
        self._reader = threading.Thread(target=self._read, daemon=True)
        self._reader.start()
        STARTED.append(self)

    @property
    def pid(self) -> int:
        return self.popen.pid

    def _read(self) -> None:
        assert self.popen.stdout is not None
        for line in self.popen.stdout:
            with self._changed:
                self.lines.append(line.rstrip("\n"))
                self._changed.notify_all()
        with self._changed:
            self._changed.notify_all()

    @property
    def output(self) -> str:
        with self._changed:
            return "\n".join(self.lines)

    def wait_for_line(self, pattern: str, timeout: float = 30.0) -> re.Match[str]:
        """The first output line matching ``pattern``.

        Fails once the process has printed nothing for ``scaled(timeout)`` s, or has ended.
        """
        regex = re.compile(pattern)
        patience = Patience(timeout, lambda: len(self.lines))
        checked = 0
        with self._changed:
            while True:
                for line in self.lines[checked:]:
                    match = regex.search(line)
                    if match:
                        return match
                checked = len(self.lines)
                if patience.expired() or (self.popen.poll() is not None and not self._reader.is_alive()):
                    raise AssertionError(
                        f"no line matching {pattern!r} after {patience.describe()} from "
                        f"{' '.join(self.command)}; output:\n{self.output_unlocked()}"
                    )
                self._changed.wait(timeout=min(patience.remaining(), 0.5) or 0.05)

    def output_unlocked(self) -> str:
        return "\n".join(self.lines)

    def describe(self, last_lines: int = 40) -> str:
        """Command, PID, state and the last lines of output: what a failure report needs of a process."""
        code = self.popen.poll()
        state = "running" if code is None else f"exited {code}"
        with self._changed:
            tail, total = self.lines[-last_lines:], len(self.lines)
        shown = f"last {len(tail)} of {total} lines" if total > len(tail) else f"{total} lines"
        return f"$ {' '.join(self.command)}\n(PID {self.pid}, {state}; {shown})\n" + "\n".join(tail)

    def wait(self, timeout: float = 60.0) -> int:
        """The exit status, once the process ends.

        Raises :class:`ProcessStalled` (a ``subprocess.TimeoutExpired``) once
        it has printed nothing for ``scaled(timeout)`` s.
        """
        patience = Patience(timeout, lambda: len(self.lines))
        while True:
            try:
                code = self.popen.wait(timeout=min(patience.remaining(), 0.5) or 0.05)
                break
            except subprocess.TimeoutExpired:
                if patience.expired():
                    raise ProcessStalled(self.command, patience.timeout, output=self.output) from None
        self._reader.join(timeout=5.0)
        return code

    def stop(self, signum: int = signal.SIGINT, timeout: float = 20.0) -> int:
        """Send ``signum`` to this PID, wait, escalate to SIGKILL if it hangs.

        The escalation goes to the process group this PID leads: a ``ros2 run``
        front forwards signals to the node it started, and killing the front
        alone would leave a hung node running, orphaned, on the test's domain.
        """
        if self.popen.poll() is None:
            self.popen.send_signal(signum)
            try:
                return self.wait(timeout)
            except subprocess.TimeoutExpired:
                self._kill_group()
        return self.wait(timeout)

    def _kill_group(self) -> None:
        try:
            os.killpg(self.pid, signal.SIGKILL)
        except ProcessLookupError:  # the group has ended meanwhile
            pass


CRASH_SIGNALS = (signal.SIGSEGV, signal.SIGBUS, signal.SIGABRT)


def run_to_end(*command: str, timeout: float = 60.0, crash_retries: int = 0) -> tuple[int, str]:
    """Run a command to its end: (exit status, output); stopped by its PID if it overruns.

    ``crash_retries`` reruns a read-only command that died by a crash signal
    (a DDS participant's rare teardown crash), saying so; a command that
    crashes every time still fails with its last output.
    """
    for attempt in range(crash_retries + 1):
        process = RosProcess(command)
        try:
            code = process.wait(timeout)
        finally:
            process.stop()
        if -code not in CRASH_SIGNALS or attempt == crash_retries:
            return code, process.output
        warnings.warn(f"{' '.join(command)} died by {signal.Signals(-code).name}; running it again. "
                      f"Its output:\n{process.output}", stacklevel=2)
    raise AssertionError("unreachable")


def pid_alive(pid: int) -> bool:
    """Whether a process with this PID still runs (zombies count as ended)."""
    try:
        state = Path(f"/proc/{pid}/stat").read_text().split(") ")[-1].split()[0]
    except (FileNotFoundError, ProcessLookupError):
        return False
    return state != "Z"


def wait_until(condition, timeout: float, interval: float = 0.05,
               message: str | Callable[[], str] = "condition",
               progress: Callable[[], object] | None = None) -> None:
    """Poll ``condition()`` until true; fail after ``scaled(timeout)`` s without ``progress()`` changing.

    ``message`` may be a callable, to describe the state at the moment of failure.
    """
    patience = Patience(timeout, progress)
    while not condition():
        if patience.expired():
            text = message() if callable(message) else message
            raise AssertionError(f"{text} not reached after {patience.describe()}")
        time.sleep(interval)
