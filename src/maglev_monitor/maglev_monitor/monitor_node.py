"""The ``monitor`` node: rolling DN / CDN and alarms on the ROS network.

A thin adapter around :class:`maglev_monitor.stream.StreamMonitor`: it turns
the simulator's body accelerations and magnet forces (live, or replayed from
a bag) into calls of the pure library and its results into messages:

- ``/maglev/monitor/dn`` (``DnArray``) and ``/maglev/monitor/cdn``
  (``CdnStatus``) once per hop, stamped with the sim time of the window end;
- ``/maglev/monitor/alarm`` (``CdnAlarm``, TRANSIENT_LOCAL): every level
  change of the CDN and of each component, plus each quantity's level when
  monitoring starts, so a late subscriber learns the current levels at once;
- ``/diagnostics`` at 1 Hz (wall clock): state, levels, stream counters;
- ``/maglev/monitor/comfort`` (``RideComfort``) once per second of sim time:
  every carbody's ISO 2631-1 weighted RMS and Sperling index
  (:mod:`maglev_monitor.comfort`), from the body accelerations.

Everything published on the monitor topics depends on message contents only
(step order, stamps), never on arrival timing, so replaying a bag gives the
live results.  Messages that arrive before the layout are queued, not lost.
The vibration topics are subscribed once their publishers are discovered,
transient-local when they all offer it (the simulator does), so samples
published before this reader's side of the match completed still arrive.
They are read raw and decoded with the loop's NumPy codec
(:mod:`maglev_common.cdr`) into objects shaped like the messages; bytes that
do not decode stop the monitor (status 2) with what is wrong.

Parameters: ``config`` (packaged name such as ``hs77`` or a YAML path; empty:
the packaged one for the layout's vehicle), ``vehicle`` (choose the packaged
config without waiting for the layout), ``window`` / ``hop`` (s, 0 = the
configuration's), ``max_gap_fill`` (lost steps bridged by interpolation),
``workers`` (DN processes) and ``worker_niceness`` (their lower priority: the
DN updates yield the CPU to the simulator and the controllers).
"""

from __future__ import annotations

import dataclasses
import time
from collections import deque
from collections.abc import Sequence
from types import SimpleNamespace

from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
from rcl_interfaces.msg import ParameterDescriptor
from rclpy.experimental import EventsExecutor
from rclpy.node import Node
from rclpy.qos import HistoryPolicy, QoSProfile
from std_msgs.msg import Header

from maglev_common import topics
from maglev_common.cdr import CdrError, codec
from maglev_common.qos import EVENT_LOG, LATCHED, MONITORING, offered_durability
from maglev_common.runtime import StartupError, request_stop, run_nodes
from maglev_msgs.msg import (
    BodyAccelerations,
    CdnAlarm,
    CdnStatus,
    ChannelDn,
    DnArray,
    MagnetForces,
    RideComfort,
    VehicleLayout,
)

from .alarm import AlarmEvent, Level
from .comfort import ComfortReport, ComfortStream
from .config import ConfigError, MonitorConfig, load_config, with_timing
from .dn import BELOW_FLOOR, INVALID, NOT_SIGNIFICANT, TOO_SHORT, VALID, compile_kernels, describe_result
from .gap_margin import GapAlarm, GapMargin, gap_margin_of
from .magnet_alarm import MagnetAlarm, magnet_alarm_of
from .messages import (
    ACCELERATIONS,
    FORCES,
    feed,
    feed_comfort,
    feed_gaps,
    feed_magnets,
    layout_of,
)
from .methods import method_problem
from .rolling import CDN_SOURCE, MAX_NICENESS, prepare_workers
from .sources import SourceError
from .stream import StreamMonitor, StreamUpdate

DISCOVERY_PERIOD_S = 0.1  # how often to look for the vibration publishers until both are subscribed
DEFAULT_WORKER_NICENESS = 10  # DN bursts yield to the loop; 10 is what nice(1) adds by default
MAX_QUEUED = 120_000  # messages held while waiting for the layout (60 s of both streams at 1 kHz)
DIAGNOSTIC_LEVELS = {Level.NORMAL: DiagnosticStatus.OK, Level.WARNING: DiagnosticStatus.WARN,
                     Level.CRITICAL: DiagnosticStatus.ERROR}
#: DnResult.status -> ChannelDn.STATUS_*
STATUS_CODES = {VALID: ChannelDn.STATUS_VALID, NOT_SIGNIFICANT: ChannelDn.STATUS_NOT_SIGNIFICANT,
                BELOW_FLOOR: ChannelDn.STATUS_BELOW_FLOOR, TOO_SHORT: ChannelDn.STATUS_TOO_SHORT,
                INVALID: ChannelDn.STATUS_INVALID}
ALARM_SOURCE_CDN = "cdn"  # CdnAlarm.source of the CDN (components use their channel names)


def ros_header(nanoseconds: int, frame_id: str) -> Header:
    header = Header(frame_id=frame_id)
    header.stamp.sec, header.stamp.nanosec = divmod(nanoseconds, 1_000_000_000)
    return header


def threshold_crossed(config: MonitorConfig, event: AlarmEvent) -> float:
    """The threshold whose crossing caused ``event`` (entry going up, entry - hysteresis going down)."""
    alarm = config.alarm
    if event.level > event.previous:
        return alarm.entry(event.level)
    if event.level == event.previous:
        return alarm.entry(event.level) if event.level > Level.NORMAL else alarm.warning
    return alarm.entry(Level(event.level + 1)) - alarm.hysteresis


class MonitorNode(Node):
    """Subscribes to the vibration streams, publishes DN, CDN, alarms and diagnostics."""

    def __init__(self) -> None:
        super().__init__("monitor", namespace="/maglev")
        self._declare_parameters()
        self.config_name = str(self.get_parameter("config").value)
        self.config: MonitorConfig | None = None
        if self.config_name or self.get_parameter("vehicle").value:
            self.config = self._load_config(self.config_name or str(self.get_parameter("vehicle").value))
        self.stream: StreamMonitor | None = None
        self.gap_margin: GapMargin | None = None
        self.magnet_alarm: MagnetAlarm | None = None
        self.waiting: deque[tuple[str, object]] = deque(maxlen=MAX_QUEUED)
        self.error = ""
        self.started_levels = False
        self.receiving = False
        self.last_update: StreamUpdate | None = None
        self.latency_s: deque[float] = deque(maxlen=1000)  # wall s, window-end message -> published
        self._worker_niceness()  # a bad value fails at start, not at the layout
        if self._workers() > 1:
            prepare_workers()  # before the subscriptions: a run starts once its workers are ready
        compiled_s = compile_kernels()
        if compiled_s > 1.0:
            self.get_logger().info(f"compiled the DN's loops in {compiled_s:.1f} s (cached for the next start)")
        self._create_io()
        what = f"configuration {self.config_name or self.get_parameter('vehicle').value}" if self.config else \
            "the configuration of the layout's vehicle"
        self.get_logger().info(f"monitor ready: waiting for the vehicle layout on {topics.LAYOUT} ({what})")

    def destroy_node(self) -> None:
        """End the monitor's worker processes with the node."""
        if self.stream is not None:
            self.stream.monitor.close()
        super().destroy_node()

    # ------------------------------------------------------------ set-up
    def _declare_parameters(self) -> None:
        declare = self.declare_parameter
        declare("config", "", ParameterDescriptor(
            description="packaged monitor configuration (hs77, ls20) or YAML path; empty = the layout's vehicle"))
        declare("vehicle", "", ParameterDescriptor(description="packaged configuration to use; empty = from layout"))
        declare("window", 0.0, ParameterDescriptor(description="s, rolling window length; 0 = configuration's"))
        declare("hop", 0.0, ParameterDescriptor(description="s, time between updates; 0 = configuration's"))
        declare("method", "", ParameterDescriptor(
            description="DN method (maglev_monitor.methods, e.g. bandlimit); empty = the configuration's"))
        declare("workers", 2, ParameterDescriptor(
            description="processes analysing the channels of an update in parallel (the machine's cores, so an "
                        "update ends within its hop); 1 = in the node's own process"))
        declare("worker_niceness", DEFAULT_WORKER_NICENESS, ParameterDescriptor(
            description="nice value added to the DN workers (0-19): an update waits for the control loop on a "
                        "busy machine instead of delaying it; 0 = the monitor's own priority"))
        declare("max_gap_fill", 5, ParameterDescriptor(
            description="lost steps up to this many are bridged by linear interpolation; longer gaps read invalid"))

    def _load_config(self, name: str) -> MonitorConfig:
        window = float(self.get_parameter("window").value) or None
        hop = float(self.get_parameter("hop").value) or None
        method = str(self.get_parameter("method").value)
        problem = method_problem(method) if method else ""
        if problem:
            raise StartupError(f"monitor parameter method: {method!r}: {problem}")
        try:
            config = with_timing(load_config(name), window, hop)
        except ConfigError as error:
            raise StartupError(f"monitor configuration: {error}") from None
        return dataclasses.replace(config, method=method) if method else config

    def _create_io(self) -> None:
        self.dn_publisher = self.create_publisher(DnArray, topics.DN, MONITORING)
        self.cdn_publisher = self.create_publisher(CdnStatus, topics.CDN_STATUS, MONITORING)
        self.alarm_publisher = self.create_publisher(CdnAlarm, topics.CDN_ALARM, EVENT_LOG)
        self.comfort_publisher = self.create_publisher(RideComfort, topics.COMFORT, MONITORING)
        self.comfort: ComfortStream | None = None
        self.diagnostics_publisher = self.create_publisher(DiagnosticArray, topics.DIAGNOSTICS, MONITORING)
        self.create_subscription(VehicleLayout, topics.LAYOUT, self._on_layout, LATCHED)
        self.inputs: dict[str, object] = {}
        self.discovery_timer = self.create_timer(DISCOVERY_PERIOD_S, self._subscribe_offered)
        self._subscribe_offered()
        self.create_timer(1.0, self._publish_diagnostics)

    def _subscribe_offered(self) -> None:
        """Subscribe to each vibration topic whose publishers are known, with the durability they offer."""
        for topic, message_type, callback in ((topics.BODY_ACCELERATIONS, BodyAccelerations, self._on_accelerations),
                                              (topics.MAGNET_FORCES, MagnetForces, self._on_forces)):
            publishers = [] if topic in self.inputs else self.get_publishers_info_by_topic(topic)
            if publishers:
                # lossless: keep-all and reliable, so a slow hop back-pressures instead of dropping samples
                qos = QoSProfile(history=HistoryPolicy.KEEP_ALL, reliability=MONITORING.reliability,
                                 durability=offered_durability(publishers))
                # raw bytes read with NumPy: rclpy's typed path copies every double of a batch in Python
                self.inputs[topic] = self.create_subscription(message_type, topic, callback, qos, raw=True)
                self.get_logger().info(f"subscribed to {topic} ({qos.durability.name.lower()})")
        if len(self.inputs) == 2:
            self.discovery_timer.cancel()

    # ------------------------------------------------------------ input
    def _on_layout(self, message: VehicleLayout) -> None:
        layout = layout_of(message)  # one sample per simulator start: a later one is a new run
        if self.stream is not None:
            self.get_logger().info(f"new vehicle layout ({layout.vehicle}): a new run, monitoring restarts")
            self.last_update = None
            self.stream.monitor.close()
        try:
            config = self.config or self._config_for(layout.vehicle)
            self.stream = StreamMonitor(config, layout, int(self.get_parameter("max_gap_fill").value),
                                        self._workers(), self._worker_niceness())
            self.gap_margin = gap_margin_of(layout, config.gap_margin)
            self.magnet_alarm = (magnet_alarm_of(layout, config.magnets, config.alarm)
                                 if self.stream.monitor.magnets is not None else None)
        except (StartupError, SourceError) as error:
            self._fatal(str(error))
            return
        self.config, self.started_levels, self.receiving = config, False, False
        self.comfort = ComfortStream(1.0 / layout.control_period)
        self.get_logger().info(
            f"monitoring {layout.vehicle}: {len(config.channels)} channels, CDN of "
            f"{len(config.cdn.components)} components, {config.window_s:g} s windows every {config.hop_s:g} s")
        while self.waiting and self.stream is not None:
            kind, queued = self.waiting.popleft()
            self._dispatch(kind, queued)

    def _workers(self) -> int:
        workers = int(self.get_parameter("workers").value)
        if workers < 1:
            raise StartupError(f"monitor parameter workers: {workers}: must be at least 1")
        return workers

    def _worker_niceness(self) -> int:
        niceness = int(self.get_parameter("worker_niceness").value)
        if not 0 <= niceness <= MAX_NICENESS:
            raise StartupError(f"monitor parameter worker_niceness: {niceness}: must be 0 to {MAX_NICENESS}")
        return niceness

    def _config_for(self, vehicle: str) -> MonitorConfig:
        config = self._load_config(vehicle)
        self.config_name = vehicle
        return config

    def _on_accelerations(self, data: bytes) -> None:
        self._receive(ACCELERATIONS, BodyAccelerations, data)

    def _on_forces(self, data: bytes) -> None:
        self._receive(FORCES, MagnetForces, data)

    def _receive(self, kind: str, message_type: type, data: bytes) -> None:
        if self.error:
            return
        try:
            message = codec(message_type).decode(data).nested()
        except CdrError as error:
            self._fatal(f"a {message_type.__name__} message that does not decode ({error}): "
                        "is the simulator built from the same maglev_msgs?", "a message does not decode")
            return
        if self.stream is None:
            self.waiting.append((kind, message))
            return
        self._dispatch(kind, message)

    def _dispatch(self, kind: str, message) -> None:
        arrived = time.monotonic()
        stream = self.stream
        try:
            updates = feed(stream, kind, message)
        except SourceError as error:
            self._fatal(str(error))
            return
        if not self.receiving and stream.first is not None:
            self.receiving = True
            step, first_ns = stream.first
            skipped = stream.counters.skipped
            late = f"; joined late, {skipped} earlier steps skipped up to the hop boundary" if skipped else ""
            self.get_logger().info(f"analysing vibration data from step {step} (t = {first_ns * 1e-9:.3f} s){late}")
        for update in updates:
            self._publish(update)
            self.latency_s.append(time.monotonic() - arrived)
        if kind == ACCELERATIONS:
            self._publish_comfort(message)
        else:
            self._watch_gaps(message)

    def _watch_gaps(self, message: SimpleNamespace) -> None:
        """The gap-margin alarm, sample by sample (a force message without gaps is from an older simulator)."""
        for alarm in feed_gaps(self.gap_margin, message):
            self._announce_gap(alarm)
        if self.magnet_alarm is not None:
            for alarm in feed_magnets(self.magnet_alarm, message):
                self._announce_gap(alarm)

    def _announce_gap(self, alarm: GapAlarm) -> None:
        event = alarm.event
        self.alarm_publisher.publish(CdnAlarm(
            header=ros_header(alarm.stamp_ns, self.stream.layout.vehicle), source=event.source,
            level=int(event.level), previous_level=int(event.previous), value=event.value,
            threshold=alarm.threshold, components_over_threshold=list(alarm.control_points), text=event.text))
        self._log(event, f"(at t = {alarm.stamp_ns * 1e-9:.3f} s of simulated time)")

    def _fatal(self, text: str, reason: str = "configuration does not fit the vehicle") -> None:
        """Input the monitor cannot read (a configuration that does not fit the vehicle, a message
        that does not decode): say what, report, stop (status 2)."""
        self.error = text
        self.get_logger().error(f"cannot monitor: {text}")
        self._publish_diagnostics()
        request_stop(2, reason)

    # ------------------------------------------------------------ output
    def _publish(self, item: StreamUpdate) -> None:
        config, update = self.config, item.update
        frame = self.stream.layout.vehicle
        header = ros_header(item.stamp_ns, frame)
        self.dn_publisher.publish(DnArray(header=header, window_length=config.window_s, channels=[
            ChannelDn(name=name, dn=r.value, valid=r.valid, reason=r.reason, imf_count=len(r.imfs),
                      status=STATUS_CODES[r.status], raw_dn=r.raw)
            for name, r in update.channels.items()]))
        names = [c.channel for c in config.cdn.components]
        self.cdn_publisher.publish(CdnStatus(
            header=header, cdn=update.cdn.value, valid=update.cdn.valid, level=int(update.levels[CDN_SOURCE]),
            component_names=names, component_dn=[update.channels[n].value for n in names],
            component_levels=[int(update.levels[n]) for n in names],
            component_status=[STATUS_CODES[update.channels[n].status] for n in names], reason=update.cdn.reason))
        events = list(update.events)
        if not self.started_levels:
            events = self._initial_events(item) + events
            self.started_levels = True
        for event in events:
            self._announce(event, item, header)
        self.last_update = item

    def _publish_comfort(self, message: SimpleNamespace) -> None:
        """Ride comfort of the carbodies, once per second of sim time."""
        try:
            reports = feed_comfort(self.comfort, message)
        except SourceError as error:
            self._fatal(str(error))
            return
        for report in reports:
            self.comfort_publisher.publish(comfort_message(report, self.stream.layout.vehicle))

    def _initial_events(self, item: StreamUpdate) -> list[AlarmEvent]:
        """Each quantity's level when monitoring starts (so the latched topic always holds a level)."""
        update = item.update
        initial = []
        for source, level in update.levels.items():
            if any(e.source == source for e in update.events):
                continue
            result = update.cdn if source == CDN_SOURCE else update.channels[source]
            state = describe_result(result)
            initial.append(AlarmEvent(source, level, level, result.value,
                                      f"{source} {state}: monitoring started, level {level.name}"))
        return initial

    def _announce(self, event: AlarmEvent, item: StreamUpdate, header: Header) -> None:
        config, update = self.config, item.update
        over = [c.channel for c in config.cdn.components
                if update.channels[c.channel].valid and update.channels[c.channel].value > config.alarm.warning]
        self.alarm_publisher.publish(CdnAlarm(
            header=header, source=ALARM_SOURCE_CDN if event.source == CDN_SOURCE else event.source,
            level=int(event.level), previous_level=int(event.previous), value=event.value,
            threshold=threshold_crossed(config, event), components_over_threshold=over, text=event.text))
        end = item.stamp_ns * 1e-9 + 1.0 / self.config.source_rate_hz  # the last sample's period ends here
        self._log(event, f"(window {end - self.config.window_s:.1f}-{end:.1f} s of simulated time)")

    def _log(self, event: AlarmEvent, where: str) -> None:
        logger = self.get_logger()
        if event.level == event.previous:
            logger.info(f"{event.text} {where}")
            return
        text = (f"{event.source} {'rose' if event.level > event.previous else 'fell'} to {event.level.name}: "
                f"{event.text} {where}")
        # rclpy fixes a call site's severity at its first use: one call per severity
        if event.level == Level.CRITICAL:
            logger.error(text)
        elif event.level == Level.WARNING:
            logger.warning(text)
        else:
            logger.info(text)

    def _publish_diagnostics(self) -> None:
        level, message, values = DiagnosticStatus.OK, "waiting for the vehicle layout", {}
        if self.error:
            level, message = DiagnosticStatus.ERROR, self.error
        elif self.stream is not None:
            values.update(self.stream.counters.as_dict())
            values.update(vehicle=self.stream.layout.vehicle, config=self.config_name,
                          window_s=self.config.window_s, hop_s=self.config.hop_s)
            message = "filling the first window"
            if self.last_update is not None:
                level, message, more = self._health(self.last_update)
                values.update(more)
            level, message = self._with_gap_margin(level, message, values)
        values["queued_before_layout"] = len(self.waiting)
        self.diagnostics_publisher.publish(DiagnosticArray(
            header=Header(stamp=self.get_clock().now().to_msg()),
            status=[DiagnosticStatus(level=level, name="maglev: monitor", message=message,
                                     hardware_id=self.stream.layout.vehicle if self.stream else "",
                                     values=[KeyValue(key=k, value=str(v)) for k, v in values.items()])]))

    def _with_gap_margin(self, level: bytes, message: str, values: dict[str, object]) -> tuple[bytes, str]:
        """The gap margin's and the magnet alarm's levels and largest values join the report; a raised level
        raises it."""
        watches = [("gap margin", "gap_margin", "gap_excursion_max", self.gap_margin)]
        if self.magnet_alarm is not None:
            watches.append(("magnet linearity", "magnet_linearity", "magnet_linearity_max", self.magnet_alarm))
        for label, key, largest, watch in watches:
            watch_level = watch.machine.level
            values.update({f"level.{key}": watch_level.name, largest: f"{watch.largest:.3f}"})
            if watch_level != Level.NORMAL:
                text = f"{label} {watch_level.name} ({watch.machine.last_value:.2f})"
                level, message = max(level, DIAGNOSTIC_LEVELS[watch_level]), f"{text}; {message}"
        return level, message

    def _health(self, item: StreamUpdate) -> tuple[bytes, str, dict[str, object]]:
        update = item.update
        worst = max(update.levels.values())
        cdn = f"CDN {describe_result(update.cdn)}"
        raised = [f"{s} {lvl.name} ({describe_result(update.cdn if s == CDN_SOURCE else update.channels[s])})"
                  for s, lvl in update.levels.items() if lvl > Level.NORMAL]
        message = cdn + (": " + ", ".join(raised) if raised else ": all levels NORMAL")
        values: dict[str, object] = {"sim_time": f"{item.stamp_ns * 1e-9:.3f}", "cdn": update.cdn.value,
                                     "compute_ms_last_hop": f"{update.compute_s * 1e3:.1f}"}
        if self.latency_s:
            values["processing_latency_ms_max"] = f"{max(self.latency_s) * 1e3:.1f}"
        values.update({f"level.{s}": lvl.name for s, lvl in update.levels.items()})
        return DIAGNOSTIC_LEVELS[worst], message, values


def comfort_message(report: ComfortReport, frame: str) -> RideComfort:
    """A comfort report as a ``RideComfort`` message."""
    bodies = report.bodies
    return RideComfort(
        header=ros_header(report.stamp_ns, frame), duration=report.duration_s,
        body_names=[b.body for b in bodies], vertical_rms_1s=[b.vertical_running for b in bodies],
        lateral_rms_1s=[b.lateral_running for b in bodies], vertical_rms_run=[b.vertical_overall for b in bodies],
        lateral_rms_run=[b.lateral_overall for b in bodies], total_rms_run=[b.total_overall for b in bodies],
        comfort_band=[b.band for b in bodies], sperling_vertical=[b.sperling_vertical for b in bodies],
        sperling_lateral=[b.sperling_lateral for b in bodies])


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of ``ros2 run maglev_monitor monitor``."""
    # The events executor: the default one's wait-set rebuild per callback was a third of the node's CPU.
    return run_nodes(lambda _args: [MonitorNode()], argv, executor=EventsExecutor())
