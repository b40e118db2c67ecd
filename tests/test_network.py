"""System tests of the node network: simulator and PID nodes in separate processes over DDS."""

from __future__ import annotations

import re
import signal
import textwrap
from importlib import resources
from pathlib import Path

import numpy as np
import pytest
from ament_index_python.packages import get_package_prefix
from diagnostic_msgs.msg import DiagnosticArray
from network import HS77, LS20, containers, heard_on_diagnostics, matched, simulator_command
from pace import scaled
from rcl_interfaces.msg import Parameter, ParameterType, ParameterValue
from rcl_interfaces.srv import SetParameters
from rosgraph_msgs.msg import Clock
from rosnode import RosTestNode
from rosproc import RosProcess, pid_alive, run_to_end, wait_until

from maglev_common import topics
from maglev_common.qos import CONTROL_LOOP, EVENT_LOG, MONITORING
from maglev_control.gains import make_controllers
from maglev_msgs.msg import ControlVoltage, ControlVoltageBatch, SensorFrame, SimulationEvent
from maglev_sim.runner import run
from maglev_sim.scenario import load_scenario
from maglev_sim.simulation import Simulation

pytestmark = pytest.mark.system

CALIBRATION = 60  # real-time steps the simulator runs in lockstep to measure its capacity
COMPARED = ("gap", "current", "accel", "voltage", "body_accel_z", "body_accel_y")


def executable(package: str, name: str) -> str:
    """The node executable itself (not the ros2 front), so its PID is the node's."""
    return str(Path(get_package_prefix(package)) / "lib" / package / name)


def reference(scenario: str, duration: float):
    return run(load_scenario(scenario).with_duration(duration), mode="stepwise")


def relative_difference(a: np.ndarray, b: np.ndarray) -> float:
    return float(np.max(np.abs(a - b)) / max(np.max(np.abs(b)), 1e-300))


@pytest.mark.quick
@pytest.mark.parametrize("scenario, duration, container_count", [(LS20, 1.0, 1), (HS77, 0.5, 2)])
def test_lockstep_over_dds_equals_in_process_run(start, tmp_path: Path, scenario: str, duration: float,
                                                 container_count: int) -> None:
    containers(start, container_count)
    record = tmp_path / "distributed.npz"
    simulator = start(*simulator_command(scenario, duration, f"record_path:={record}"))
    assert simulator.wait(timeout=180) == 0, simulator.output
    distributed = np.load(record)
    expected = reference(scenario, duration)
    steps = int(round(duration / 1e-3))
    assert len(distributed["time"]) == steps
    for key in COMPARED:
        assert relative_difference(distributed[key], expected.series[key][:steps]) <= 1e-9, key


SENSORS_BLOCK = """
sensors:
  seed: 5
  gap: {}
  gap_rate: {}
  accel: {}
  current: {}
  body_accel: {}
"""


@pytest.mark.quick
def test_lockstep_over_dds_with_sensors_equals_in_process_run(start, tmp_path: Path) -> None:
    """The simulator publishes what the sensors read; the controllers answer the readings; same numbers."""
    scenario = tmp_path / "ls20_with_sensors.yaml"
    packaged = resources.files("maglev_sim") / "scenarios" / f"{LS20}.yaml"
    scenario.write_text(packaged.read_text(encoding="utf-8") + SENSORS_BLOCK)
    duration = 1.0
    containers(start, 1)
    record = tmp_path / "distributed.npz"
    simulator = start(*simulator_command(str(scenario), duration, f"record_path:={record}"))
    assert simulator.wait(timeout=180) == 0, simulator.output
    distributed = np.load(record)
    expected = reference(str(scenario), duration)
    steps = int(round(duration / 1e-3))
    assert len(distributed["time"]) == steps
    for key in COMPARED:
        assert relative_difference(distributed[key], expected.series[key][:steps]) <= 1e-9, key
    # and what was published is the readings, not the truth
    for key in ("gap", "current", "body_accel_z"):
        assert np.abs(distributed[key] - expected.truth[key][:steps]).max() > 0.0, key


def parameter_client(ros: RosTestNode, node_name: str):
    """A connected client of the node's set_parameters service."""
    client = ros.node.create_client(SetParameters, f"{node_name}/set_parameters")
    assert client.wait_for_service(timeout_sec=scaled(20.0))
    return client


def set_gain(client, name: str, value: float):
    """Set one double parameter through a set_parameters client; the service's result."""
    future = client.call_async(SetParameters.Request(parameters=[Parameter(
        name=name, value=ParameterValue(type=ParameterType.PARAMETER_DOUBLE, double_value=value))]))
    wait_until(future.done, timeout=20.0, message="set_parameters answer")
    return future.result().results[0]


@pytest.mark.parametrize("hosted", [False, True], ids=["own_process", "in_a_container"])
def test_kp_changed_at_run_time_acts_from_the_next_step(start, ros: RosTestNode, tmp_path: Path,
                                                        hosted: bool) -> None:
    """A point's own node, or one of a container's (whose nodes are served on a thread of their own)."""
    duration, changed_kp = 5.0, 30_000.0  # the change is requested after 1 s; the rest leaves time for it
    layout = Simulation(load_scenario(LS20).model, load_scenario(LS20).with_duration(0.01)).layout
    target = layout[5]
    others = ",".join(p.name for p in layout if p.id != target.id)
    clock = ros.listen(Clock, topics.CLOCK, MONITORING)
    record = tmp_path / "run.npz"
    simulator = start(*simulator_command(LS20, duration, f"record_path:={record}"))
    matched(ros, topics.CLOCK)  # before the controllers: the run (2 s of wall time) must not pass unseen
    heard_on_diagnostics(ros, "maglev: simulator")  # and the simulator's writers have matched the test's readers
    if hosted:
        start("ros2", "run", "maglev_control", "pid_container")
    else:
        start("ros2", "run", "maglev_control", "pid_container", "--ros-args", "-p", f"control_points:=[{others}]")
        start("ros2", "run", "maglev_control", "pid_controller", "--ros-args", "-r", f"__node:={target.name}",
              "-r", f"__ns:={topics.CONTROL_NAMESPACE}")
    client = parameter_client(ros, f"{topics.CONTROL_NAMESPACE}/{target.name}")
    clock.wait_for(lambda m: m.clock.sec >= 1, timeout=60)
    refused = set_gain(client, "kp", -5.0)
    assert not refused.successful and "kp must be >= 0" in refused.reason
    assert set_gain(client, "kp", changed_kp).successful
    assert simulator.wait(timeout=120) == 0, simulator.output

    recorded = np.load(record)
    expected = reference(LS20, duration).series
    steps = len(recorded["time"])
    differs = np.flatnonzero(recorded["voltage"][:, target.id] != expected["voltage"][:steps, target.id])
    assert differs.size, "the gain change never showed in the voltages"
    first = int(differs[0])
    assert first >= 1000  # not before the request (sent after 1 s of simulated time)
    assert np.array_equal(recorded["gap"][: first + 1], expected["gap"][: first + 1])  # same frames up to it
    others_mask = np.arange(len(layout)) != target.id
    assert np.array_equal(recorded["voltage"][first, others_mask], expected["voltage"][first, others_mask])
    # The changed node's answer at that step is the cascade law with the new kp, same integral.
    controller = make_controllers(layout, load_scenario(LS20).gains)[target.id]

    def inputs(step: int) -> tuple[float, ...]:
        return tuple(float(recorded[k][step, target.id]) for k in ("gap", "gap_rate", "accel", "current"))

    for step in range(first):
        controller.update(*inputs(step))
    controller.set_params(controller.params.with_gains(kp=changed_kp))
    assert controller.update(*inputs(first)) == recorded["voltage"][first, target.id]


def test_killed_pid_process_is_reported_by_name_and_a_restarted_one_rejoins(start, ros_over_udp: RosTestNode) -> None:
    """The simulator names the dead points, drives them on the standby, and hands them back on rejoin.

    Over UDP (``ros_over_udp``): the fail-safe is under test here, not Fast DDS's shared memory.
    """
    ros = ros_over_udp
    timeout = scaled(0.5)
    survivors = RosProcess([executable("maglev_control", "pid_container"), "--ros-args",
                            "-r", "__node:=pid_container_0", "-p", "partition:=0/2"])
    victim = RosProcess([executable("maglev_control", "pid_container"), "--ros-args",
                         "-r", "__node:=pid_container_1", "-p", "partition:=1/2"])
    events = ros.listen(SimulationEvent, topics.EVENTS, EVENT_LOG)
    diagnostics = ros.listen(DiagnosticArray, topics.DIAGNOSTICS, MONITORING)
    clock = ros.listen(Clock, topics.CLOCK, MONITORING)
    replacement = None
    try:
        # Long enough that the replacement (start-up plus discovery: seconds) joins a running run.
        simulator = start(*simulator_command(LS20, 120.0, f"controller_timeout:={timeout}"))
        matched(ros, topics.EVENTS)
        clock.wait_for(lambda m: m.clock.sec >= 1, timeout=60)
        victim.popen.send_signal(signal.SIGKILL)
        victim.wait(timeout=10)
        faults = {}
        for point in range(10, 20):
            faults[point] = events.wait_for(
                lambda e, p=point: e.kind == SimulationEvent.CONTROLLER_TIMEOUT and e.control_point_id == p, timeout=20)
        assert all(f"cp{p:02d}_" in faults[p].text for p in faults)
        waited = [float(f.text.split("did not answer for ")[1].split(" s")[0]) for f in faults.values()]
        assert max(waited) < timeout + scaled(0.5)
        error = diagnostics.wait_for(
            lambda d: any(s.level == s.ERROR and "cp10_mod3R_front" in s.message for s in d.status), timeout=20)
        assert error
        assert survivors.popen.poll() is None and simulator.popen.poll() is None

        replacement = RosProcess([executable("maglev_control", "pid_container"), "--ros-args",
                                  "-r", "__node:=pid_container_1", "-p", "partition:=1/2"])
        for point in range(10, 20):
            events.wait_for(lambda e, p=point: e.kind == SimulationEvent.CONTROLLER_REJOINED
                            and e.control_point_id == p, timeout=30)
        assert survivors.popen.poll() is None and simulator.popen.poll() is None
        assert simulator.stop(signal.SIGINT) == 0
    finally:
        for process in (survivors, victim, replacement):
            if process is not None:
                process.stop()


def test_bad_voltages_are_rejected_and_counted_never_integrated(start, ros: RosTestNode, tmp_path: Path) -> None:
    """A rogue publisher answers every frame with NaN and an unknown control point."""
    rogue = RosTestNode("rogue_controller")  # its own executor, so the listener below is never starved
    injector = rogue.node.create_publisher(ControlVoltageBatch, topics.VOLTAGE_BATCH, CONTROL_LOOP)

    def inject(frame: SensorFrame) -> None:
        injector.publish(ControlVoltageBatch(header=frame.header, step=frame.step, control_point_ids=[0, 999],
                                             voltage=[float("nan"), 1.0], current_reference=[0.0, 0.0]))

    rogue.node.create_subscription(SensorFrame, topics.SENSORS, inject, CONTROL_LOOP)
    diagnostics = ros.listen(DiagnosticArray, topics.DIAGNOSTICS, MONITORING)
    try:
        record = tmp_path / "run.npz"
        simulator = start(*simulator_command(LS20, 2.0, f"record_path:={record}"))
        matched(ros, topics.DIAGNOSTICS)
        wait_until(lambda: rogue.node.count_publishers(topics.SENSORS) > 0, timeout=30.0, message="frames")
        containers(start, 1)
        assert simulator.wait(timeout=120) == 0
    finally:
        rogue.close()
    expected = reference(LS20, 2.0).series
    recorded = np.load(record)
    for key in COMPARED:
        assert relative_difference(recorded[key], expected[key][: len(recorded["time"])]) <= 1e-9, key

    def counters(message: DiagnosticArray) -> dict[str, str]:
        return {v.key: v.value for v in message.status[0].values}

    diagnostics.wait_for(lambda d: int(counters(d)["rejected_nan"]) > 0 and int(counters(d)["rejected_unknown"]) > 0
                         and d.status[0].level == d.status[0].WARN, timeout=20)


def test_contact_is_reported_and_ends_the_run_cleanly(start, ros: RosTestNode, tmp_path: Path) -> None:
    weak = tmp_path / "weak_gains.yaml"
    weak.write_text(textwrap.dedent("""\
        /**:
          ros__parameters:
            kp: 500.0
        """))
    events = ros.listen(SimulationEvent, topics.EVENTS, EVENT_LOG)
    simulator = start(*simulator_command(LS20, 10.0))
    matched(ros, topics.EVENTS)
    containers(start, 1, "--params-file", str(weak))
    assert simulator.wait(timeout=120) == 0
    ended = events.wait_for(lambda e: e.kind == SimulationEvent.CONTACT, timeout=10)
    assert "contact" in ended.text or "levitation_lost" in ended.text
    assert "ended by" in simulator.output


def test_ctrl_c_on_launch_stops_every_node(start) -> None:
    launch = start("ros2", "launch", "maglev_bringup", "network.launch.yaml", f"scenario:={LS20}", "duration:=60.0")
    launch.wait_for_line(r"\[maglev\.simulator\]: .*lockstep")
    pids = [int(m) for m in _started_pids(launch)]
    assert len(pids) == 3
    assert launch.stop(signal.SIGINT) == 0
    assert not [pid for pid in pids if pid_alive(pid)]
    assert launch.output.count("process has finished cleanly") == 3


def _started_pids(launch: RosProcess) -> list[str]:
    return re.findall(r"process started with pid \[(\d+)\]", launch.output)


def test_a_parameter_of_the_wrong_type_is_a_clear_start_up_error() -> None:
    code, output = run_to_end("ros2", "run", "maglev_sim", "simulator", "--ros-args", "-p", "duration:=5")
    assert code == 2 and "duration" in output and "decimal point" in output and "Traceback" not in output, output


def late_since(report: DiagnosticArray) -> int:
    """The first step of the window a simulator report counts late voltages over (-1: none)."""
    return next((int(kv.value) for status in report.status for kv in status.values
                 if kv.key == "late_since_step"), -1)


def smooth_ls20(tmp_path: Path, duration: float) -> tuple[Path, list, object]:
    """A smooth-track ls20 at rest: its scenario file, layout, and the last control point's own controller."""
    smooth = tmp_path / "ls20_smooth.yaml"
    smooth.write_text(f"vehicle: ls20\nmagnet_type: ems\nspeed_kmh: 0.0\nduration: {duration}\n")
    scenario = load_scenario(str(smooth))
    layout = Simulation(scenario.model, scenario.with_duration(0.01)).layout
    return smooth, layout, make_controllers(layout, scenario.gains)[layout[-1].id]


def test_real_time_mode_measures_its_capacity_and_warns_when_voltages_are_late(start, ros: RosTestNode,
                                                                                tmp_path: Path) -> None:
    """One control point answers each frame only when the next one comes: 1 voltage in 20 is late, always.

    Its answer then always misses its period (the simulator holds the one before: a step of delay,
    which the loop tolerates), whatever the machine's speed, so the first report that is not OK, or
    that counts over steps all past the lockstep start, must warn with the rate and count at least
    that point's late voltages (5 % past the start). A machine short of the rate (the capacity line
    says so, or the report counts more than twice that share) holds many more, which can cost
    levitation: that report is then the ERROR naming it. The simulator waits for the listener, so
    even a run that ends within a second of its start reports to it.
    """
    smooth, layout, controller = smooth_ls20(tmp_path, 60.0)
    late_point = layout[-1]
    # The tardy point and the listener share one node (one participant to discover).
    voltages = ros.node.create_publisher(ControlVoltage, topics.VOLTAGE, CONTROL_LOOP)
    held: list[ControlVoltage] = []

    def respond(frame: SensorFrame) -> None:
        if held and held[-1].step == frame.step:  # a re-sent frame: the simulator has not got its answer
            if frame.step <= CALIBRATION:  # lost before the simulator's reader matched: answer again, as a
                voltages.publish(held[-1])  # PID node does (else the lockstep start waits for startup_timeout)
            return
        values = (frame.gap, frame.gap_rate, frame.acceleration, frame.current)
        answer = ControlVoltage(header=frame.header, control_point_id=late_point.id, step=frame.step,
                                voltage=controller.update(*(float(v[late_point.id]) for v in values)))
        if frame.step <= CALIBRATION:  # the simulator's lockstep start waits for every answer
            voltages.publish(answer)
        elif held:
            voltages.publish(held[-1])
        held.append(answer)

    ros.node.create_subscription(SensorFrame, topics.SENSORS, respond, CONTROL_LOOP)
    diagnostics = ros.listen(DiagnosticArray, topics.DIAGNOSTICS, MONITORING)
    # The simulator holds frame 0 until the listener is matched: a slow machine can lose levitation
    # within a second of the start, and its ERROR report must reach the listener all the same.
    simulator = start(*simulator_command(str(smooth), 60.0, "mode:=realtime", f"calibration_steps:={CALIBRATION}",
                                         f"wait_for_subscribers:=['{topics.DIAGNOSTICS}:1']",
                                         "realtime_policy:=warn"))
    others = ",".join(p.name for p in layout if p.id != late_point.id)
    start("ros2", "run", "maglev_control", "pid_container", "--ros-args", "-p", f"control_points:=[{others}]")
    line = simulator.wait_for_line(r"real-time capacity: .*")
    capacity = re.search(rf"takes [\d.]+ ms of the 1 ms period at 1000 Hz \([\d.]+x real time over "
                         rf"{CALIBRATION - 20} steps\): this machine (can|may not|cannot) keep the rate",
                         line.string)
    assert capacity, line.string
    try:
        report = diagnostics.wait_for(lambda d: d.status[0].level != d.status[0].OK
                                      or late_since(d) >= CALIBRATION, timeout=30)
    except AssertionError as error:
        state = "running" if simulator.popen.poll() is None else f"ended ({simulator.popen.returncode})"
        raise AssertionError(f"{error}; this listener matched {ros.matched_publishers(topics.DIAGNOSTICS)} "
                             f"/diagnostics publishers; the simulator ({state}) printed:\n"
                             f"{simulator.output}") from None
    status = report.status[0]
    values = {kv.key: kv.value for kv in status.values}
    since, step = int(values["late_since_step"]), int(values["step"])
    tardy_steps = step - max(since, CALIBRATION) - 2  # the tardy point's late voltages in the window
    assert float(values["late_last_second"]) >= tardy_steps / (len(layout) * (step - since)), values
    assert values["control_rate_hz"] == "1000"
    if status.level == status.ERROR:
        # A machine short of the rate (said at the start, or seen in many more late voltages than the
        # tardy point's) holds many voltages a step too long: the vehicle may fall.
        assert re.match(r"(levitation_lost|contact) at t = ", status.message), status.message
        short_of_rate = capacity.group(1) != "can" or float(values["late_last_second"]) > 2 / len(layout)
        assert short_of_rate, f"{status.message} with {values['late_last_second']} late on a machine that can keep it"
    else:
        assert status.level == status.WARN, status.message
        assert ("of voltages late over the last second at 1000 Hz" in status.message
                or status.message.startswith("real time lost at t = ")), status.message  # the policy's warning
    assert simulator.stop(signal.SIGINT) == 0


@pytest.mark.parametrize("policy", ["lockstep", "stop"])
def test_real_time_falls_back_to_lockstep_or_stops_cleanly_once_voltages_are_late(start, ros: RosTestNode,
                                                                                   tmp_path: Path, policy: str) -> None:
    """One control point never answers in real time: past the late limit the policy acts, said on the event topic.

    The silent point makes 1 voltage in 20 late from the first real-time step on, whatever the machine;
    a limit of 4 % over 0.1 s is passed 0.1 s into real time, well before the point's 2 s timeout.
    """
    smooth, layout, controller = smooth_ls20(tmp_path, 3.0)
    silent = layout[-1]
    voltages = ros.node.create_publisher(ControlVoltage, topics.VOLTAGE, CONTROL_LOOP)

    def respond(frame: SensorFrame) -> None:  # the silent point answers the lockstep start only
        if frame.step < CALIBRATION:
            values = (frame.gap, frame.gap_rate, frame.acceleration, frame.current)
            voltages.publish(ControlVoltage(header=frame.header, control_point_id=silent.id, step=frame.step,
                                            voltage=controller.update(*(float(v[silent.id]) for v in values))))

    ros.node.create_subscription(SensorFrame, topics.SENSORS, respond, CONTROL_LOOP)
    events = ros.listen(SimulationEvent, topics.EVENTS, EVENT_LOG)
    simulator = start(*simulator_command(str(smooth), 3.0, "mode:=realtime", f"calibration_steps:={CALIBRATION}",
                                         f"realtime_policy:={policy}", "realtime_late_limit:=0.04",
                                         "realtime_window:=0.1", f"wait_for_subscribers:=['{topics.EVENTS}:1']"))
    matched(ros, topics.SENSORS)
    others = ",".join(p.name for p in layout if p.id != silent.id)
    start("ros2", "run", "maglev_control", "pid_container", "--ros-args", "-p", f"control_points:=[{others}]")
    behind = events.wait_for(lambda e: e.kind == SimulationEvent.REALTIME_BEHIND, timeout=60)
    assert behind.step >= CALIBRATION and "of the voltages late over the last 0.1 s (limit 4%" in behind.text
    assert f"(realtime_policy {policy})" in behind.text, behind.text
    finished = events.wait_for(lambda e: e.kind == SimulationEvent.RUN_FINISHED, timeout=120)
    contact = [e for e in events.snapshot() if e.kind == SimulationEvent.CONTACT]
    assert not contact, contact
    if policy == "stop":
        assert simulator.wait(timeout=60) == 1 and finished.text.startswith("stopped: real time lost")
    else:  # lockstep from then on: the silent point times out to its standby, the run reaches its end
        assert simulator.wait(timeout=120) == 0 and finished.text.startswith("duration reached: 3000 steps")
        assert any(e.kind == SimulationEvent.CONTROLLER_TIMEOUT and e.control_point_id == silent.id
                   for e in events.snapshot())
