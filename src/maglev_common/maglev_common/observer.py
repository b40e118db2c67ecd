"""``python3 -m maglev_common.observer COMMAND...``: run COMMAND as an observer of the control loop.

An observer (the monitor and its DN workers, a recorder, the Foxglove bridge)
must never delay the lockstep loop of simulator and PID nodes, yet must always
get some CPU: a recorder has to close its bag on a busy machine too. So it
runs at the lowest priority (nice 19) in the batch policy, and with the
shortest scheduler slice Linux allows (0.1 ms, Linux 6.12 and later).

The slice is what matters on a 2-core machine. Linux's EEVDF scheduler lets
a running task finish its slice (1.4 ms by default there) before a task that
wakes up takes its core, whatever their priorities. A lockstep step takes less than a millisecond, so
an observer that had just been given a core could hold a woken simulator or
PID node for more than a step. With a 0.1 ms slice it gives the core back
almost at once. Children (the monitor's DN workers) inherit all three
settings. Where the slice cannot be set (an older kernel ignores it, another
system refuses it), the priority and the policy still apply.
"""

from __future__ import annotations

import ctypes
import os
import struct
import sys
from collections.abc import Sequence

OBSERVER_NICE = 19
OBSERVER_SLICE_NS = 100_000  # Linux's shortest custom slice
_SCHED_ATTR = struct.Struct("<IIQiIQQQII")  # struct sched_attr, version 1 (56 bytes)
_SYS_SCHED_SETATTR = {"x86_64": 314, "aarch64": 274}
USAGE = "usage: python3 -m maglev_common.observer COMMAND [ARGUMENT...]"


def sched_attr(policy: int, nice: int, slice_ns: int) -> bytes:
    """The kernel's ``struct sched_attr`` for a fair-class policy; ``sched_runtime`` carries the slice."""
    return _SCHED_ATTR.pack(_SCHED_ATTR.size, policy, 0, nice, 0, slice_ns, 0, 0, 0, 0)


def _set_with_slice(policy: int, nice: int, slice_ns: int) -> bool:
    """One ``sched_setattr`` call for this process; False where the system has no such call or refuses it."""
    number = _SYS_SCHED_SETATTR.get(os.uname().machine)
    if number is None or not sys.platform.startswith("linux"):
        return False
    attr = ctypes.create_string_buffer(sched_attr(policy, nice, slice_ns), _SCHED_ATTR.size)
    return ctypes.CDLL(None, use_errno=True).syscall(number, 0, attr, 0) == 0


def become_observer() -> None:
    """Give this process (and the children it will start) an observer's priority, policy and slice."""
    if _set_with_slice(os.SCHED_BATCH, OBSERVER_NICE, OBSERVER_SLICE_NS):
        return
    os.setpriority(os.PRIO_PROCESS, 0, OBSERVER_NICE)
    try:
        os.sched_setscheduler(0, os.SCHED_BATCH, os.sched_param(0))
    except (AttributeError, OSError):  # no batch policy on this system: the priority alone
        pass


def main(argv: Sequence[str] | None = None) -> int:
    """Set the observer's scheduling, then become COMMAND (same PID: signals reach it directly)."""
    command = list(sys.argv[1:] if argv is None else argv)
    if not command or command[0] in ("-h", "--help"):
        print(USAGE, file=sys.stderr if not command else sys.stdout)
        return 0 if command else 2
    become_observer()
    try:
        os.execvp(command[0], command)
    except OSError as error:
        print(f"observer: cannot run {command[0]!r}: {error.strerror}", file=sys.stderr)
        return 127
    return 0  # not reached: execvp replaced this process


if __name__ == "__main__":
    sys.exit(main())
