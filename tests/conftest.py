"""Fixtures of the system tests: the built workspace and process cleanup."""

from __future__ import annotations

import os
import shutil
from collections.abc import Iterator

import pytest
from rosproc import REPO, RosProcess


@pytest.fixture(scope="session", autouse=True)
def workspace() -> None:
    """The system tests need the built workspace on the environment."""
    if not (REPO / "ros_ws" / "install" / "local_setup.bash").is_file() or not shutil.which("ros2"):
        pytest.exit("the workspace is not set up: run the tests with ./dev test", returncode=4)
    if "maglev_msgs" not in os.environ.get("AMENT_PREFIX_PATH", ""):
        pytest.exit("the workspace is not on the environment: run the tests with ./dev test", returncode=4)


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
