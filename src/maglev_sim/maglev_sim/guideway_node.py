"""The ``guideway`` node: the flexible guideway as a process of its own in the lockstep network.

Per control period the simulator sends the rail loads of every control point
and their track positions (``GuidewayLoad``, step k); this node advances the
modal state of the spans over the period with :meth:`Guideway.step` -- the
same compiled step the in-process staggered run takes -- and answers with the
rail deflection and its rate at every point (``GuidewayDeflection``). The
simulator applies the answer as the in-process run does, so the network
equals the staggered in-process run bit for bit.

The node builds the guideway from the same ``scenario`` and ``duration`` as
the simulator (the span layout covers the run, and the initial state is the
static deflection under the vehicle at rest), so both must be given the
same values. The rail's state starts at step 0: a node that joins a running
run cannot take over (the simulator ends such a run after
``controller_timeout``). Every ``spans_period`` steps (default 10: 100 Hz,
well above the girders' first modes) it also publishes the vertical
mid-span deflection and acceleration of the spans it integrates
(``GuidewaySpans``), after its answer, off the loop's critical path.
Loop messages travel as CDR bytes (:mod:`maglev_common.cdr`).
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from rcl_interfaces.msg import ParameterDescriptor
from rclpy.node import Node

from maglev_common import topics
from maglev_common.cdr import FixedWriter, codec, stamp_fields
from maglev_common.counting import CountedPublisher, counts_text
from maglev_common.qos import CONTROL_LOOP, VIBRATION
from maglev_common.runtime import StartupError, run_nodes
from maglev_common.validation import ConfigError
from maglev_msgs.msg import GuidewayDeflection, GuidewayLoad, GuidewaySpans
from maglev_sim.scenario import load_scenario
from maglev_sim.simulation import Simulation


class GuidewayNode(Node):
    """Owns the guideway's modal state; answers each step's loads with the rail's deflection."""

    def __init__(self) -> None:
        super().__init__("guideway", namespace="/maglev")
        self.declare_parameter("scenario", "", ParameterDescriptor(
            description="packaged scenario name or YAML path: the simulator's (it names the guideway)"))
        self.declare_parameter("duration", 0.0, ParameterDescriptor(
            description="s of simulated time, the simulator's (the spans laid out cover the run); 0 = the scenario's"))
        self.declare_parameter("spans_period", 10, ParameterDescriptor(
            description="control steps between GuidewaySpans messages (>= 1; 10 = 100 Hz at 1 kHz control)"))
        self.spans_period = self.get_parameter("spans_period").value
        if isinstance(self.spans_period, bool) or not isinstance(self.spans_period, int) or self.spans_period < 1:
            raise StartupError(f"parameter 'spans_period' must be an integer >= 1, got {self.spans_period!r}")
        scenario = self._load_scenario()
        self.sim = Simulation(scenario.model, scenario)  # its guideway: the layout and the static start
        self.beam = self.sim.guideway.beam
        self.frame_id = scenario.model.name
        self.n_points = scenario.model.n_cp
        self.expected = 0  # the next step to integrate
        self.answer = b""  # the answer to step expected - 1, re-sent when that step's loads come again
        self.refused = 0
        self._answer_writer: FixedWriter | None = None
        self._span_writers: dict[int, FixedWriter] = {}
        self.deflection_publisher = CountedPublisher(
            self.create_publisher(GuidewayDeflection, topics.GUIDEWAY_DEFLECTION, CONTROL_LOOP))
        self.spans_publisher = CountedPublisher(self.create_publisher(GuidewaySpans, topics.GUIDEWAY_SPANS, VIBRATION))
        self.create_subscription(GuidewayLoad, topics.GUIDEWAY_LOAD, self._on_load, CONTROL_LOOP, raw=True)
        spec = self.beam.spec
        self.get_logger().info(f"{scenario.name}: guideway {spec.name} ({spec.kind}, {self.beam.n_spans} spans laid "
                               f"out, {self.beam.n_modes} modes), {self.n_points} load points; waiting for "
                               f"{topics.GUIDEWAY_LOAD}")

    def _load_scenario(self):
        name = str(self.get_parameter("scenario").value)
        if not name:
            raise StartupError("parameter 'scenario' is required: the simulator's scenario (it names the guideway)")
        try:
            scenario = load_scenario(name)
            duration = float(self.get_parameter("duration").value)
            scenario = scenario.with_duration(duration) if duration != 0.0 else scenario
        except (ConfigError, ValueError, OSError) as error:
            raise StartupError(f"scenario '{name}': {error}") from None
        if scenario.settings.guideway is None:
            raise StartupError(f"scenario '{name}' has no flexible guideway (no 'guideway:' entry): nothing to step")
        return scenario

    def _on_load(self, data: bytes) -> None:
        message = codec(GuidewayLoad).decode(data)
        step = message.step
        if step == self.expected - 1:  # a re-sent request: the same answer again
            self.deflection_publisher.publish(self.answer)
            return
        if step == 0 and self.expected > 1:  # a new run (a simulator started again): the rail at rest again
            self.get_logger().info(f"a new run starts (the last one ended after {self.expected} steps): "
                                   "guideway back in its static state")
            self.sim.reset()
            self.expected = 0
        if step != self.expected or len(message.load) != self.n_points or len(message.position) != self.n_points:
            self._refuse(step, len(message.load))
            return
        w, rate = self.beam.step(message.load, message.position, message.dt, message.velocity)
        self.expected += 1
        end = message["header.stamp.sec"] * 1_000_000_000 + message["header.stamp.nanosec"] + round(message.dt * 1e9)
        numbers = {**stamp_fields(end), "step": step, "deflection": w, "rate": rate}
        if self._answer_writer is None:
            self._answer_writer = codec(GuidewayDeflection).fixed({**numbers, "header.frame_id": self.frame_id})
        self.answer = self._answer_writer.encode(numbers)
        self.deflection_publisher.publish(self.answer)
        if step % self.spans_period == 0:
            self._publish_spans(end, step, *self.beam.last_window)

    def _refuse(self, step: int, points: int) -> None:
        """Loads this node cannot integrate: said once per kind, counted always."""
        self.refused += 1
        if self.refused > 1:
            return
        if points != self.n_points:
            why = f"{points} loads where the scenario's vehicle has {self.n_points} control points"
        else:
            why = (f"step {step} where step {self.expected} was due: the rail's state runs from step 0, so a "
                   "guideway node cannot join a running run (restart the run)")
        self.get_logger().error(f"refused the loads of step {step}: {why}")

    def _publish_spans(self, end: int, step: int, lo: int, hi: int) -> None:
        starts, deflection, acceleration = self.beam.midspan(lo, hi)
        numbers = {**stamp_fields(end), "step": step, "span_index": np.arange(lo, hi, dtype=np.uint32),
                   "span_start": starts, "deflection": deflection, "acceleration": acceleration}
        writer = self._span_writers.get(hi - lo)
        if writer is None:
            writer = self._span_writers[hi - lo] = codec(GuidewaySpans).fixed(
                {**numbers, "header.frame_id": self.frame_id})
        self.spans_publisher.publish(writer.encode(numbers))

    def close(self) -> None:
        """Say what was published and refused."""
        self.get_logger().info(f"{self.expected} steps integrated, {self.refused} requests refused; published: "
                               f"{counts_text([self.deflection_publisher, self.spans_publisher])}")


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of ``ros2 run maglev_sim guideway``."""
    from rclpy.experimental import EventsExecutor

    return run_nodes(lambda _args: [GuidewayNode()], argv, executor=EventsExecutor())
