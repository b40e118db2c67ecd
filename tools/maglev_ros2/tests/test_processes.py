"""A node started by the front ends with it, even when the front is killed outright."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

SLEEPER = "import time; print('ready', flush=True); time.sleep(600)"
FRONT = ("import sys; from maglev_ros2.processes import run_forwarding_signals; "
         f"sys.exit(run_forwarding_signals([sys.executable, '-c', {SLEEPER!r}]))")


def children(pid: int) -> list[int]:
    return [int(c) for c in Path(f"/proc/{pid}/task/{pid}/children").read_text().split()]


def alive(pid: int) -> bool:
    """Running, not merely a zombie waiting for whoever adopted it to reap it."""
    try:
        state = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0]
    except FileNotFoundError:
        return False
    return state != "Z"


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="parent-death signal is Linux's")
def test_a_node_ends_when_its_front_is_killed_by_sigkill() -> None:
    front = subprocess.Popen([sys.executable, "-c", FRONT], stdout=subprocess.PIPE, text=True)
    node = None
    try:
        assert front.stdout is not None and front.stdout.readline().strip() == "ready"
        (node,) = children(front.pid)
        front.kill()
        front.wait()
        patience = time.monotonic() + 60.0  # a signal delivery, not CPU-bound work
        while alive(node) and time.monotonic() < patience:
            time.sleep(0.05)
        assert not alive(node), f"the node {node} outlived its killed front"
    finally:
        front.kill()
        front.wait()
        if node is not None and alive(node):
            os.kill(node, signal.SIGKILL)
