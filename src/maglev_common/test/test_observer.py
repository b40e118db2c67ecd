"""The observer prefix: what a command run under it gets from the scheduler."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest

from maglev_common.observer import OBSERVER_NICE, OBSERVER_SLICE_NS, USAGE, sched_attr

PROBE = """
import os
slices = [line.split(":")[1].strip() for line in open("/proc/self/sched") if line.startswith("se.slice")]
child = os.fork()
if child == 0:  # a DN worker of the monitor: a child of the observer
    os._exit(os.sched_getscheduler(0) == os.SCHED_BATCH and os.getpriority(os.PRIO_PROCESS, 0) == 19)
_, status = os.waitpid(child, 0)
print(os.sched_getscheduler(0), os.getpriority(os.PRIO_PROCESS, 0), os.waitstatus_to_exitcode(status), *slices)
"""


def observe(*command: str) -> subprocess.CompletedProcess[str]:
    src = str(Path(__file__).resolve().parents[1])
    return subprocess.run([sys.executable, "-m", "maglev_common.observer", *command], capture_output=True,
                          text=True, timeout=60, env={**os.environ, "PYTHONPATH": src})


def test_sched_attr_is_the_kernels_version_1_layout() -> None:
    attr = sched_attr(os.SCHED_BATCH, 19, 100_000)
    assert len(attr) == 56
    assert int.from_bytes(attr[:4], "little") == 56 and int.from_bytes(attr[4:8], "little") == os.SCHED_BATCH
    assert int.from_bytes(attr[16:20], "little", signed=True) == 19
    assert int.from_bytes(attr[24:32], "little") == 100_000  # sched_runtime: the slice


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="Linux scheduling")
def test_a_command_run_as_observer_and_its_children_get_batch_policy_nice_19_and_the_short_slice() -> None:
    result = observe(sys.executable, "-c", PROBE)
    assert result.returncode == 0, result.stderr
    policy, nice, child_ok, *slices = result.stdout.split()
    assert (int(policy), int(nice), int(child_ok)) == (os.SCHED_BATCH, OBSERVER_NICE, 1), result.stdout
    kernel = tuple(int(part) for part in os.uname().release.split(".")[:2] if part.isdigit())
    if slices and kernel >= (6, 12):  # custom slices of fair tasks
        assert int(slices[0]) == OBSERVER_SLICE_NS, result.stdout


def test_without_a_command_it_prints_its_usage_and_fails_and_a_missing_command_is_named() -> None:
    empty = observe()
    assert empty.returncode == 2 and USAGE in empty.stderr
    missing = observe("no-such-command-of-maglev")
    assert missing.returncode == 127 and "cannot run 'no-such-command-of-maglev'" in missing.stderr, missing.stderr
