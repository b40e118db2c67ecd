"""Test-run isolation shared by every test in the repository.

Each pytest run (and each pytest-xdist worker) reserves its own ROS_DOMAIN_ID
(a lock file per id, held for the whole run) and keeps DDS discovery on this
host, so two runs at the same time on one machine, or a user's own ROS graph,
never hear each other.
"""

from __future__ import annotations

import fcntl
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

# The pace probe: plain Python work run on every core at once, so it sees the CPU share the
# suite's processes will get (a quota over all cores slows it as it slows them).
_PACE_PROBE = "s = 0\nfor i in range(1_000_000):\n    s += i * i % 7\n"
_PACE_REFERENCE_S = 0.30  # wall time of the probe on the development machine (2 cores, a normal day)
_PACE_VARIABLE = "MAGLEV_TEST_PACE"
_suite_started = time.monotonic()

# Fast DDS on Linux: domain ids 0-101 leave room for the participant ports.
_DOMAIN_IDS = range(1, 102)
_LOCK_DIR = Path(tempfile.gettempdir()) / "maglev-test-domains"
_held_lock = None


def _reserve_domain_id() -> int:
    """Take the first id whose lock file no other live test run holds."""
    global _held_lock
    _LOCK_DIR.mkdir(exist_ok=True)
    start = os.getpid() % len(_DOMAIN_IDS)
    for offset in range(len(_DOMAIN_IDS)):
        domain_id = _DOMAIN_IDS[(start + offset) % len(_DOMAIN_IDS)]
        handle = open(_LOCK_DIR / f"{domain_id}.lock", "w")  # noqa: SIM115 - held for the run
        try:
            fcntl.flock(handle, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except OSError:
            handle.close()
            continue
        _held_lock = handle
        return domain_id
    raise RuntimeError(f"all ROS domain ids {_DOMAIN_IDS.start}-{_DOMAIN_IDS.stop - 1} are in use by other test runs")


def measure_pace() -> float:
    """How many times slower than the development machine this one runs today (at least 1).

    The best of two probes: a passing hiccup must not make every timeout longer.
    """
    walls = []
    for _ in range(2):
        started = time.perf_counter()
        probes = [subprocess.Popen([sys.executable, "-S", "-c", _PACE_PROBE]) for _ in range(os.cpu_count() or 1)]
        for probe in probes:
            probe.wait()
        walls.append(time.perf_counter() - started)
    return max(1.0, min(walls) / _PACE_REFERENCE_S)


def pytest_configure(config: object) -> None:
    if _PACE_VARIABLE not in os.environ:
        os.environ[_PACE_VARIABLE] = f"{measure_pace():.2f}"
    # A pytest-xdist worker inherits the controller's environment: it takes an id of its own,
    # or two workers' system tests would share a domain.
    if "MAGLEV_TEST_DOMAIN_ID" not in os.environ or "PYTEST_XDIST_WORKER" in os.environ:
        os.environ["MAGLEV_TEST_DOMAIN_ID"] = str(_reserve_domain_id())
    os.environ["ROS_DOMAIN_ID"] = os.environ["MAGLEV_TEST_DOMAIN_ID"]
    os.environ["ROS_AUTOMATIC_DISCOVERY_RANGE"] = "LOCALHOST"
    os.environ.setdefault("ROS_LOG_DIR", str(Path(tempfile.mkdtemp(prefix="maglev-test-ros-log-"))))


def pytest_report_header(config: object) -> str:
    return (f"ROS_DOMAIN_ID={os.environ.get('ROS_DOMAIN_ID')} (reserved for this run), discovery LOCALHOST; "
            f"pace {os.environ.get(_PACE_VARIABLE)} (timeouts scale with it; set {_PACE_VARIABLE} to override)")


def pytest_terminal_summary(terminalreporter: object, exitstatus: int, config: object) -> None:
    wall = time.monotonic() - _suite_started
    terminalreporter.write_line(f"suite wall time {wall:.1f} s ({wall / 60:.1f} min) at pace "
                                f"{os.environ.get(_PACE_VARIABLE)}")
