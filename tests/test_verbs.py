"""System tests of the operators' ros2 verbs against running nodes: param, topic pub/echo --csv, service,
node info, interface, and the bag options (--exclude-regex, --start-paused, --playback-duration, latched
topics from --start-offset)."""

from __future__ import annotations

import re
import signal
from pathlib import Path

import pytest
from bagtools import info_counts
from network import LS20, simulator_command
from pace import scaled
from rosproc import REPO, run_to_end, wait_until
from test_bags import make_bag

pytestmark = pytest.mark.system


def ros2(*args: str, timeout: float = 60.0) -> tuple[int, str]:
    """A ``ros2`` verb run to its end; rerun once if the middleware crashed under it (the rerun is reported)."""
    return run_to_end("ros2", *args, timeout=timeout, crash_retries=1)


def succeeds(*args: str) -> str:
    """The output of a ``ros2`` verb that must exit 0."""
    code, output = ros2(*args)
    assert code == 0, output
    return output


def prints(line: str, *args: str) -> None:
    """A ``ros2`` verb exits 0 having printed ``line`` (among whatever DDS may warn about on a loaded day)."""
    output = succeeds(*args)
    assert line in output.splitlines(), output


@pytest.fixture
def heartbeat(start):
    """A node with a publisher and rclpy's parameter services: /beat."""
    beat = start("ros2", "run", "maglev_common", "heartbeat", "--ros-args", "-r", "__node:=beat", "-p", "rate:=20.0")
    beat.wait_for_line(r"publishing")

    def listed() -> bool:  # a fresh participant per call: its discovery may outlast the settle time
        code, output = ros2("node", "list")
        return code == 0 and "/beat" in output.split()

    wait_until(listed, timeout=60, interval=0.5, message="/beat in `ros2 node list`")
    return beat


def test_param_set_tunes_a_running_pid_node(start, tmp_path: Path) -> None:
    """kp of a container-hosted PID node: listed, read, changed (the law logs it), refused, dumped, loaded."""
    start(*simulator_command(LS20, 120.0))
    container = start("ros2", "run", "maglev_control", "pid_container")
    point = container.wait_for_line(r"\[maglev\.control\.(\w+)\]: control point \d+ .*ready").group(1)
    node = f"/maglev/control/{point}"
    wait_until(lambda: "  kp" in ros2("param", "list", node)[1].splitlines(), timeout=60, interval=0.5,
               message=f"kp in `ros2 param list {node}`")
    assert re.search(r"^  kp \(type: double\)$", succeeds("param", "list", node, "--param-type"), re.M)
    assert re.search(r"^Double value is: [\d.e+]+$", succeeds("param", "get", node, "kp"), re.M)

    prints("Set parameter successful", "param", "set", node, "kp", "30000.0")
    prints("Double value is: 30000.0", "param", "get", node, "kp")
    container.wait_for_line(rf"\[maglev\.control\.{point}\]: gains changed: {{'kp': 30000.0}}")
    code, output = ros2("param", "set", node, "kp", "-5.0")
    assert code == 1 and "Setting parameter failed: kp must be >= 0" in output, output
    prints("30000.0", "param", "get", node, "kp", "--hide-type")
    assert f"{node}:\n  ros__parameters:\n" in succeeds("param", "dump", node)
    assert "    kp: 30000.0" in succeeds("param", "dump", node)

    params = tmp_path / "gains.yaml"
    params.write_text(f"{point}:\n  ros__parameters:\n    ki: 1234.5\n")
    prints("Set parameter ki successful", "param", "load", node, str(params))
    prints("Double value is: 1234.5", "param", "get", node, "ki")


def test_param_load_of_a_dump_skips_its_read_only_parameters(heartbeat, tmp_path: Path) -> None:
    """A dump holds start_type_description_service, which a running node refuses: load skips it, saying so."""
    succeeds("param", "dump", "/beat", "--output-dir", str(tmp_path))
    lines = succeeds("param", "load", "/beat", str(tmp_path / "beat.yaml")).splitlines()
    assert "Skipping read-only parameter(s), which only a node's start sets: start_type_description_service" in lines
    assert "Set parameter rate successful" in lines and "Set parameter use_sim_time successful" in lines


def test_param_set_of_a_wrong_type_names_both_types(heartbeat) -> None:
    """rclpy's refusal numbers the types ("expected '3' got '4'"): the operator reads their names."""
    code, output = ros2("param", "set", "/beat", "rate", "fast")
    assert code == 1, output
    assert "Setting parameter failed: Wrong parameter type, expected type 'double', got 'string'" in output.splitlines()


def test_a_launched_network_names_every_control_point_and_param_set_reaches_one(start) -> None:
    """Containers started by a launch file with ``name:``: each control point keeps its own node name."""
    from maglev_sim.scenario import load_scenario
    from maglev_sim.simulation import Simulation

    scenario = load_scenario(LS20)
    names = [p.name for p in Simulation(scenario.model, scenario.with_duration(0.01)).layout]
    launch = start("ros2", "launch", "maglev_bringup", "network.launch.yaml", f"scenario:={LS20}", "duration:=600.0")
    launch.wait_for_line(r"\[maglev\.simulator\]: .*lockstep")
    expected = {f"/maglev/control/{name}" for name in names} | {"/maglev/control/pid_container_0",
                                                                 "/maglev/control/pid_container_1"}
    seen: list[str] = []

    def every_node_listed() -> bool:  # a graph verb may answer before discovery is complete: ask again
        code, output = ros2("node", "list")
        seen[:] = output.split()
        return code == 0 and expected <= set(seen)

    wait_until(every_node_listed, timeout=120, interval=1.0, message="every control point in `ros2 node list`")
    assert seen.count("/maglev/control/pid_container_0") == 1, seen  # not one per hosted node
    target = names[3]
    prints("Set parameter successful", "param", "set", f"/maglev/control/{target}", "kp", "31000.0")
    launch.wait_for_line(rf"\[maglev\.control\.{target}\]: gains changed: {{'kp': 31000.0}}")
    assert "Publisher already registered" not in launch.output


def test_topic_pub_waits_for_the_subscriber_and_echo_prints_csv(start) -> None:
    echo = start("ros2", "topic", "echo", "--csv", "/verbs/header", "std_msgs/msg/Header")
    pub = ros2("topic", "pub", "-t", "3", "-r", "20", "/verbs/header", "std_msgs/msg/Header",
               "{stamp: {sec: 12, nanosec: 34}, frame_id: hs77}")
    assert pub[0] == 0, pub[1]
    assert "Waiting for at least 1 matching subscription(s)..." in pub[1]  # -t waits for one by default
    assert "publishing #3: std_msgs.msg.Header(stamp=builtin_interfaces.msg.Time(sec=12, nanosec=34)" in pub[1]
    for _ in range(3):
        echo.wait_for_line(r"^12,34,hs77$")
    wait_until(lambda: echo.output.splitlines().count("12,34,hs77") == 3, timeout=10, message="3 CSV lines")

    code, output = ros2("topic", "pub", "--once", "/verbs/header", "std_msgs/msg/Header", "{frame: x}")
    assert code == 1 and "Failed to populate field" in output and "no field 'frame'" in output, output


def test_topic_echo_of_a_topic_with_another_type_fails_naming_both(start) -> None:
    """DDS never matches endpoints of different types: echo says so instead of waiting in silence."""
    start("ros2", "run", "maglev_common", "heartbeat", "--ros-args", "-r", "__node:=other").wait_for_line("publishing")
    code, output = ros2("topic", "echo", "/other/heartbeat", "std_msgs/msg/Header")
    assert code == 1 and ("Cannot echo topic '/other/heartbeat' as type 'std_msgs/msg/Header', as it has another "
                          "type: [std_msgs/msg/String]") in output.splitlines(), output


def test_topic_hz_says_no_new_messages_once_the_publisher_stopped(start) -> None:
    """The last average must not outlive the publisher: a second without messages reads "no new messages"."""
    pulse = start("ros2", "run", "maglev_common", "heartbeat", "--ros-args", "-r", "__node:=pulse", "-p", "rate:=20.0")
    pulse.wait_for_line("publishing")
    hz = start("ros2", "topic", "hz", "/pulse/heartbeat")
    hz.wait_for_line(r"^average rate: ")
    pulse.stop()
    stopped = len(hz.lines)
    # Only messages already queued (QoS depth 10) can still arrive: a few reports later the rate must be gone.
    wait_until(lambda: "no new messages" in hz.lines[stopped:] or
               sum(line.startswith("average rate: ") for line in hz.lines[stopped:]) > 12,
               timeout=10, progress=lambda: len(hz.lines), message=lambda: hz.output)
    assert "no new messages" in hz.lines[stopped:], hz.output


def test_service_list_call_and_node_info(heartbeat) -> None:
    wanted = "/beat/get_parameters [rcl_interfaces/srv/GetParameters]"
    # a one-shot listing shows what discovery found so far (ros2cli without its daemon likewise)
    wait_until(lambda: wanted in succeeds("service", "list", "-t").splitlines(), timeout=60,
               message=f"{wanted} in ros2 service list -t")
    assert not any(line.startswith("/_") for line in succeeds("service", "list").splitlines())
    output = succeeds("service", "call", "/beat/get_parameters", "rcl_interfaces/srv/GetParameters",
                      "{names: [rate]}")
    assert "requester: making request: rcl_interfaces.srv.GetParameters_Request(names=['rate'])" in output
    assert re.search(r"response:\nrcl_interfaces\.srv\.GetParameters_Response\(values=\[.*double_value=20\.0",
                     output), output

    info = [line for line in succeeds("node", "info", "/beat").splitlines() if line.startswith(("/", "  "))]
    sections = ["  Subscribers:", "  Publishers:", "  Service Servers:", "  Service Clients:",
                "  Action Servers:", "  Action Clients:"]
    assert info[0] == "/beat" and [line for line in info if not line.startswith("    ")][1:] == sections
    publishers = info[info.index("  Publishers:") + 1: info.index("  Service Servers:")]
    assert "    /beat/heartbeat: std_msgs/msg/String" in publishers
    assert "    /beat/set_parameters: rcl_interfaces/srv/SetParameters" in info
    assert ros2("node", "info", "/nobody")[0] == 1


def test_service_call_ends_quietly_on_sigterm(start) -> None:
    """A supervisor's SIGTERM while the call waits for its service: status 0 as on SIGINT, no traceback."""
    caller = start("ros2", "service", "call", "/verbs/nobody", "maglev_bag_interfaces/srv/Pause")
    caller.wait_for_line(r"^waiting for service to become available\.\.\.$")
    assert caller.stop(signal.SIGTERM) == 0, caller.output
    assert "Traceback" not in caller.output, caller.output


def test_node_list_prints_a_shared_name_once_per_node_and_warns(start) -> None:
    """Two processes run a node called /twin: both are listed, and the operator is warned."""
    for _ in range(2):
        twin = start("ros2", "run", "maglev_common", "heartbeat", "--ros-args", "-r", "__node:=twin")
        twin.wait_for_line("publishing")
    seen: list[str] = []

    def both_listed() -> bool:  # a fresh participant may not have discovered both yet: ask again
        code, output = ros2("node", "list")
        seen[:] = output.splitlines()
        return code == 0 and seen.count("/twin") == 2

    wait_until(both_listed, timeout=60, interval=0.5, message=lambda: f"/twin twice in `ros2 node list`: {seen}")
    assert ("WARNING: Be aware that there are nodes in the graph that share an exact name, which can have "
            "unintended side effects.") in seen


def test_interface_show_prints_the_definition_with_nested_types() -> None:
    text = (REPO / "src" / "maglev_msgs" / "msg" / "ControlVoltage.msg").read_text()
    lines = succeeds("interface", "show", "maglev_msgs/msg/ControlVoltage").splitlines()
    assert [line for line in lines if not line.startswith("\t")] == text.splitlines()  # comments kept
    assert "\tbuiltin_interfaces/Time stamp" in lines and "\t\tint32 sec" in lines
    listing = succeeds("interface", "list").splitlines()
    assert listing[0] == "Messages:" and "    maglev_msgs/msg/SensorFrame" in listing
    assert "    maglev_bag_interfaces/srv/Resume" in listing[listing.index("Services:"):]


def test_record_all_with_exclude_regex_leaves_the_excluded_out(start, tmp_path: Path) -> None:
    bag = tmp_path / "bag"
    recorder = start("ros2", "bag", "record", "-a", "--exclude-regex", "^/skip", "-o", str(bag))
    recorder.wait_for_line("Recording to")
    # /skip_me stays on the graph, unmatched, while /keep publishes once the recorder subscribed to it.
    skip = start("ros2", "run", "maglev_bag", "publish_burst", "--ros-args", "-p", "topic:=/skip_me",
                 "-p", "subscribers:=1")
    skip.wait_for_line("waiting for 1 subscriber")
    code, output = run_to_end("ros2", "run", "maglev_bag", "publish_burst", "--ros-args",
                              "-p", "topic:=/keep", "-p", "count:=50")
    assert code == 0, output
    recorder.wait_for_line("Subscribed to topic '/keep'", timeout=5)
    assert recorder.stop() == 0, recorder.output
    counts = info_counts(succeeds("bag", "info", str(bag)))
    assert counts["/keep"] == 50 and "/skip_me" not in counts
    assert "/skip_me" not in recorder.output


def test_play_start_paused_waits_for_the_resume_service(start, tmp_path: Path) -> None:
    bag = make_bag(tmp_path / "bag", [0.01 * i for i in range(10)])
    player = start("ros2", "bag", "play", str(bag), "--start-paused")
    player.wait_for_line(r"Playback paused at start; resume it with `ros2 service call /rosbag2_player/resume "
                         r"maglev_bag_interfaces/srv/Resume`")
    paused = succeeds("service", "call", "/rosbag2_player/is_paused", "maglev_bag_interfaces/srv/IsPaused")
    assert "IsPaused_Response(paused=True)" in paused
    assert "Published first message" not in player.output  # nothing went out while paused
    succeeds("service", "call", "/rosbag2_player/resume", "maglev_bag_interfaces/srv/Resume")
    player.wait_for_line("Playback resumed")
    assert player.wait(timeout=60) == 0, player.output
    assert "Playback finished: 10 messages published" in player.output


def test_playback_duration_ends_playback_that_far_into_the_bag(tmp_path: Path) -> None:
    bag = make_bag(tmp_path / "bag", [0.1 * i for i in range(20)])  # 0.0 .. 1.9 s
    code, output = ros2("bag", "play", str(bag), "--start-offset", "0.5", "--playback-duration", "0.45",
                        "--rate", "5")
    assert code == 0 and "Playback finished: 5 messages published" in output, output  # 0.5 .. 0.9 s


def test_latched_message_before_the_start_offset_still_reaches_a_late_subscriber(start, tmp_path: Path) -> None:
    bag = make_bag(tmp_path / "bag", [0.0, 2.0, scaled(60.0)], latched_layout=True)  # /layout at 0 s
    player = start("ros2", "bag", "play", str(bag), "--start-offset", "1.0")
    player.wait_for_line("Published first message on '/layout'")
    code, output = ros2("topic", "echo", "/layout", "--once", "--timeout", f"{scaled(20.0):.0f}")
    assert code == 0 and "data: layout v1" in output, output
