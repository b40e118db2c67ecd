"""Test-run isolation shared by every test in the repository.

Each pytest run reserves its own ROS_DOMAIN_ID (a lock file per id, held for
the whole run) and keeps DDS discovery on this host, so two runs at the same
time on one machine, or a user's own ROS graph, never hear each other.
"""

from __future__ import annotations

import fcntl
import os
import tempfile
from pathlib import Path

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


def pytest_configure(config: object) -> None:
    if "MAGLEV_TEST_DOMAIN_ID" not in os.environ:
        os.environ["MAGLEV_TEST_DOMAIN_ID"] = str(_reserve_domain_id())
    os.environ["ROS_DOMAIN_ID"] = os.environ["MAGLEV_TEST_DOMAIN_ID"]
    os.environ["ROS_AUTOMATIC_DISCOVERY_RANGE"] = "LOCALHOST"
    os.environ.setdefault("ROS_LOG_DIR", str(Path(tempfile.mkdtemp(prefix="maglev-test-ros-log-"))))


def pytest_report_header(config: object) -> str:
    return f"ROS_DOMAIN_ID={os.environ.get('ROS_DOMAIN_ID')} (reserved for this run), discovery LOCALHOST"
