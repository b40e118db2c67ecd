"""Child processes that stop cleanly: signals forwarded, escalation on timeout."""

from __future__ import annotations

import ctypes
import os
import signal
import subprocess
import sys
from collections.abc import Callable, Sequence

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


PR_SET_PDEATHSIG = 1  # prctl(2): the signal a child gets when its parent dies


def ending_with_parent() -> Callable[[], None] | None:
    """A ``preexec_fn`` that has the child sent SIGTERM should this process die (Linux).

    A front killed with SIGKILL (a hung stop escalated, ``kill -9``) cannot
    forward anything: without this its node lived on, unseen, still on the
    network. SIGTERM, not SIGKILL, so a recorder still closes its bag.
    """
    if not sys.platform.startswith("linux"):
        return None
    libc = ctypes.CDLL(None, use_errno=True)  # loaded before the fork: the child only calls it
    parent = os.getpid()

    def prepare() -> None:
        libc.prctl(PR_SET_PDEATHSIG, signal.SIGTERM)
        if os.getppid() != parent:  # the parent died before prctl took effect
            os.kill(os.getpid(), signal.SIGTERM)

    return prepare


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
    process = subprocess.Popen(list(command), env=child_environment(), preexec_fn=ending_with_parent())

    def forward(signum: int, _frame: object) -> None:
        if process.poll() is None:
            process.send_signal(signum)

    previous = {s: signal.signal(s, forward) for s in (signal.SIGINT, signal.SIGTERM)}
    try:
        return exit_status(process.wait())
    finally:
        for signum, handler in previous.items():
            signal.signal(signum, handler)
