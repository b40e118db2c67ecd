"""Helpers shared by the network system tests: node commands and start order.

DDS discovery here can take a few seconds, and the lockstep simulator holds
step 0 until its controllers answer, so tests start the simulator first,
make sure every listener (a test node, a recorder, a monitor) has found it,
and only then start the controllers: the listeners see the run from step 0.
"""

from __future__ import annotations

from diagnostic_msgs.msg import DiagnosticArray
from pace import scaled
from rosnode import RosTestNode
from rosproc import RosProcess, wait_until

from maglev_common import topics
from maglev_common.qos import MONITORING

LS20 = "ls20_german_high_80kmh"
HS77 = "hs77_harmonic_600kmh"
# DDS over UDP alone, no shared memory: for processes on emulated hosts, and for runs that SIGKILL one.
UDP_ONLY = {"ROS_AUTOMATIC_DISCOVERY_RANGE": "SUBNET", "FASTDDS_BUILTIN_TRANSPORTS": "UDPv4"}


# The simulator's wall-clock limits, at this run's pace: a slow day must not fault a working controller.
WALL_CLOCK_LIMITS = {"startup_timeout": 60.0, "controller_timeout": 2.0}


def simulator_command(scenario: str, duration: float, *params: str) -> list[str]:
    """``ros2 run maglev_sim simulator`` with the scenario, duration and extra ``name:=value`` parameters.

    The wall-clock limits default to the node's, scaled with the pace; a ``params`` entry overrides them.
    """
    given = {param.split(":=", 1)[0] for param in params}
    limits = [f"{name}:={scaled(seconds):.3f}" for name, seconds in WALL_CLOCK_LIMITS.items() if name not in given]
    args = ["-p", f"scenario:={scenario}", "-p", f"duration:={duration}"]
    for param in (*limits, *params):
        args += ["-p", param]
    return ["ros2", "run", "maglev_sim", "simulator", "--ros-args", *args]


def container_command(index: int, count: int, *extra: str) -> list[str]:
    """The ``index``-th of ``count`` PID containers, each hosting an equal slice of the control points."""
    return ["ros2", "run", "maglev_control", "pid_container", "--ros-args",
            "-r", f"__node:=pid_container_{index}", "-p", f"partition:={index}/{count}", *extra]


def containers(start, count: int, *extra: str) -> list[RosProcess]:
    """Start ``count`` PID containers that together host every control point."""
    return [start(*container_command(k, count, *extra)) for k in range(count)]


def matched(ros: RosTestNode, topic: str) -> None:
    """Wait until the test node's reader of ``topic`` is connected to a publisher.

    Discovering a publisher is not enough: matching the two endpoints can
    take seconds more here, and what is published meanwhile is lost to the
    reader. The simulator holds step 0 until its controllers answer, so
    starting it first and the controllers after this guarantees the test sees
    the run from its first message.
    """
    wait_until(lambda: ros.matched_publishers(topic) > 0, timeout=30.0, message=f"a matched publisher of {topic}")


def heard_on_diagnostics(ros: RosTestNode, status_name: str, timeout: float = 30.0) -> None:
    """Wait until a /diagnostics status named ``status_name`` reaches the test node.

    ``matched`` sees the test's side of a match only; the node's writer may
    not have matched the test's reader yet, and what it publishes meanwhile
    on a volatile topic is lost. Readers are announced in the order they are
    created, so once the node's /diagnostics writer has reached a reader
    created after the others, its writers have matched those others too.
    Call it after creating every other listener.
    """
    inbox = ros.listen(DiagnosticArray, topics.DIAGNOSTICS, MONITORING)
    inbox.wait_for(lambda message: any(s.name == status_name for s in message.status), timeout=timeout)
