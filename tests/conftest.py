"""Fixtures of the system tests: the built workspace and process cleanup."""

from __future__ import annotations

import os
import shutil
from collections.abc import Iterator

import pytest
from rosproc import REPO, STARTED, RosProcess


@pytest.fixture(scope="session", autouse=True)
def workspace() -> None:
    """The system tests need the built workspace on the environment."""
    if not (REPO / "ros_ws" / "install" / "local_setup.bash").is_file() or not shutil.which("ros2"):
        pytest.exit("the workspace is not set up: run the tests with ./dev test", returncode=4)
    if "maglev_msgs" not in os.environ.get("AMENT_PREFIX_PATH", ""):
        pytest.exit("the workspace is not on the environment: run the tests with ./dev test", returncode=4)


@pytest.hookimpl(hookwrapper=True)
def pytest_runtest_protocol(item: pytest.Item, nextitem: pytest.Item | None) -> Iterator[None]:
    STARTED[:] = [p for p in STARTED if p.popen.poll() is None]  # earlier tests' processes that still run
    yield


@pytest.hookimpl(hookwrapper=True)
def pytest_runtest_makereport(item: pytest.Item, call: pytest.CallInfo) -> Iterator[None]:
    """A failing test's report ends with the output of every process it started or that still runs.

    A wait on one process that times out names only that one; the cause is often in another
    (a simulator that never came up, a controller that crashed).
    """
    outcome = yield
    report = outcome.get_result()
    if not report.failed:
        return
    for process in STARTED:
        report.sections.append((f"process {process.pid} ({' '.join(process.command[:4])})", process.describe()))


@pytest.fixture
def processes() -> Iterator[list[RosProcess]]:
    """Processes a test starts; each is stopped by its PID at teardown."""
    started: list[RosProcess] = []
    yield started
    for process in reversed(started):
        process.stop()


@pytest.fixture
def start(processes: list[RosProcess]):
    """``start('ros2', 'run', ...)`` -> a tracked RosProcess."""

    def _start(*command: str, env: dict[str, str] | None = None) -> RosProcess:
        process = RosProcess(command, env=env)
        processes.append(process)
        return process

    return _start


@pytest.fixture
def ros():
    """A test's own ROS node (subscriptions, inboxes), closed at teardown."""
    from rosnode import RosTestNode  # rclpy only for the tests that ask for it

    node = RosTestNode()
    yield node
    node.close()


@pytest.fixture
def ros_over_udp(monkeypatch: pytest.MonkeyPatch):
    """``ros``, and every process the test starts, over UDP alone: for tests that SIGKILL a node.

    Fast DDS 3.2's shared-memory transport does not survive a SIGKILL that lands inside its
    receive loop: the simulator can then block for good in a publish, on a lock the dead process
    held, or keep writing into the dead process's old port, which a restart takes over and never
    hears (each seen within 30-40 kills under a half-core cap; over UDP, 0 in 40).
    """
    from network import UDP_ONLY
    from rosnode import RosTestNode

    for name, value in UDP_ONLY.items():
        monkeypatch.setenv(name, value)  # read by rclpy.init below and by every process started after
    node = RosTestNode()
    yield node
    node.close()
