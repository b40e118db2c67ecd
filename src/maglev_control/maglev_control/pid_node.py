"""PID nodes: one ROS node per control point, alone or many in one process.

``pid_controller`` is one control point's node in its own process; it answers
every sensor frame with a ``ControlVoltage``. ``pid_container`` hosts many
such nodes in one process. Its nodes share one sensor subscription and answer
together with one ``ControlVoltageBatch`` per frame, which keeps a 52-point
lockstep loop fast; the control-point nodes, which serve only their
parameters, live in a DDS participant of their own on a thread of their own
(:class:`maglev_common.runtime.SideContext`), away from the frames' path;
the container reads frames and writes answers as CDR bytes with NumPy
(:mod:`maglev_common.cdr`), since rclpy's typed messages cost more than the
control law.
In both forms each control point is a node named after it
(``/maglev/control/cp07_front_left``) whose gains are ROS parameters that can
be changed while it runs; a change applies from the next frame.

The control law is :class:`maglev_control.pid.CascadePID`, the same object
the in-process runner uses, fed the same numbers, so a distributed lockstep
run reproduces an in-process run.
"""

from __future__ import annotations

import math
from collections import deque
from collections.abc import Sequence

from rcl_interfaces.msg import ParameterDescriptor, SetParametersResult
from rclpy.context import Context
from rclpy.node import Node
from rclpy.parameter import Parameter

from maglev_common import topics
from maglev_common.cdr import Fields, codec
from maglev_common.counting import CountedPublisher, counts_text
from maglev_common.qos import CONTROL_LOOP, LATCHED
from maglev_common.runtime import SideContext, StartupError, request_stop, run_nodes
from maglev_control.answers import BankAnswer, ControlPointAnswer
from maglev_control.gains import GAIN_KEYS, GainSet, load_gains
from maglev_control.pid import CascadePID, Gains, PIDBank, PIDParams
from maglev_control.pid_kernel import warm_up
from maglev_msgs.msg import ControlPoint, ControlVoltage, ControlVoltageBatch, SensorFrame, VehicleLayout

KIND_NAMES = {ControlPoint.KIND_LEVITATION: "levitation", ControlPoint.KIND_GUIDANCE: "guidance"}
GAIN_UNITS = {"kp": "A/m", "ki": "A/(m s)", "kd": "A s/m", "ka": "A s^2/m", "kc": "V/A"}
NON_NEGATIVE = {"kp", "ki", "kd", "kc"}


def gain_problem(name: str, value: object) -> str | None:
    """Why a gain value is refused, or None when it is acceptable."""
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        return f"{name} must be a number, got {value!r}"
    if not math.isfinite(value):
        return f"{name} must be finite, got {value}"
    if name in NON_NEGATIVE and value < 0.0:
        return f"{name} must be >= 0 {GAIN_UNITS[name]}, got {value}"
    return None


class PidControllerNode(Node):
    """One control point: gains as parameters, the cascade law behind them.

    Standalone, the node is named after its control point by the usual
    remapping (``--ros-args -r __node:=cp07_front_left``), waits for the
    latched layout, then answers frames itself. Hosted in a container it is
    configured by the container, which does the I/O for all its nodes.
    """

    def __init__(self, name: str = "pid_controller", standalone: bool = True, context: Context | None = None) -> None:
        super().__init__(name, namespace=topics.CONTROL_NAMESPACE, context=context)
        self.standalone = standalone
        self.state: ControlPointAnswer | None = None
        self.on_params_changed = None  # a container's hook: keep its bank in step with these gains
        self._index = 0
        self.add_on_set_parameters_callback(self._on_set_parameters)
        if standalone:
            self.declare_parameter("control_point", "", ParameterDescriptor(
                description="control point name; empty = this node's name"))
            self.declare_parameter("gains", "", ParameterDescriptor(
                description="gain set name or YAML path; empty = the layout's vehicle"))
            self._publisher = CountedPublisher(self.create_publisher(ControlVoltage, topics.VOLTAGE, CONTROL_LOOP))
            self._layout_subscription = self.create_subscription(
                VehicleLayout, topics.LAYOUT, self._on_layout, LATCHED)
            self.get_logger().info(f"waiting for the vehicle layout on {topics.LAYOUT}")

    def configure(self, point: ControlPoint, layout: VehicleLayout, gain_set: GainSet) -> None:
        """Declare the gains (parameter overrides win over the set's defaults) and build the law."""
        self.point = point
        kind = KIND_NAMES[point.kind]
        defaults = gain_set.by_kind[kind]
        for key in GAIN_KEYS:
            self.declare_parameter(key, float(getattr(defaults, key)), ParameterDescriptor(
                description=f"{key} of the {kind} cascade PID, {GAIN_UNITS[key]}"))
        for key in GAIN_KEYS:
            problem = gain_problem(key, self.get_parameter(key).value)
            if problem:
                raise StartupError(f"{self.get_fully_qualified_name()}: {problem}")
        self.params = PIDParams.from_layout(point, self._gains(), layout.control_period)
        self.state = ControlPointAnswer(CascadePID(self.params), point.id)
        self._index = point.id
        self.get_logger().info(f"control point {point.id} ({kind}) ready, {self._gains()}")

    def _on_layout(self, layout: VehicleLayout) -> None:
        if self.state is not None:
            return
        wanted = str(self.get_parameter("control_point").value) or self.get_name()
        points = {p.name: p for p in layout.control_points}
        try:
            if wanted not in points:
                raise StartupError(f"control point '{wanted}' is not in vehicle {layout.vehicle}; known: "
                                   f"{', '.join(sorted(points))[:400]}")
            self.configure(points[wanted], layout, gain_set_for(self, layout))
        except StartupError as error:
            self.get_logger().error(str(error))
            request_stop(2, "bad configuration")
            return
        self.create_subscription(SensorFrame, topics.SENSORS, self._on_frame, CONTROL_LOOP)

    def _gains(self, changes: dict[str, float] | None = None) -> Gains:
        values = {key: float(self.get_parameter(key).value) for key in GAIN_KEYS}
        values.update(changes or {})
        return Gains(**values)

    def _on_set_parameters(self, parameters: list[Parameter]) -> SetParametersResult:
        changes = {}
        for parameter in parameters:
            if parameter.name not in GAIN_KEYS:
                continue
            problem = gain_problem(parameter.name, parameter.value)
            if problem:
                return SetParametersResult(successful=False, reason=problem)
            changes[parameter.name] = float(parameter.value)
        if changes and self.state is not None:
            self.params = PIDParams.from_layout(self.point, self._gains(changes), self.params.dt)
            self.state.controller.set_params(self.params)
            if self.on_params_changed is not None:
                self.on_params_changed(self.params)
            self.get_logger().info(f"gains changed: {changes}")
        return SetParametersResult(successful=True)

    def answer(self, frame: SensorFrame) -> bool:
        """Compute this point's voltage for ``frame``; False if it has no usable values for it."""
        ids = frame.control_point_ids
        if self._index >= len(ids) or ids[self._index] != self.point.id:
            if self.point.id not in ids:
                return False
            self._index = list(ids).index(self.point.id)
        return self.state.answer(frame, self._index)

    def close(self) -> None:
        """Report what a standalone node published (hosted nodes: their container does)."""
        if self.standalone:
            self.get_logger().info(f"published: {counts_text([self._publisher])}")

    def _on_frame(self, frame: SensorFrame) -> None:
        if not self.answer(frame):
            self.get_logger().warning(f"frame {frame.step}: no usable values for control point {self.point.id}")
            return
        self._publisher.publish(ControlVoltage(
            header=frame.header, control_point_id=self.point.id, step=frame.step,
            voltage=self.state.voltage, current_reference=self.state.current_reference))


def gain_set_for(node: Node, layout: VehicleLayout) -> GainSet:
    """The gain set named by the node's ``gains`` parameter, else the layout's vehicle's."""
    name = str(node.get_parameter("gains").value) or layout.vehicle
    try:
        return load_gains(name)
    except (ValueError, OSError) as error:
        raise StartupError(f"gains '{name}': {error}") from None


class PidContainer(Node):
    """``pid_container``: many control points' nodes, one sensor subscription, batched replies."""

    def __init__(self) -> None:
        super().__init__("pid_container", namespace=topics.CONTROL_NAMESPACE)
        self.declare_parameter("gains", "", ParameterDescriptor(
            description="gain set name or YAML path; empty = the layout's vehicle"))
        self.declare_parameter("control_points", ["all"], ParameterDescriptor(
            description="names of the hosted control points, or ['all']"))
        self.declare_parameter("partition", "0/1", ParameterDescriptor(
            description="'i/n': host the i-th of n equal contiguous slices of the chosen points"))
        self.declare_parameter("wait_for_subscribers", 0, ParameterDescriptor(
            description="readers the answers' topic must have matched before the first frame is read (a "
                        "recorder started with the network then holds every answer from step 0)"))
        self.index, self.count = self._partition(str(self.get_parameter("partition").value))
        warm_up()  # the compiled law loaded before the first frame, which must not wait for it
        self.children: list[PidControllerNode] = []
        self.side: SideContext | None = None  # the children's own participant (see SideContext)
        self.gain_changes: deque[tuple[int, PIDParams]] = deque()  # from the side thread, applied per frame
        self.bank: BankAnswer | None = None
        self._frame_id = ""  # the vehicle's name, which every frame carries
        self._writer = None  # answers' CDR template, once every hosted point has answered a frame
        self._batch = CountedPublisher(self.create_publisher(ControlVoltageBatch, topics.VOLTAGE_BATCH, CONTROL_LOOP))
        self.create_subscription(VehicleLayout, topics.LAYOUT, self._on_layout, LATCHED)
        self.get_logger().info(f"waiting for the vehicle layout on {topics.LAYOUT}")
        self._readers_wanted = int(self.get_parameter("wait_for_subscribers").value)
        if self._readers_wanted < 0:
            raise StartupError(f"parameter 'wait_for_subscribers' must be >= 0, got {self._readers_wanted}")
        self._readers_timer = self.create_timer(0.02, self._subscribe_when_read) if self._readers_wanted else None
        if self._readers_timer is None:
            self._subscribe_to_frames()

    def _subscribe_when_read(self) -> None:
        """Read frames once the answers' topic has its readers: the lockstep simulator holds step 0 till then."""
        if self._batch.get_subscription_count() < self._readers_wanted:
            return
        self.destroy_timer(self._readers_timer)
        self._readers_timer = None
        self.get_logger().info(f"{self._readers_wanted} readers matched on {topics.VOLTAGE_BATCH}: reading frames")
        self._subscribe_to_frames()

    def _subscribe_to_frames(self) -> None:
        self.create_subscription(SensorFrame, topics.SENSORS, self._on_frame, CONTROL_LOOP, raw=True)

    @staticmethod
    def _partition(text: str) -> tuple[int, int]:
        try:
            index, count = (int(part) for part in text.split("/"))
        except ValueError:
            raise StartupError(f"parameter 'partition' must look like 'i/n', got '{text}'") from None
        if not 0 <= index < count:
            raise StartupError(f"parameter 'partition': need 0 <= i < n, got '{text}'")
        return index, count

    def _hosted_points(self, layout: VehicleLayout) -> list[ControlPoint]:
        wanted = list(self.get_parameter("control_points").value)
        points = list(layout.control_points)
        if wanted != ["all"]:
            unknown = sorted(set(wanted) - {p.name for p in points})
            if unknown:
                raise StartupError(f"parameter 'control_points': unknown {', '.join(unknown)}")
            points = [p for p in points if p.name in wanted]
        size = math.ceil(len(points) / self.count)
        return points[self.index * size:(self.index + 1) * size]

    def _on_layout(self, layout: VehicleLayout) -> None:
        if self.children:
            return
        self.side = SideContext()
        try:
            gain_set = gain_set_for(self, layout)
            for point in self._hosted_points(layout):
                child = PidControllerNode(point.name, standalone=False, context=self.side.context)
                self.side.add_node(child)
                self.children.append(child)
                child.configure(point, layout, gain_set)
        except StartupError as error:
            self.get_logger().error(str(error))
            request_stop(2, "bad configuration")
            return
        self.bank = BankAnswer(PIDBank([child.params for child in self.children]),
                               [child.point.id for child in self.children])
        self._frame_id = layout.header.frame_id
        for row, child in enumerate(self.children):
            child.on_params_changed = lambda params, row=row: self.gain_changes.append((row, params))
        self.side.start()
        self.get_logger().info(f"hosting {len(self.children)} control points of {layout.vehicle}")

    def _on_frame(self, data: bytes) -> None:
        if self.bank is None:
            return
        while self.gain_changes:  # a gain set meanwhile acts from this frame on
            self.bank.bank.set_params(*self.gain_changes.popleft())
        frame = codec(SensorFrame).decode(data)
        self.bank.answer(frame)
        self._batch.publish(self._answer_bytes(frame))

    def _answer_bytes(self, frame: Fields) -> bytes:
        """The batch answering ``frame``: in place in a template while every hosted point answers."""
        answer = {"header.stamp.sec": frame["header.stamp.sec"], "header.stamp.nanosec": frame["header.stamp.nanosec"],
                  "step": frame.step, "voltage": self.bank.voltage, "current_reference": self.bank.current_reference}
        ids = self.bank.answered_ids
        if len(ids) != len(self.bank.ids) or frame["header.frame_id"] != self._frame_id:  # some refused, or new
            return codec(ControlVoltageBatch).encode({**answer, "header.frame_id": frame["header.frame_id"],
                                                      "control_point_ids": ids})
        if self._writer is None:
            self._writer = codec(ControlVoltageBatch).fixed({**answer, "header.frame_id": self._frame_id,
                                                             "control_point_ids": ids})
        return self._writer.encode(answer)

    def close(self) -> None:
        self.get_logger().info(f"published: {counts_text([self._batch])}")
        if self.side is not None:
            self.side.close()  # destroys the children


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of ``ros2 run maglev_control pid_controller``."""
    return run_nodes(lambda _args: [PidControllerNode()], argv)


def container_main(argv: Sequence[str] | None = None) -> int:
    """Entry point of ``ros2 run maglev_control pid_container``."""
    from rclpy.experimental import EventsExecutor

    return run_nodes(lambda _args: [PidContainer()], argv, executor=EventsExecutor())
