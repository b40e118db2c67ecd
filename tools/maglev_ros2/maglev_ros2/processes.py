"""Child processes that stop cleanly: signals forwarded, escalation on timeout."""

from __future__ import annotations

import os
import signal
import subprocess
from collections.abc import Sequence

# launch's defaults: SIGINT, then SIGTERM after 5 s, then SIGKILL.
SIGINT_TIMEOUT = 5.0
SIGTERM_TIMEOUT = 5.0


def child_environment(extra: dict[str, str] | None = None) -> dict[str, str]:
    """Environment for a node: unbuffered output so logs appear as they happen."""
    env = dict(os.environ)
    env.setdefault("PYTHONUNBUFFERED", "1")
    env.setdefault("RCUTILS_LOGGING_BUFFERED_STREAM", "0")
    env.update(extra or {})
    return env


def exit_status(returncode: int) -> int:
    """A shell-style status: 128 + signal for a child ended by a signal."""
    return 128 - returncode if returncode < 0 else returncode


def stop(process: subprocess.Popen, first_signal: int = signal.SIGINT) -> int:
    """End ``process`` gently, escalating to SIGTERM and SIGKILL; return its code."""
    escalation = [(first_signal, SIGINT_TIMEOUT), (signal.SIGTERM, SIGTERM_TIMEOUT), (signal.SIGKILL, None)]
    for signum, timeout in escalation:
        if process.poll() is not None:
            break
        try:
            process.send_signal(signum)
        except ProcessLookupError:
            break
        try:
            process.wait(timeout=timeout)
        except subprocess.TimeoutExpired:
            continue
    return process.wait()


def run_forwarding_signals(command: Sequence[str]) -> int:
    """Run ``command`` in the foreground; SIGINT/SIGTERM go to it; return its status."""
    process = subprocess.Popen(list(command), env=child_environment())

    def forward(signum: int, _frame: object) -> None:
        if process.poll() is None:
            process.send_signal(signum)

    previous = {s: signal.signal(s, forward) for s in (signal.SIGINT, signal.SIGTERM)}
    try:
        return exit_status(process.wait())
    finally:
        for signum, handler in previous.items():
            signal.signal(signum, handler)
