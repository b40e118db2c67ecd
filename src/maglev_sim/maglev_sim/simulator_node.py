"""The ``simulator`` node: the vehicle physics on the ROS network.

Per control period it publishes one ``SensorFrame`` (every control point);
the body accelerations and magnet forces for the monitor go out in batches
of ``vibration_batch`` steps, and ``/clock`` at ``clock_rate`` Hz of sim time
(no maglev node needs ``/clock``: a frame's header carries its sim time). It
publishes the vehicle layout once (latched) and ``/diagnostics`` at 1 Hz.
Voltages come back as ``ControlVoltage`` (standalone PID nodes) or
``ControlVoltageBatch`` (PID containers). The loop's own messages (frames
out, voltages in) travel as CDR bytes built and read with NumPy
(:mod:`maglev_common.cdr`): the typed rclpy path costs more than a step.

Modes:

- ``lockstep``: step k+1 starts only when every control point has answered
  frame k, so a run is deterministic and equals the in-process runner. While
  it waits the frame is re-sent (late joiners, discovery at start-up).
- ``realtime``: paced by the wall clock; a voltage that has not arrived when
  its period starts is replaced by the last one received (zero-order hold)
  and counted late.

Fail-safe: a control point that does not answer within ``controller_timeout``
seconds (wall clock) is reported (``/diagnostics`` ERROR naming it, a
``CONTROLLER_TIMEOUT`` event) and its coil is driven by the simulator's
hot-standby controller: the same cascade law with the scenario's gains,
updated every step from the same sensor values, as a redundant control unit
would. When the node answers again it takes over (``CONTROLLER_REJOINED``).
Contact (gap <= 0) or lost levitation is reported and ends the run cleanly.
Messages with NaN values or from unknown control points are rejected and
counted, never integrated.

Flexible guideway: with ``guideway_node:=true`` (lockstep, a ``staggered``
guideway) the simulator does not step the guideway itself. With each frame
it sends the rail loads and positions of the period (``GuidewayLoad``) to
the ``guideway`` node and waits for its deflections as it waits for the
voltages; the answer is applied as in the in-process run. A guideway node
silent for ``controller_timeout`` ends the run (``GUIDEWAY_TIMEOUT``): a
rail has no hot standby.
"""

from __future__ import annotations

import math
import time
from collections.abc import Sequence
from pathlib import Path

import numpy as np
from builtin_interfaces.msg import Time
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
from geometry_msgs.msg import Point
from rcl_interfaces.msg import ParameterDescriptor
from rclpy.duration import Duration
from rclpy.node import Node
from rosgraph_msgs.msg import Clock
from std_msgs.msg import Header

from maglev_common import topics
from maglev_common.cdr import codec, stamp_fields
from maglev_common.counting import CountedPublisher, counts_text, publish_counts
from maglev_common.qos import CONTROL_LOOP, EVENT_LOG, LATCHED, MONITORING, VIBRATION
from maglev_common.runtime import StartupError, request_stop, run_nodes
from maglev_common.timers import create_timer
from maglev_common.validation import ConfigError
from maglev_control.gains import make_bank
from maglev_msgs.msg import (
    BodyAccelerations,
    ControlPoint,
    ControlVoltage,
    ControlVoltageBatch,
    GuidewayDeflection,
    GuidewayLoad,
    MagnetForces,
    SensorFrame,
    SimulationEvent,
    VehicleLayout,
)
from maglev_sim.batching import Batch, SampleBatcher
from maglev_sim.realtime_guard import POLICIES, RealtimeGuard
from maglev_sim.replies import ReplyBook
from maglev_sim.replies import warm_up as warm_up_replies
from maglev_sim.scenario import Scenario, load_scenario
from maglev_sim.simulation import SensorFrame as PhysicsFrame
from maglev_sim.simulation import Simulation
from maglev_sim.vehicle import body_kind

MODES = ("lockstep", "realtime")
KINDS = {"levitation": ControlPoint.KIND_LEVITATION, "guidance": ControlPoint.KIND_GUIDANCE}
SIDES = {"left": ControlPoint.SIDE_LEFT, "right": ControlPoint.SIDE_RIGHT}
CALIBRATION_SKIP = 20  # real time: first lockstep steps left out of the capacity estimate (warm-up)
CAPACITY_MARGIN = 1.3  # lockstep speed (x real time) that leaves the jitter room to keep the rate
DIAGNOSTICS_PERIOD = 1.0  # s (wall) between /diagnostics reports
LATE_WARNING = 0.01  # share of late voltages over a second that /diagnostics reports as WARN
FINAL_DELIVERY_TIMEOUT = 2.0  # s to let subscribers acknowledge the final events and diagnostics
WATCHDOG_PERIOD = 0.02  # s, how often lockstep waits are checked
_FRAME_SERIES = ("gap", "gap_rate", "accel", "current", "force", "force_lateral", "body_accel_z", "body_accel_y")


def stamp(seconds: float) -> Time:
    """Simulation time as a ROS time stamp."""
    nanoseconds = int(round(seconds * 1e9))
    return Time(sec=nanoseconds // 1_000_000_000, nanosec=nanoseconds % 1_000_000_000)


def layout_message(scenario: Scenario, sim: Simulation) -> VehicleLayout:
    """The latched layout: what every controller and the monitor must know."""
    points = [
        ControlPoint(
            id=c.id, name=c.name, kind=KINDS[c.kind], body=c.body, side=SIDES.get(c.side, 0),
            position=Point(x=c.x, y=c.y, z=c.z), nominal_gap=c.nominal_gap, nominal_current=c.nominal_current,
            resistance=c.resistance, voltage_limit=c.voltage_limit, current_min=c.current_min,
            current_max=c.current_max,
        )
        for c in sim.layout
    ]
    return VehicleLayout(
        header=Header(stamp=stamp(0.0), frame_id=scenario.model.name),
        vehicle=scenario.model.name, magnet_type=scenario.settings.magnet_type,
        control_period=sim.control_period, speed=scenario.settings.speed, control_points=points,
    )


class SimulatorNode(Node):
    """Owns the physics; translates between it and the topics."""

    def __init__(self) -> None:
        super().__init__("simulator", namespace="/maglev")
        self._declare_parameters()
        self.scenario = self._load_scenario()
        self.mode = self._choice("mode", MODES)
        self.sim = Simulation(self.scenario.model, self.scenario)
        self.guideway_node = self._guideway_node()
        self.n_steps = int(round(self.scenario.settings.duration / self.sim.control_period))
        # Real time starts in lockstep: step 0 waits for every controller, the next ones measure the machine.
        self.calibration_steps = self._positive_int("calibration_steps") if self.mode == "realtime" else 1
        self.realtime_policy = self._choice("realtime_policy", POLICIES)
        self.realtime_guard = self._realtime_guard()
        self.realtime_timer = None
        self.realtime_lost = ""  # what the guard said, once it fired
        self.standby = make_bank(self.sim.layout, self.scenario.gains)
        self.book = ReplyBook(self.sim.n_cp, self.sim.nominal_voltage)
        warm_up_replies()  # the first answer must not wait for the compiler
        self.faulted = np.zeros(self.sim.n_cp, dtype=bool)
        self.standby_voltage = self.sim.nominal_voltage.astype(np.float64).copy()
        self.fault_step = np.zeros(self.sim.n_cp, dtype=np.int64)  # step at which each point was faulted
        self.names = [c.name for c in self.sim.layout]
        self.body_names = [b.name for b in self.scenario.model.bodies]
        self.body_kinds = [body_kind(name) for name in self.body_names]
        self.history: list[tuple[PhysicsFrame, np.ndarray]] = []
        self.recording = bool(self.get_parameter("record_path").value)
        self.finished = False
        self.started_wall = time.monotonic()
        self.step_started_wall = self.started_wall
        self.running_since: float | None = None  # wall time when step 0 completed
        self.frame: PhysicsFrame | None = None
        self.prepared = False  # real time: the next frame is sampled and waits for its tick
        self.calibration_started = self.started_wall
        self.late_window = (0, 0)  # (step, late count) at the previous diagnostics
        self.diagnostics_wall = self.started_wall
        self._create_io()
        self.layout_publisher.publish(layout_message(self.scenario, self.sim))
        self.get_logger().info(
            f"{self.scenario.name}: {self.scenario.model.name}, {self.sim.n_cp} control points, "
            f"{self.scenario.settings.speed * 3.6:g} km/h, {self.n_steps} steps of "
            f"{self.sim.control_period * 1e3:g} ms, {self.mode}"
            + (", linearised twin" if self.scenario.settings.linearised else "")
            + (", sensors as measured" if self.sim.sensors is not None else "")
            + (f", guideway {self.scenario.settings.guideway.name} stepped by the guideway node"
               if self.guideway_node else ""))
        self.progress_steps = max(1, round(float(self.get_parameter("progress_period").value)
                                           / self.sim.control_period))
        self.awaited_readers = self._awaited_readers()
        if not self.awaited_readers:
            self._publish_frame()
        # Step 0 is always lockstep: a run starts once every controller has answered.
        create_timer(self, WATCHDOG_PERIOD, self._lockstep_watchdog)
        create_timer(self, DIAGNOSTICS_PERIOD, self._diagnostics_due)

    # ------------------------------------------------------------ set-up
    def _declare_parameters(self) -> None:
        declare = self.declare_parameter
        declare("scenario", "hs77_smooth", ParameterDescriptor(description="packaged scenario name or YAML path"))
        declare("duration", 0.0, ParameterDescriptor(description="s of simulated time; 0 = the scenario's"))
        declare("mode", "lockstep", ParameterDescriptor(description="lockstep | realtime"))
        declare("controller_timeout", 2.0, ParameterDescriptor(
            description="s (wall) without an answer before a control point is declared faulted"))
        declare("startup_timeout", 60.0, ParameterDescriptor(
            description="s (wall) to wait for the first answers of all control points"))
        declare("resend_period", 0.25, ParameterDescriptor(
            description="s (wall) between re-sends of a frame still waiting for answers (lockstep)"))
        declare("vibration_batch", 10, ParameterDescriptor(
            description="control steps per body-acceleration and magnet-force message (>= 1)"))
        declare("clock_rate", 100.0, ParameterDescriptor(
            description="Hz of sim time at which /clock is published (> 0, at most the control rate)"))
        declare("calibration_steps", 200, ParameterDescriptor(
            description="realtime: lockstep steps at the start that measure whether the machine keeps the rate"))
        declare("realtime_policy", "lockstep", ParameterDescriptor(
            description="realtime: what to do once the late voltages pass realtime_late_limit: warn | lockstep "
                        "(every later step waits for its answers) | stop (end the run cleanly)"))
        declare("realtime_late_limit", 0.1, ParameterDescriptor(
            description="realtime: share of late voltages over realtime_window at which the policy acts (0-1)"))
        declare("realtime_window", 0.2, ParameterDescriptor(
            description="realtime: s of simulated time over which the late voltages are counted"))
        declare("progress_period", 2.0, ParameterDescriptor(description="s of simulated time between progress logs"))
        declare("wait_for_subscribers", [""], ParameterDescriptor(
            description="'topic:count' entries: hold frame 0 until each topic has that many matched readers "
                        "(a monitor, a recorder), so they see the whole run"))
        declare("record_path", "", ParameterDescriptor(
            description="if set, write the run's time series (npz, same keys as the in-process runner) here"))
        declare("guideway_node", False, ParameterDescriptor(
            description="step the scenario's (staggered) flexible guideway in the guideway node instead of "
                        "in-process (lockstep only)"))

    def _guideway_node(self) -> bool:
        """Whether the guideway node steps the guideway; refused where it cannot."""
        value = self.get_parameter("guideway_node").value
        if not isinstance(value, bool):
            raise StartupError(f"parameter 'guideway_node' must be true or false, got {value!r}")
        if not value:
            return False
        settings = self.scenario.settings
        if settings.guideway is None or settings.guideway_scheme != "staggered":
            has = settings.guideway_scheme if settings.guideway is not None else "no guideway"
            raise StartupError("parameter 'guideway_node': the scenario needs a flexible guideway ('guideway:') "
                               f"with guideway_scheme staggered, has {has}")
        if self.mode != "lockstep":
            raise StartupError("parameter 'guideway_node': only in mode lockstep (a late rail cannot be held)")
        return True

    def _load_scenario(self) -> Scenario:
        name = str(self.get_parameter("scenario").value)
        try:
            scenario = load_scenario(name)
            duration = float(self.get_parameter("duration").value)
            return scenario.with_duration(duration) if duration != 0.0 else scenario
        except (ConfigError, ValueError, OSError) as error:
            raise StartupError(f"scenario '{name}': {error}") from None

    def _realtime_guard(self) -> RealtimeGuard:
        window = float(self.get_parameter("realtime_window").value)
        limit = float(self.get_parameter("realtime_late_limit").value)
        steps = int(round(window / self.sim.control_period))
        if steps < 1:
            raise StartupError(f"parameter 'realtime_window' must hold at least one control period, got {window}")
        if not 0.0 < limit < 1.0:
            raise StartupError(f"parameter 'realtime_late_limit' must be between 0 and 1 (a share), got {limit}")
        return RealtimeGuard(steps, limit, self.sim.n_cp)

    def _choice(self, name: str, choices: Sequence[str]) -> str:
        value = str(self.get_parameter(name).value)
        if value not in choices:
            raise StartupError(f"parameter '{name}' must be one of {', '.join(choices)}, got '{value}'")
        return value

    def _create_io(self) -> None:
        def publisher(message_type: type, topic: str, qos: object) -> CountedPublisher:
            counted = CountedPublisher(self.create_publisher(message_type, topic, qos))
            self.counted.append(counted)
            return counted

        self.counted: list[CountedPublisher] = []
        self.frame_publisher = publisher(SensorFrame, topics.SENSORS, CONTROL_LOOP)
        self.body_publisher = publisher(BodyAccelerations, topics.BODY_ACCELERATIONS, VIBRATION)
        self.force_publisher = publisher(MagnetForces, topics.MAGNET_FORCES, VIBRATION)
        self.clock_publisher = publisher(Clock, topics.CLOCK, MONITORING)
        self.layout_publisher = publisher(VehicleLayout, topics.LAYOUT, LATCHED)
        self.event_publisher = publisher(SimulationEvent, topics.EVENTS, EVENT_LOG)
        self.diagnostics_publisher = publisher(DiagnosticArray, topics.DIAGNOSTICS, MONITORING)
        self.create_subscription(ControlVoltage, topics.VOLTAGE, self._on_voltage, CONTROL_LOOP, raw=True)
        self.create_subscription(ControlVoltageBatch, topics.VOLTAGE_BATCH, self._on_batch, CONTROL_LOOP, raw=True)
        self.guideway_answer: tuple[np.ndarray, np.ndarray] | None = None  # the guideway node's, this step
        self.guideway_counts = {"guideway_answers": 0, "guideway_stale": 0, "guideway_rejected": 0}
        self.guideway_fault = ""
        if self.guideway_node:
            self.load_publisher = publisher(GuidewayLoad, topics.GUIDEWAY_LOAD, CONTROL_LOOP)
            self.create_subscription(GuidewayDeflection, topics.GUIDEWAY_DEFLECTION, self._on_deflection,
                                     CONTROL_LOOP, raw=True)
        self.load_bytes = b""
        self.load_writer = None
        self.ids = np.arange(self.sim.n_cp, dtype=np.uint16)
        self.vibration = SampleBatcher(self._positive_int("vibration_batch"),
                                       (len(self.body_names), len(self.body_names), self.sim.n_cp, self.sim.n_cp,
                                        self.sim.n_cp, self.sim.n_cp))
        self.applied_voltage = self.sim.nominal_voltage.copy()  # over the period that ended at the current frame
        self.clock_steps = self._clock_steps()
        self.frame_bytes = b""
        self.frame_writer = None  # CDR templates, made from the first frame and the first full batch
        self.vibration_writers = None

    def _positive_int(self, name: str) -> int:
        value = self.get_parameter(name).value
        if isinstance(value, bool) or not isinstance(value, int) or value < 1:
            raise StartupError(f"parameter '{name}' must be an integer >= 1, got {value!r}")
        return value

    def _clock_steps(self) -> int:
        """Control steps between /clock messages, from ``clock_rate``."""
        rate = self.get_parameter("clock_rate").value
        control_rate = 1.0 / self.sim.control_period
        if isinstance(rate, bool) or not isinstance(rate, (int, float)) or not 0 < rate <= control_rate * (1 + 1e-9):
            raise StartupError(f"parameter 'clock_rate' must be > 0 and at most the control rate "
                               f"{control_rate:g} Hz, got {rate!r}")
        return max(1, round(control_rate / rate))

    # ------------------------------------------------------------ publishing
    def _publish_frame(self) -> None:
        """Sample step k and publish it at once."""
        self._sample_frame()
        self._send_frame()

    def _sample_frame(self) -> None:
        """Sample step k and encode its frame; the answers to it start from nothing."""
        frame = self.sim.sample()
        self.frame = frame
        self.book.new_step()
        self.frame_bytes = self._frame_bytes(frame)
        if self.guideway_node:
            self.guideway_answer = None
            self.load_bytes = self._load_bytes(frame)

    def _send_frame(self) -> None:
        """Publish the sampled frame (sensors; vibration and clock when due), start waiting."""
        frame = self.frame
        self.step_started_wall = time.monotonic()
        self.last_send_wall = self.step_started_wall
        if self.guideway_node:
            self.load_publisher.publish(self.load_bytes)
        self.frame_publisher.publish(self.frame_bytes)
        # While the controllers work: the hot standby's answer to the same frame, and the vibration.
        self.standby_voltage = self.standby.update(frame.gap, frame.gap_rate, frame.accel, frame.current)
        batch = self.vibration.add(frame.step, frame.time, frame.body_accel_z, frame.body_accel_y, frame.force,
                                   frame.gap, frame.current, self.applied_voltage)
        if frame.step == 0:  # frame 0 alone: a monitor or recorder sees the run start before any answer
            batch = self.vibration.flush()
        if batch is not None:
            self._publish_vibration(batch)
        if frame.step % self.clock_steps == 0:
            self.clock_publisher.publish(Clock(clock=stamp(frame.time)))

    def _frame_bytes(self, frame: PhysicsFrame) -> bytes:
        speed = self.scenario.settings.speed
        numbers = {**stamp_fields(round(frame.time * 1e9)), "step": frame.step, "position": speed * frame.time,
                   "gap": frame.gap, "gap_rate": frame.gap_rate, "acceleration": frame.accel,
                   "current": frame.current}
        if self.frame_writer is None:
            self.frame_writer = codec(SensorFrame).fixed({
                **numbers, "header.frame_id": self.scenario.model.name, "speed": speed,
                "control_point_ids": self.ids})
        return self.frame_writer.encode(numbers)

    def _load_bytes(self, frame: PhysicsFrame) -> bytes:
        """The guideway's request for the period starting at ``frame``."""
        loads, positions = self.sim.guideway_request()
        numbers = {**stamp_fields(round(frame.time * 1e9)), "step": frame.step, "load": loads, "position": positions}
        if self.load_writer is None:
            self.load_writer = codec(GuidewayLoad).fixed({
                **numbers, "header.frame_id": self.scenario.model.name, "dt": self.sim.control_period,
                "velocity": float(self.scenario.settings.speed)})
        return self.load_writer.encode(numbers)

    def _publish_vibration(self, batch: Batch) -> None:
        vertical, lateral, force, gap, current, voltage = batch.series
        numbers = {**stamp_fields(round(batch.first_time * 1e9)), "step": batch.first_step,
                   "sample_count": batch.count}
        bodies = {**numbers, "vertical": vertical.ravel(), "lateral": lateral.ravel()}
        forces = {**numbers, "force": force.ravel(), "gap": gap.ravel(), "current": current.ravel(),
                  "voltage": voltage.ravel()}
        constant = {"header.frame_id": self.scenario.model.name, "sample_period": self.sim.control_period}
        body_layout = {**constant, "body_names": self.body_names, "body_kinds": self.body_kinds}
        force_layout = {**constant, "control_point_ids": self.ids}
        if batch.count != self.vibration.size:  # frame 0 alone, or the last, partial batch of a run
            self.body_publisher.publish(codec(BodyAccelerations).encode({**body_layout, **bodies}))
            self.force_publisher.publish(codec(MagnetForces).encode({**force_layout, **forces}))
            return
        if self.vibration_writers is None:
            self.vibration_writers = (codec(BodyAccelerations).fixed({**body_layout, **bodies}),
                                      codec(MagnetForces).fixed({**force_layout, **forces}))
        self.body_publisher.publish(self.vibration_writers[0].encode(bodies))
        self.force_publisher.publish(self.vibration_writers[1].encode(forces))

    def _flush_vibration(self) -> None:
        """Send the steps of a partial batch (the run ends or is interrupted)."""
        batch = self.vibration.flush()
        if batch is not None:
            self._publish_vibration(batch)

    def _event(self, kind: int, text: str, control_point: int = -1) -> None:
        self.event_publisher.publish(SimulationEvent(
            header=Header(stamp=stamp(self.sim.time), frame_id=self.scenario.model.name),
            kind=kind, step=self.sim.step, control_point_id=control_point, text=text))

    # ------------------------------------------------------------ replies
    def _on_voltage(self, data: bytes) -> None:
        message = codec(ControlVoltage).decode(data)
        self._take(message.step, np.array([message.control_point_id]), np.array([message.voltage]))

    def _on_batch(self, data: bytes) -> None:
        message = codec(ControlVoltageBatch).decode(data)
        if len(message.control_point_ids) != len(message.voltage):
            self.book.counts["rejected_unknown"] += len(message.control_point_ids)
            return
        self._take(message.step, message.control_point_ids, message.voltage)

    def _on_deflection(self, data: bytes) -> None:
        """The guideway node's answer: kept when it answers the current step with finite values."""
        if self.finished or self.frame is None:
            return
        message = codec(GuidewayDeflection).decode(data)
        if message.step != self.sim.step or self.guideway_answer is not None:
            self.guideway_counts["guideway_stale"] += 1
            return
        w, rate = message.deflection, message.rate
        shaped = len(w) == len(rate) == self.sim.n_cp
        if not (shaped and np.isfinite(w).all() and np.isfinite(rate).all()):
            self.guideway_counts["guideway_rejected"] += 1
            return
        self.guideway_counts["guideway_answers"] += 1
        self.guideway_answer = (np.array(w), np.array(rate))
        if self._all_in():
            self._step()

    def _all_in(self) -> bool:
        """Every control point answered the current frame or is driven by the standby."""
        if self.book.all_answered:
            return True
        return bool(np.all(self.book.answered | self.faulted))

    def _guideway_waiting(self) -> bool:
        """Whether this step still waits for the guideway node."""
        return self.guideway_node and self.guideway_answer is None

    def _take(self, step: int, points: np.ndarray, voltages: np.ndarray) -> None:
        if self.finished:
            return
        self.book.take(step, self.sim.step, points, voltages)
        # Any answer to a frame sent since the fault counts: a restarted node is usually a
        # step behind while the others keep the run going without it.
        rejoined = np.flatnonzero(self.faulted & (self.book.reply_step >= self.fault_step)) \
            if self.faulted.any() else ()
        for point in rejoined:
            self.faulted[point] = False
            text = f"control point {point} {self.names[point]} answers again and takes over from the standby"
            self.get_logger().info(text)
            self._event(SimulationEvent.CONTROLLER_REJOINED, text, int(point))
        if not self._all_in() or self._guideway_waiting():
            return
        if self._lockstep_now():
            self._step()
        elif not self.prepared:
            self._prepare_next()

    def _lockstep_now(self) -> bool:
        """Whether this step waits for answers (always in lockstep; the calibration steps in real time)."""
        return self.mode == "lockstep" or self.sim.step < self.calibration_steps

    # ------------------------------------------------------------ stepping
    def _step(self) -> None:
        """Integrate one control period, then send the next frame (unless the run ended)."""
        if self._integrate():
            self._publish_frame()

    def _integrate(self) -> bool:
        """Integrate one control period with the answered (or standby) voltages; False once the run ended."""
        frame = self.frame
        voltages = np.where(self.faulted, self.standby_voltage, self.book.voltage)
        self.applied_voltage = voltages
        if self.recording:
            self.history.append((frame, voltages.copy()))
        events = self.sim.advance(voltages, self.guideway_answer) if self.guideway_node else self.sim.advance(voltages)
        self._mark_progress()
        if events:
            for event in events:
                self.get_logger().error(f"{event}: run ended")
                self._event(SimulationEvent.CONTACT, str(event), event.control_point)
            self._finish("ended by " + events[0].kind)
            return False
        if self.sim.step >= self.n_steps:
            self._finish("duration reached")
            return False
        if self.sim.step % self.progress_steps == 0:
            self.get_logger().info(f"t = {self.sim.time:.1f} s of {self.n_steps * self.sim.control_period:g} s, "
                                   f"real-time factor {self.real_time_factor():.2f}")
        return True

    def _mark_progress(self) -> None:
        """Wall-clock marks of the start-up: the run's start, and the end of real-time calibration."""
        step, now = self.sim.step, time.monotonic()
        if step == 1:
            self.running_since = now
        if self.mode != "realtime":
            return
        if step == CALIBRATION_SKIP:
            self.calibration_started = now
        if step == self.calibration_steps:
            if step > CALIBRATION_SKIP:
                self._report_capacity(now)
            self.realtime_timer = create_timer(self, self.sim.control_period, self._realtime_tick)

    def _report_capacity(self, now: float) -> None:
        """Say in one line whether the lockstep speed of this network leaves room for the real-time rate."""
        measured = self.calibration_steps - CALIBRATION_SKIP
        step_s = (now - self.calibration_started) / measured
        factor = self.sim.control_period / step_s
        rate = 1.0 / self.sim.control_period
        verdict = ("this machine can keep the rate" if factor >= CAPACITY_MARGIN else
                   "this machine may not keep the rate: expect some late voltages" if factor >= 1.0 else
                   "this machine cannot keep the rate: expect many late voltages (run in lockstep, or with "
                   "fewer processes per core)")
        log = self.get_logger().info if factor >= CAPACITY_MARGIN else self.get_logger().warning
        log(f"real-time capacity: a lockstep step of this network takes {step_s * 1e3:.2f} ms of the "
            f"{self.sim.control_period * 1e3:g} ms period at {rate:g} Hz ({factor:.2f}x real time over "
            f"{measured} steps): {verdict}")

    def _lockstep_watchdog(self) -> None:
        """Re-send a frame still waiting; fault control points that stay silent."""
        if self.finished or not self._lockstep_now():
            return
        now = time.monotonic()
        if self.frame is None:
            self._start_when_subscribed(now)
            return
        waited = now - self.step_started_wall
        timeout = float(self.get_parameter("startup_timeout" if self.sim.step == 0 else "controller_timeout").value)
        if waited >= timeout and self._guideway_waiting():
            self._guideway_timeout(waited)
        elif waited >= timeout:
            self._fault(np.flatnonzero(~(self.book.answered | self.faulted)), waited)
            self._step()
        elif now - self.last_send_wall >= float(self.get_parameter("resend_period").value):
            self.last_send_wall = now
            if not self._all_in():
                self.frame_publisher.publish(self.frame_bytes)
            if self._guideway_waiting():
                self.load_publisher.publish(self.load_bytes)

    def _guideway_timeout(self, waited: float) -> None:
        """A silent guideway node ends the run: without the rail's answer no step is possible."""
        self.guideway_fault = (f"guideway node did not answer step {self.sim.step} for {waited:.2f} s "
                               f"(no {topics.GUIDEWAY_DEFLECTION}): there is no standby for the guideway, run ended")
        self.get_logger().error(self.guideway_fault)
        self._event(SimulationEvent.GUIDEWAY_TIMEOUT, self.guideway_fault)
        self._finish("ended by guideway timeout", status=1)

    def _awaited_readers(self) -> dict[CountedPublisher, int]:
        """The ``wait_for_subscribers`` entries as publisher -> matched readers required."""
        publishers = {p.topic_name: p for p in self.counted}
        awaited = {}
        for entry in (e for e in self.get_parameter("wait_for_subscribers").value if e):
            topic, _, count = entry.rpartition(":")
            if topic not in publishers or not count.isdigit() or int(count) < 1:
                raise StartupError(f"parameter 'wait_for_subscribers': '{entry}' is not 'topic:count' with a topic "
                                   f"this node publishes ({', '.join(sorted(publishers))}) and a count >= 1")
            awaited[publishers[topic]] = int(count)
        return awaited

    def _start_when_subscribed(self, now: float) -> None:
        """Publish frame 0 once the awaited readers are matched (or give up waiting)."""
        missing = {p.topic_name: n for p, n in self.awaited_readers.items() if p.get_subscription_count() < n}
        waited = now - self.started_wall
        if not missing or waited >= float(self.get_parameter("startup_timeout").value):
            if missing:
                self.get_logger().warning(f"after {waited:.1f} s still waiting for readers of {missing}: "
                                          "starting anyway")
            self._publish_frame()

    def _realtime_tick(self) -> None:
        """Wall-clock paced step: send the frame prepared when the answers came, or hold the late voltages."""
        if self.finished:
            return
        if self.prepared:
            self.prepared = False
            self._send_frame()
            self.realtime_guard.update(0)
            return
        late = ~(self.book.answered | self.faulted)
        self.book.counts["late"] += int(late.sum())
        silent = late & (time.monotonic() - self.book.last_answer_wall >= float(
            self.get_parameter("controller_timeout").value))
        self._fault(np.flatnonzero(silent), float(self.get_parameter("controller_timeout").value))
        self._step()
        if self.realtime_guard.update(int(late.sum())) and not self.finished:
            self._realtime_behind()
        if time.monotonic() - self.diagnostics_wall >= DIAGNOSTICS_PERIOD:  # late: say so even if timers lag
            self._publish_diagnostics()

    def _realtime_behind(self) -> None:
        """The machine fell behind the rate: act by ``realtime_policy`` before the vehicle is lost."""
        guard = self.realtime_guard
        action = {"warn": "warning only (realtime_policy warn)",
                  "lockstep": "every later step waits for its answers (realtime_policy lockstep)",
                  "stop": "the run stops (realtime_policy stop)"}[self.realtime_policy]
        self.realtime_lost = (
            f"real time lost at t = {self.sim.time:.3f} s: {guard.share:.1%} of the voltages late over the last "
            f"{guard.window * self.sim.control_period:g} s (limit {guard.limit:.0%}; real-time factor "
            f"{self.real_time_factor():.2f}): {action}")
        self.get_logger().warning(self.realtime_lost)
        self._event(SimulationEvent.REALTIME_BEHIND, self.realtime_lost)
        self._publish_diagnostics()
        if self.realtime_policy == "lockstep":
            self.mode = "lockstep"  # the watchdog re-sends and faults from now on, as in any lockstep run
            self.destroy_timer(self.realtime_timer)
            self.realtime_timer = None
            if self._all_in() and not self._guideway_waiting():
                self._step()
        elif self.realtime_policy == "stop":
            self._finish("stopped: real time lost", status=1)

    def _prepare_next(self) -> None:
        """Real time, every answer in before the period ends: integrate now and hold the next frame for the tick.

        The integration then costs no time between the tick and the frame, which is
        the controllers' deadline; the physics is the same as in lockstep.
        """
        if self._integrate():
            self._sample_frame()
            self.prepared = True

    def _fault(self, points: np.ndarray, waited: float) -> None:
        for point in points:
            self.faulted[point] = True
            self.fault_step[point] = self.sim.step
            text = (f"control point {point} {self.names[point]} did not answer for {waited:.2f} s: "
                    "hot-standby controller drives its coil")
            self.get_logger().error(text)
            self._event(SimulationEvent.CONTROLLER_TIMEOUT, text, int(point))
        if len(points):
            self._publish_diagnostics()

    def real_time_factor(self) -> float:
        """Simulated per wall seconds since the first step completed (start-up waits excluded)."""
        if self.running_since is None:
            return 0.0
        wall = time.monotonic() - self.running_since
        return (self.sim.time - self.sim.control_period) / wall if wall > 0 else math.inf

    def _finish(self, reason: str, status: int = 0) -> None:
        self.finished = True
        self._flush_vibration()
        wall = time.monotonic() - self.started_wall
        late = self.book.counts["late"] / max(self.sim.step * self.sim.n_cp, 1)
        text = (f"{reason}: {self.sim.step} steps, {self.sim.time:.3f} s simulated in {wall:.2f} s wall "
                f"(real-time factor {self.real_time_factor():.3f} after start-up, late voltages {late:.2%})")
        self.get_logger().info(text)
        self._event(SimulationEvent.RUN_FINISHED, text)
        self._publish_diagnostics()
        request_stop(status, reason)

    # ------------------------------------------------------------ health
    def _diagnostics_due(self) -> None:
        """The 1 Hz report, unless the real-time loop sent one lately (a busy loop can delay this timer)."""
        if time.monotonic() - self.diagnostics_wall >= DIAGNOSTICS_PERIOD / 2:
            self._publish_diagnostics()

    def _publish_diagnostics(self) -> None:
        self.diagnostics_wall = time.monotonic()
        if self.frame is None:
            return  # not started: frame 0 waits for its readers, and so do the reports
        faulted = [self.names[k] for k in np.flatnonzero(self.faulted)]
        late_since_step = self.late_window[0]
        late_share = self._late_share_since_last_report()
        level, message = DiagnosticStatus.OK, "running"
        if self.sim.events:
            level, message = DiagnosticStatus.ERROR, str(self.sim.events[0])
        elif self.guideway_fault:
            level, message = DiagnosticStatus.ERROR, self.guideway_fault
        elif faulted:
            level, message = DiagnosticStatus.ERROR, "control points on standby: " + ", ".join(faulted)
        elif self.book.counts["rejected_nan"] or self.book.counts["rejected_unknown"]:
            level, message = DiagnosticStatus.WARN, "rejected voltage messages"
        elif self.realtime_lost:
            level, message = DiagnosticStatus.WARN, self.realtime_lost
        elif late_share > LATE_WARNING:
            level, message = DiagnosticStatus.WARN, (
                f"{late_share:.1%} of voltages late over the last second at {1.0 / self.sim.control_period:g} Hz "
                f"(real-time factor {self.real_time_factor():.2f}): this machine does not keep the rate")
        values = {"mode": self.mode, "realtime_policy": self.realtime_policy, "step": self.sim.step,
                  "sim_time": f"{self.sim.time:.6f}",
                  "real_time_factor": f"{self.real_time_factor():.4f}", "faulted": ",".join(faulted),
                  "control_rate_hz": f"{1.0 / self.sim.control_period:g}", "late_last_second": f"{late_share:.4f}",
                  "late_since_step": late_since_step,
                  **self.book.counts, **(self.guideway_counts if self.guideway_node else {}),
                  **{f"published {topic}": count for topic, count in publish_counts(self.counted).items()}}
        self.diagnostics_publisher.publish(DiagnosticArray(
            header=Header(stamp=self.get_clock().now().to_msg()),
            status=[DiagnosticStatus(level=level, name="maglev: simulator", message=message,
                                     hardware_id=self.scenario.model.name,
                                     values=[KeyValue(key=k, value=str(v)) for k, v in values.items()])]))

    def _late_share_since_last_report(self) -> float:
        """Late voltages per voltage due since the previous diagnostics (about a second)."""
        steps, late = self.sim.step, self.book.counts["late"]
        previous_steps, previous_late = self.late_window
        self.late_window = (steps, late)
        due = (steps - previous_steps) * self.sim.n_cp
        return (late - previous_late) / due if due > 0 else 0.0

    def close(self) -> None:
        """Deliver the final reports, write the recorded series if asked (on any ending)."""
        self._flush_vibration()
        self.get_logger().info(f"published: {counts_text(self.counted)}")
        for publisher in (self.event_publisher, self.diagnostics_publisher):
            publisher.wait_for_all_acked(Duration(seconds=FINAL_DELIVERY_TIMEOUT))
        path = str(self.get_parameter("record_path").value)
        if path and self.history:
            write_history(Path(path), self.history)
            self.get_logger().info(f"wrote {len(self.history)} steps to {path}")


def write_history(path: Path, history: list[tuple[PhysicsFrame, np.ndarray]]) -> None:
    """The run as npz with the in-process runner's keys (one row per step)."""
    series = {"time": np.array([frame.time for frame, _ in history])}
    for key in _FRAME_SERIES:
        series[key] = np.stack([getattr(frame, key) for frame, _ in history])
    series["voltage"] = np.stack([voltages for _, voltages in history])
    path.parent.mkdir(parents=True, exist_ok=True)
    temporary = path.with_suffix(".partial.npz")
    np.savez(temporary, **series)
    temporary.replace(path)


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of ``ros2 run maglev_sim simulator``."""
    from rclpy.experimental import EventsExecutor

    return run_nodes(lambda _args: [SimulatorNode()], argv, executor=EventsExecutor())
