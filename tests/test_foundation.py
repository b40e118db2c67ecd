"""System tests of the workspace foundation: interfaces over DDS, ros2 run/launch/topic/node."""

from __future__ import annotations

import json
import re
import signal
import sys
import textwrap
from pathlib import Path

import pytest
from pace import scaled
from rosproc import REPO, pid_alive, run_to_end, wait_until

pytestmark = pytest.mark.system

MESSAGE_FILES = sorted(p.stem for p in (REPO / "src" / "maglev_msgs" / "msg").glob("*.msg"))


@pytest.mark.quick
def test_every_maglev_message_round_trips_between_two_processes(start) -> None:
    relay = start("ros2", "run", "maglev_common", "interface_relay")
    relay.wait_for_line(r"relaying \d+ maglev_msgs types")
    code, output = run_to_end("ros2", "run", "maglev_common", "interface_probe", "--timeout", "30")
    report = json.loads(output[output.index("{") : output.rindex("}") + 1])
    assert sorted(report) == MESSAGE_FILES
    assert report == {name: "equal" for name in MESSAGE_FILES}
    assert code == 0


@pytest.fixture
def two_node_launch(tmp_path: Path) -> Path:
    (tmp_path / "params.yaml").write_text(
        textwrap.dedent("""\
        /demo/beat_a:
          ros__parameters:
            message: value-from-params-file
            rate: 20.0
        """)
    )
    launch = tmp_path / "two.launch.yaml"
    launch.write_text(
        textwrap.dedent("""\
        launch:
        - arg:
            name: greeting
            default: hello
        - node:
            pkg: maglev_common
            exec: heartbeat
            name: beat_a
            namespace: demo
            output: screen
            param:
            - from: $(dirname)/params.yaml
        - node:
            pkg: maglev_common
            exec: heartbeat
            name: beat_b
            namespace: demo
            output: screen
            param:
            - name: message
              value: $(var greeting)
            - name: rate
              value: 5.0
        """)
    )
    return launch


def echo_once(topic: str) -> str:
    code, output = run_to_end("ros2", "topic", "echo", topic, "--once", "--timeout", f"{scaled(20.0):.0f}")
    assert code == 0, output
    return output


@pytest.mark.quick
def test_launch_starts_both_nodes_applies_parameters_and_stops_on_sigint(start, two_node_launch: Path) -> None:
    launch = start("ros2", "launch", str(two_node_launch), "greeting:=from-launch-argument")
    pids = [
        int(launch.wait_for_line(rf"\[heartbeat-{k}\]: process started with pid \[(\d+)\]").group(1)) for k in (1, 2)
    ]
    launch.wait_for_line(r"\[demo\.beat_a\]: publishing")
    launch.wait_for_line(r"\[demo\.beat_b\]: publishing")

    def both_listed() -> bool:  # each call is a fresh participant, whose discovery can outlast its settle time
        code, nodes = run_to_end("ros2", "node", "list", crash_retries=1)
        return code == 0 and {"/demo/beat_a", "/demo/beat_b"} <= set(nodes.split())

    wait_until(both_listed, timeout=60, interval=0.5, message="both nodes in `ros2 node list`")
    assert "data: value-from-params-file" in echo_once("/demo/beat_a/heartbeat")
    assert "data: from-launch-argument" in echo_once("/demo/beat_b/heartbeat")

    assert launch.stop(signal.SIGINT) == 0
    assert "process has finished cleanly" in launch.output
    assert not [pid for pid in pids if pid_alive(pid)]


def test_topic_info_and_hz_have_ros2cli_layout(start) -> None:
    start("ros2", "run", "maglev_common", "heartbeat", "--ros-args", "-r", "__node:=beat", "-p", "rate:=50.0")
    code, info = run_to_end("ros2", "topic", "info", "/beat/heartbeat", crash_retries=1)
    assert code == 0
    assert info.splitlines()[:3] == ["Type: std_msgs/msg/String", "Publisher count: 1", "Subscription count: 0"]
    code, verbose = run_to_end("ros2", "topic", "info", "-v", "/beat/heartbeat", crash_retries=1)
    assert "Endpoint type: PUBLISHER" in verbose and "Reliability: RELIABLE" in verbose
    hz = start("ros2", "topic", "hz", "/beat/heartbeat")
    rate = float(hz.wait_for_line(r"average rate: ([\d.]+)").group(1))
    assert 30.0 < rate < 70.0  # a 50 Hz timer, measured on a loaded 2-core machine

    def listed() -> bool:  # each call is a fresh participant; here its discovery can outlast the settle time
        code, listing = run_to_end("ros2", "topic", "list", "-t", crash_retries=1)
        return code == 0 and "/beat/heartbeat [std_msgs/msg/String]" in listing.splitlines()

    wait_until(listed, timeout=60, interval=0.5, message="the heartbeat in `ros2 topic list -t`")


@pytest.mark.parametrize("signum", [signal.SIGINT, signal.SIGTERM], ids=["SIGINT", "SIGTERM"])
@pytest.mark.parametrize(
    "package, executable",
    [
        ("maglev_sim", "simulator"),
        ("maglev_control", "pid_controller"),
        ("maglev_monitor", "monitor"),
    ],
)
def test_each_node_starts_logs_and_stops_cleanly(start, package: str, executable: str, signum: int) -> None:
    node = start("ros2", "run", package, executable)
    node.wait_for_line(r"\[INFO\]")
    assert node.stop(signum) == 0
    assert f"shutting down ({signal.Signals(signum).name})" in node.output


STUCK_NODE = """
import sys, threading
from rclpy.node import Node
from maglev_common import runtime

class Stuck(Node):
    def __init__(self):
        super().__init__("stuck")
        self.create_timer(0.01, lambda: runtime.request_stop(0, "done"))

    def close(self):
        print("closing", flush=True)
        threading.Event().wait()  # a cleanup step that never returns

runtime.SHUTDOWN_STEP_LIMIT = float(sys.argv[1])
sys.exit(runtime.run_nodes(lambda _args: [Stuck()], sys.argv))
"""


def test_a_node_whose_cleanup_hangs_says_where_and_exits_1() -> None:
    """A hung shutdown must not leave the process running unseen: the watchdog prints the stacks and exits."""
    code, output = run_to_end(sys.executable, "-c", STUCK_NODE, "1.0")
    assert code == 1, output
    assert "closing" in output and "Timeout" in output, output
    assert re.search(r'File ".*", line \d+ in close', output), output


def test_stopping_a_hung_front_also_ends_the_child_it_started(start) -> None:
    """The harness's SIGKILL goes to the group: the node behind a ``ros2 run``-style front does not live on."""
    front = start(sys.executable, "-c", "import subprocess, sys, signal\n"
                  "signal.signal(signal.SIGINT, signal.SIG_IGN)\n"
                  "child = subprocess.Popen([sys.executable, '-c', 'import signal, time\\n"
                  "signal.signal(signal.SIGINT, signal.SIG_IGN)\\nprint(1, flush=True)\\ntime.sleep(600)'])\n"
                  "print('child', child.pid, flush=True)\nchild.wait()")
    child = int(front.wait_for_line(r"^child (\d+)").group(1))
    front.wait_for_line(r"^1$")
    assert front.stop(timeout=0.5) == -signal.SIGKILL
    wait_until(lambda: not pid_alive(child), timeout=10, message=f"the child {child} ended")


def test_run_to_end_reruns_a_crashed_query_once_and_reports_a_steady_crash(tmp_path: Path) -> None:
    """A command that crashes once is rerun (with a warning); one that always crashes fails with its exit status."""
    marker = tmp_path / "crashed-once"
    crash_once = ("import os, pathlib, signal, sys; m = pathlib.Path(sys.argv[1])\n"
                  "if not m.exists(): m.touch(); print('crashing', flush=True); os.kill(os.getpid(), signal.SIGSEGV)\n"
                  "print('answered')")
    with pytest.warns(UserWarning, match=r"died by SIGSEGV.*\n.*crashing"):
        assert run_to_end(sys.executable, "-c", crash_once, str(marker), crash_retries=1) == (0, "answered")
    always = "import os, signal; os.kill(os.getpid(), signal.SIGSEGV)"
    with pytest.warns(UserWarning):
        assert run_to_end(sys.executable, "-c", always, crash_retries=1)[0] == -signal.SIGSEGV
    assert run_to_end(sys.executable, "-c", always)[0] == -signal.SIGSEGV


def test_ros2_run_unknown_package_or_executable_fails_like_ros2cli() -> None:
    code, output = run_to_end("ros2", "run", "no_such_package", "talker")
    assert (code, output.strip()) == (1, "Package 'no_such_package' not found")
    code, output = run_to_end("ros2", "run", "maglev_common", "no_such_executable")
    assert (code, output.strip()) == (1, "No executable found")


def test_malformed_launch_file_names_line_and_field(tmp_path: Path) -> None:
    launch = tmp_path / "bad.launch.yaml"
    launch.write_text("launch:\n- node:\n    pkg: maglev_common\n    exec: heartbeat\n    colour: red\n")
    code, output = run_to_end("ros2", "launch", str(launch))
    assert code == 1
    assert f"{launch}:5: launch[0].node.colour: unknown field" in output
