"""The network across hosts: simulator, PID nodes and a listener on three
hosts (network namespaces joined by a bridge), discovering each other over
UDP multicast as separate machines on one subnet would; and the simulator,
the PID nodes and the guideway node on three hosts."""

from __future__ import annotations

import os
import shutil
import subprocess
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pytest
from network import UDP_ONLY, simulator_command
from pace import scaled
from rosproc import RosProcess

from maglev_sim.runner import run
from maglev_sim.scenario import load_scenario

pytestmark = [
    pytest.mark.system,
    pytest.mark.skipif(os.geteuid() != 0 or shutil.which("ip") is None,
                       reason="network namespaces need root and iproute2"),
]

SCENARIO, DURATION = "ls20_german_high_80kmh", 4.0  # outlasts the listener's discovery


def ip(*args: str) -> None:
    subprocess.run(["ip", *args], check=True, capture_output=True, text=True, timeout=30)


@dataclass
class Hosts:
    names: dict[str, str]  # role -> network namespace

    def run(self, role: str, *command: str) -> RosProcess:
        """Start ``command`` on host ``role`` (``ip netns exec`` execs it: same PID)."""
        # its virtual Ethernet only: no shared memory, no loopback shortcut
        return RosProcess(["ip", "netns", "exec", self.names[role], *command], env=UDP_ONLY)


@pytest.fixture
def hosts() -> Iterator[Hosts]:
    """Three hosts on a bridged 10.213.<domain>.0/24 subnet, removed afterwards."""
    tag = f"mg{int(os.environ['ROS_DOMAIN_ID']):03d}"
    bridge, names = f"br{tag}", {role: f"{tag}{role[0]}" for role in ("simulator", "controllers", "listener")}
    subnet = int(os.environ["ROS_DOMAIN_ID"])
    try:
        ip("link", "add", bridge, "type", "bridge")
        ip("link", "set", bridge, "type", "bridge", "mcast_snooping", "0")
        ip("link", "set", bridge, "up")
        for number, namespace in enumerate(names.values(), start=1):
            ip("netns", "add", namespace)
            ip("link", "add", f"v{namespace}", "type", "veth", "peer", "name", f"e{namespace}")
            ip("link", "set", f"e{namespace}", "netns", namespace)
            ip("link", "set", f"v{namespace}", "master", bridge)
            ip("link", "set", f"v{namespace}", "up")
            ip("-n", namespace, "addr", "add", f"10.213.{subnet}.{number}/24", "dev", f"e{namespace}")
            ip("-n", namespace, "link", "set", f"e{namespace}", "up")
            ip("-n", namespace, "link", "set", "lo", "up")
            ip("-n", namespace, "route", "add", "224.0.0.0/4", "dev", f"e{namespace}")
        yield Hosts(names)
    finally:
        for namespace in names.values():
            subprocess.run(["ip", "netns", "del", namespace], capture_output=True, timeout=30)
        subprocess.run(["ip", "link", "del", bridge], capture_output=True, timeout=30)


def assert_record_equals_in_process(record: Path, scenario: str, duration: float, keys: tuple[str, ...]) -> None:
    """The simulator's record of a distributed run has every 1 ms step, each bit-identical in-process."""
    distributed = np.load(record)
    expected = run(load_scenario(scenario).with_duration(duration), mode="stepwise").series
    steps = len(distributed["time"])
    assert steps == round(duration / 1e-3)
    for key in keys:
        np.testing.assert_array_equal(distributed[key], expected[key][:steps], err_msg=key)


def test_lockstep_run_across_three_hosts_equals_the_in_process_run(hosts: Hosts, tmp_path: Path) -> None:
    record = tmp_path / "across_hosts.npz"
    started: list[RosProcess] = []
    try:
        # The simulator holds step 0 until every control point answers, so the
        # listener can join first and see the whole run.
        simulator = hosts.run("simulator", *simulator_command(SCENARIO, DURATION, f"record_path:={record}"))
        started.append(simulator)
        layout = hosts.run("listener", "ros2", "topic", "echo", "/maglev/layout", "--once",
                           "--timeout", f"{scaled(60.0):.0f}", "--field", "vehicle")
        started.append(layout)
        assert layout.wait(timeout=90) == 0, layout.output
        assert layout.output.splitlines()[0] == "ls20"
        # The listener's host knows the simulator now; with the type given, echo also waits for it.
        frames = hosts.run("listener", "ros2", "topic", "echo", "/maglev/sensors", "maglev_msgs/msg/SensorFrame",
                           "--field", "step")
        started.append(frames)
        started.append(hosts.run("controllers", "ros2", "run", "maglev_control", "pid_container"))
        assert simulator.wait(timeout=120) == 0, simulator.output
        frames.wait_for_line(r"^\d+$", timeout=30)
    finally:
        for process in reversed(started):
            process.stop()
    assert_record_equals_in_process(record, SCENARIO, DURATION, ("gap", "current", "accel", "voltage"))


GIRDER, GIRDER_DURATION = "ls20_girder_80kmh", 2.0


def test_guideway_node_on_its_own_host_equals_the_staggered_in_process_run(hosts: Hosts, tmp_path: Path) -> None:
    """The guideway node on the third host answers each step's loads over the wire; no bit differs."""
    record = tmp_path / "guideway_across_hosts.npz"
    started: list[RosProcess] = []
    try:
        simulator = hosts.run("simulator", *simulator_command(GIRDER, GIRDER_DURATION, f"record_path:={record}",
                                                              "guideway_node:=true"))
        started.append(simulator)
        started.append(hosts.run("listener", "ros2", "run", "maglev_sim", "guideway", "--ros-args",
                                 "-p", f"scenario:={GIRDER}", "-p", f"duration:={GIRDER_DURATION}"))
        started.append(hosts.run("controllers", "ros2", "run", "maglev_control", "pid_container"))
        assert simulator.wait(timeout=120) == 0, simulator.output
    finally:
        for process in reversed(started):
            process.stop()
    assert_record_equals_in_process(record, GIRDER, GIRDER_DURATION, ("gap", "gap_rate", "current", "accel", "voltage"))
