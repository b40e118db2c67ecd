"""Offline DN / CDN analysis of a recorded bag.

``ros2 run maglev_monitor analyze <bag_dir> -o <outdir> [--config hs77|path] [--window S] [--hop S]``

The bag's layout, body accelerations and magnet forces are fed to the pure
:class:`~maglev_monitor.stream.StreamMonitor` in recorded order through the
same message translation as the live ``monitor`` node
(:mod:`maglev_monitor.messages`), so the timeline is the CdnStatus sequence
the node publishes for the same data.  Like the node, messages recorded
before the layout wait for it; unlike the node, a second layout (a restarted
simulator) ends the analysis: one run per report.

Outputs (written to a temporary folder, moved into ``outdir`` only when all
are complete):

- ``timeline.csv``: per hop the window end (sim time), CDN, its level and each
  CDN component's DN, floats at full precision;
- ``summary.json``: vehicle, duration, max CDN and when, time per CDN level,
  alarm changes, bag, configuration, and -- when the bag holds the live
  monitor's ``/maglev/monitor/cdn`` (``ros2 bag record -a``) -- whether the
  offline timeline matches it within 1e-9;
- ``gaps.png``, ``currents.png``, ``accelerations.png``, ``dn_components.png``,
  ``cdn.png`` (0.1 / 0.2 thresholds, WARNING / CRITICAL periods shaded),
  ``comfort.png`` (each carbody's running 1 s ISO 2631-1 weighted RMS against
  the comfort bands; the whole run's values and Sperling's Wz are in
  ``summary.json`` under ``comfort``, computed as the live monitor's
  ``/maglev/monitor/comfort`` is, by :mod:`maglev_monitor.comfort`).
- ``guideway.png`` when the bag holds the guideway node's
  ``/maglev/guideway/spans`` (mid-span deflection and acceleration per span,
  :mod:`maglev_monitor.guideway_figure`).

Exit status: 0; 2 for bad input (bag, topics, configuration), with one line
naming the file and what is wrong; 1 for a failure while analysing or writing.
"""

from __future__ import annotations

import argparse
import csv
import dataclasses
import json
import math
import os
import shutil
import sys
import tempfile
import time
from collections.abc import Callable, Iterator, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, TextIO

import numpy as np

from maglev_bag import BagError, BagReader
from maglev_common import topics

from .alarm import AlarmEvent, Level
from .comfort import COMFORT_BANDS, WD, WK, ComfortValues, record_comfort, running_rms, sperling_rating, weighted
from .config import ConfigError, MonitorConfig, load_config, with_timing
from .critical import FloatArray
from .gap_margin import GapAlarm, GapMargin, gap_margin_of
from .guideway_figure import plot_guideway
from .messages import ACCELERATIONS, FORCES, feed, feed_gaps, layout_of, rows, sample_stamps_ns, samples_in, stamp_ns
from .methods import method_problem
from .rolling import CDN_SOURCE
from .sources import ACCELERATIONS as ACCELERATION_TOPIC
from .sources import Layout, SourceError, bind_accelerations, channels_of, read_accelerations
from .stream import StreamMonitor, StreamUpdate

#: Topics the analysis needs, with their types.
NEEDED = {
    topics.LAYOUT: "maglev_msgs/msg/VehicleLayout",
    topics.SENSORS: "maglev_msgs/msg/SensorFrame",
    topics.BODY_ACCELERATIONS: "maglev_msgs/msg/BodyAccelerations",
    topics.MAGNET_FORCES: "maglev_msgs/msg/MagnetForces",
}
LIVE_TYPE = "maglev_msgs/msg/CdnStatus"  #: the live monitor's output on topics.CDN_STATUS, if recorded
TOLERANCE = 1e-9  #: offline vs live CDN / DN
FIGURES = ("gaps.png", "currents.png", "accelerations.png", "dn_components.png", "cdn.png", "comfort.png")
PROGRESS_PERIOD = 1.0  # s of wall time between progress lines


class InputError(Exception):
    """The bag or the configuration cannot be analysed; the text names the file and what is wrong."""


# ------------------------------------------------------------ reading
@dataclass
class Series:
    """Per-step rows of one kind of sample, first copy of each step (the lockstep simulator re-sends)."""

    rows: dict[int, tuple[int, tuple[FloatArray, ...]]] = field(default_factory=dict)
    columns: tuple[Any, ...] = ()  #: element keys (control point ids, body names) of the first message

    def add(self, step: int, stamp: int, columns: tuple[Any, ...], *values: FloatArray) -> None:
        if step in self.rows:
            return
        if not self.columns:
            self.columns = columns
        if columns == self.columns:  # a changed element list cannot share the arrays: skip it
            self.rows[step] = (stamp, tuple(np.array(v, dtype=float) for v in values))

    def arrays(self) -> tuple[FloatArray, list[FloatArray]]:
        """Times (s) and one ``[steps, elements]`` array per value, in step order."""
        steps = sorted(self.rows)
        if not steps:
            return np.empty(0), []
        times = np.array([self.rows[s][0] for s in steps]) * 1e-9
        width = len(self.rows[steps[0]][1])
        return times, [np.stack([self.rows[s][1][k] for s in steps]) for k in range(width)]


@dataclass(frozen=True)
class LiveStatus:
    """One recorded CdnStatus of the live monitor (the fields the timeline reproduces)."""

    stamp_ns: int
    cdn: float
    valid: bool
    level: int
    component_dn: tuple[float, ...]
    component_levels: tuple[int, ...]


@dataclass
class Analysis:
    """Everything read and computed from one bag."""

    bag: Path
    config_name: str
    config: MonitorConfig
    layout: Layout
    updates: list[StreamUpdate]
    sensors: Series  #: gap, current per control point
    bodies: Series  #: vertical, lateral per body
    body_kinds: tuple[str, ...]
    counters: dict[str, int]
    live: list[LiveStatus] | None  #: None: not recorded
    later_runs: bool  #: the bag holds more than one layout (only the first run was analysed)
    gap_margin: GapMargin | None = None  #: None: the bag's force messages carry no gaps
    gap_alarms: tuple[GapAlarm, ...] = ()

    @property
    def components(self) -> list[str]:
        return [c.channel for c in self.config.cdn.components]


class BagAnalyzer:
    """Feeds deserialized messages, in bag order, to the stream monitor as the monitor node does."""

    def __init__(self, bag: Path, config_name: str | None, window: float | None, hop: float | None,
                 method: str | None = None) -> None:
        self.bag, self.window, self.hop, self.method = bag, window, hop, method
        self.config_name = config_name or ""
        self.config = self._load(config_name) if config_name else None
        self.stream: StreamMonitor | None = None
        self.waiting: list[tuple[str, Any]] = []
        self.updates: list[StreamUpdate] = []
        self.sensors, self.bodies = Series(), Series()
        self.body_kinds: tuple[str, ...] = ()
        self.live: list[LiveStatus] = []
        self.later_runs = False
        self.gap_margin: GapMargin | None = None
        self.gap_alarms: list[GapAlarm] = []

    def _load(self, name: str) -> MonitorConfig:
        problem = method_problem(self.method) if self.method else ""
        if problem:
            raise InputError(f"--method {self.method!r}: {problem}")
        try:
            config = with_timing(load_config(name), self.window, self.hop)
        except ConfigError as error:
            raise InputError(f"monitor configuration: {error}") from None
        return dataclasses.replace(config, method=self.method) if self.method else config

    def take(self, topic: str, message: Any) -> bool:
        """One message; False once the analysis is complete (a second run starts)."""
        if topic == topics.LAYOUT:
            if self.stream is not None:
                self.later_runs = True
                return False
            self._start(message)
        elif topic == topics.SENSORS:
            self.sensors.add(message.step, stamp_ns(message.header), tuple(message.control_point_ids),
                             message.gap, message.current)
        elif topic == topics.CDN_STATUS:
            self.live.append(LiveStatus(stamp_ns(message.header), message.cdn, message.valid, message.level,
                                        tuple(message.component_dn), tuple(message.component_levels)))
        else:
            kind = ACCELERATIONS if topic == topics.BODY_ACCELERATIONS else FORCES
            if kind == ACCELERATIONS:
                self.body_kinds = self.body_kinds or tuple(message.body_kinds)
                self._add_bodies(message)
            if self.stream is None:
                self.waiting.append((kind, message))
            else:
                self._feed(kind, message)
        return True

    def _add_bodies(self, message: Any) -> None:
        """The body accelerations of every sample of a (batched) message."""
        samples = samples_in(message)
        names = tuple(message.body_names)
        try:
            vertical, lateral = rows(message.vertical, samples), rows(message.lateral, samples)
        except SourceError as error:
            raise InputError(f"{self.bag}: {topics.BODY_ACCELERATIONS}: {error}") from None
        for k, stamp in enumerate(sample_stamps_ns(message, samples)):
            self.bodies.add(message.step + k, stamp, names, vertical[k], lateral[k])

    def _start(self, message: Any) -> None:
        layout = layout_of(message)
        self.config = self.config or self._load(layout.vehicle)
        self.config_name = self.config_name or layout.vehicle
        try:
            self.stream = StreamMonitor(self.config, layout)
            self.gap_margin = gap_margin_of(layout, self.config.gap_margin)
        except SourceError as error:
            raise InputError(f"{self.bag}: {error}") from None
        for kind, queued in self.waiting:
            self._feed(kind, queued)
        self.waiting.clear()

    def _feed(self, kind: str, message: Any) -> None:
        try:
            self.updates += feed(self.stream, kind, message)
            if kind == FORCES:
                self.gap_alarms += feed_gaps(self.gap_margin, message)
        except SourceError as error:
            raise InputError(f"{self.bag}: {error}") from None

    def _gaps_seen(self) -> bool:
        """Whether the bag's force messages carried gaps (those recorded before they did carry none)."""
        return self.gap_margin is not None and self.gap_margin.last_step >= 0

    def _gap_note(self) -> str:
        """What the gap margin saw, for a bag too short for a CDN (often a run that ended in contact)."""
        if not self._gaps_seen():
            return ""
        worst = max(self.gap_alarms, key=lambda a: a.event.level, default=None)
        raised = f"{worst.event.level.name} from {seconds(worst.stamp_ns):.3f} s" if worst else "NORMAL throughout"
        return f" (gap margin {raised}, largest excursion {self.gap_margin.largest:.2f})"

    def result(self, live_recorded: bool) -> Analysis:
        if self.stream is None:
            raise InputError(f"{self.bag}: no vehicle layout message on {topics.LAYOUT}")
        if not self.updates:
            fed = self.stream.counters.steps / self.config.source_rate_hz
            raise InputError(f"{self.bag}: {fed:g} s of vibration data, shorter than one "
                             f"{self.config.window_s:g} s window: no DN / CDN to report{self._gap_note()}")
        return Analysis(self.bag, self.config_name, self.config, self.stream.layout, self.updates, self.sensors,
                        self.bodies, self.body_kinds, self.stream.counters.as_dict(),
                        self.live if live_recorded else None, self.later_runs,
                        self.gap_margin if self._gaps_seen() else None, tuple(self.gap_alarms))


def open_bag(path: Path) -> tuple[BagReader, list[str]]:
    """The bag and the topics to read; InputError when a needed one is missing or has the wrong type."""
    reader = BagReader(path)
    recorded = reader.topics
    missing = [name for name in NEEDED if name not in recorded]
    if missing:
        raise InputError(f"{path / 'metadata.yaml'}: the bag has no {', '.join(missing)} "
                         f"(record the simulator's topics, e.g. ros2 bag record -a)")
    for name, type_name in NEEDED.items():
        if recorded[name].type != type_name:
            raise InputError(f"{path / 'metadata.yaml'}: {name} has type {recorded[name].type}, "
                             f"expected {type_name}")
    wanted = list(NEEDED)
    if topics.CDN_STATUS in recorded and recorded[topics.CDN_STATUS].type == LIVE_TYPE:
        wanted.append(topics.CDN_STATUS)
    return reader, wanted


def message_types() -> dict[str, type]:
    """Topic -> message class (imported here: the ROS message packages are needed only to read bags)."""
    from maglev_msgs.msg import BodyAccelerations, CdnStatus, MagnetForces, SensorFrame, VehicleLayout

    return {topics.LAYOUT: VehicleLayout, topics.SENSORS: SensorFrame,
            topics.BODY_ACCELERATIONS: BodyAccelerations, topics.MAGNET_FORCES: MagnetForces,
            topics.CDN_STATUS: CdnStatus}


def deserialized(reader: BagReader, wanted: list[str]) -> Iterator[tuple[str, Any]]:
    """(topic, message) in recorded order; InputError for a message that is not its topic's type."""
    from rclpy.serialization import deserialize_message

    types = message_types()
    for index, raw in enumerate(reader.messages(wanted)):
        try:
            message = deserialize_message(raw.data, types[raw.topic])
        except Exception as error:  # rclpy raises bare exceptions for malformed CDR
            raise InputError(f"{reader.path}: message {index} on {raw.topic} is not a valid "
                             f"{NEEDED.get(raw.topic, LIVE_TYPE)} ({error})") from None
        yield raw.topic, message


class Progress:
    """Progress lines on stderr, at most one per PROGRESS_PERIOD of wall time."""

    def __init__(self, total: int, stream: TextIO | None) -> None:
        self.total, self.stream = max(1, total), stream
        self.started = self.shown = time.monotonic()
        self.lines = 0

    def show(self, done: int, analyzer: BagAnalyzer, final: bool = False) -> None:
        """A line every PROGRESS_PERIOD; the final one only after others (a short bag stays quiet)."""
        now = time.monotonic()
        if self.stream is None or (now - self.shown < PROGRESS_PERIOD if not final else not self.lines):
            return
        self.shown, self.lines = now, self.lines + 1
        self.stream.write(f"analyze: {done}/{self.total} messages ({100 * done / self.total:.0f} %), "
                          f"{len(analyzer.updates)} hops, {now - self.started:.1f} s\n")
        self.stream.flush()


def analyze(bag: Path, config: str | None = None, window: float | None = None, hop: float | None = None,
            progress: TextIO | None = None, method: str | None = None) -> Analysis:
    """Read ``bag`` and compute its DN / CDN timeline (InputError / BagError for bad input)."""
    reader, wanted = open_bag(bag)
    analyzer = BagAnalyzer(bag, config, window, hop, method)
    bar = Progress(sum(reader.topics[name].message_count for name in wanted), progress)
    done = 0
    for topic, message in deserialized(reader, wanted):
        if not analyzer.take(topic, message):
            break
        done += 1
        if done % 500 == 0:
            bar.show(done, analyzer)
    bar.show(done, analyzer, final=True)
    return analyzer.result(topics.CDN_STATUS in wanted)


# ------------------------------------------------------------ results
def seconds(stamp: int) -> float:
    """ns -> s (a true division: 4_999_000_000 -> 4.999, not 4.9990000000000006)."""
    return stamp / 1e9


def timeline_rows(analysis: Analysis) -> tuple[list[str], list[list[Any]]]:
    """Header and rows of timeline.csv: one per hop."""
    names = analysis.components
    header = ["time_s", "step", "cdn", "cdn_valid", "level", *names]
    rows = [[seconds(u.stamp_ns), u.step, u.update.cdn.value, u.update.cdn.valid,
             u.update.levels[CDN_SOURCE].name, *(u.update.channels[n].value for n in names)]
            for u in analysis.updates]
    return header, rows


def write_timeline(analysis: Analysis, path: Path) -> None:
    header, rows = timeline_rows(analysis)
    with open(path, "w", newline="", encoding="utf-8") as stream:
        writer = csv.writer(stream)
        writer.writerow(header)
        writer.writerows(rows)  # csv writes repr(float): the values round-trip exactly


def _close(a: float, b: float) -> bool:
    return (math.isnan(a) and math.isnan(b)) or abs(a - b) <= TOLERANCE


def compare_live(analysis: Analysis) -> dict[str, Any]:
    """Whether the offline timeline equals the recorded live CdnStatus sequence (stamps, levels, values)."""
    if analysis.live is None:
        return {"recorded": False}
    offline = {u.stamp_ns: u.update for u in analysis.updates}
    names = analysis.components
    problems: list[str] = []
    largest = 0.0
    for status in analysis.live:
        update = offline.get(status.stamp_ns)
        when = f"t = {seconds(status.stamp_ns):.3f} s"
        if update is None:
            problems.append(f"{when}: live status without an offline hop")
            continue
        values = [(update.cdn.value, status.cdn)] + list(zip((update.channels[n].value for n in names),
                                                             status.component_dn, strict=False))
        finite = [abs(a - b) for a, b in values if math.isfinite(a) and math.isfinite(b)]
        largest = max([largest, *finite])
        if not all(_close(a, b) for a, b in values) or len(status.component_dn) != len(names):
            problems.append(f"{when}: CDN / DN differ by more than {TOLERANCE:g}")
        levels = (int(update.levels[CDN_SOURCE]), *(int(update.levels[n]) for n in names))
        if (update.cdn.valid, levels) != (status.valid, (status.level, *status.component_levels)):
            problems.append(f"{when}: validity or levels differ")
    if len(analysis.live) != len(offline):
        problems.append(f"{len(analysis.live)} live statuses, {len(offline)} offline hops")
    return {"recorded": True, "live_statuses": len(analysis.live), "matches": not problems,
            "tolerance": TOLERANCE, "max_abs_difference": largest, "problems": problems[:20]}


def _event_record(stamp: int, event: AlarmEvent) -> dict[str, Any]:
    return {"time_s": seconds(stamp), "source": event.source, "from": event.previous.name,
            "to": event.level.name, "value": _number(event.value), "text": event.text}


def _number(value: float) -> float | None:
    """JSON has no NaN: an invalid value is null."""
    return value if math.isfinite(value) else None


def summary(analysis: Analysis) -> dict[str, Any]:
    """The content of summary.json."""
    config, updates = analysis.config, analysis.updates
    period = 1.0 / config.source_rate_hz
    valid = [u for u in updates if u.update.cdn.valid]
    peak = max(valid, key=lambda u: u.update.cdn.value, default=None)
    per_level = {level.name: 0.0 for level in Level}
    for u in updates:  # each hop's level holds until the next hop
        per_level[u.update.levels[CDN_SOURCE].name] += config.hop_s
    steps = sorted(analysis.bodies.rows)
    return {
        "bag": str(analysis.bag.resolve()),
        "vehicle": analysis.layout.vehicle,
        "config": {"name": analysis.config_name, "window_s": config.window_s, "hop_s": config.hop_s,
                   "source_rate_hz": config.source_rate_hz, "cdn_rule": config.cdn.rule, "method": config.method,
                   "components": analysis.components,
                   "thresholds": {"warning": config.alarm.warning, "critical": config.alarm.critical,
                                  "hysteresis": config.alarm.hysteresis}},
        "duration_s": (steps[-1] - steps[0] + 1) * period,  # of recorded vibration data
        "end_time_s": seconds(analysis.bodies.rows[steps[-1]][0]) + period,
        "hops": len(updates),
        "stream": analysis.counters,
        "max_cdn": None if peak is None else {
            "value": peak.update.cdn.value, "time_s": seconds(peak.stamp_ns),
            "window_start_s": seconds(peak.stamp_ns) + period - config.window_s,
            "level": peak.update.levels[CDN_SOURCE].name,
            "components": {n: {"dn": peak.update.channels[n].value, "status": peak.update.channels[n].status,
                               "reason": peak.update.channels[n].reason} for n in analysis.components}},
        "windows_per_status": _status_counts(updates),
        "time_per_level_s": per_level,
        "alarm_changes": [_event_record(u.stamp_ns, e) for u in updates for e in u.update.events
                          if e.level != e.previous],
        "live_monitor": compare_live(analysis),
        "later_runs_ignored": analysis.later_runs,
        "comfort": comfort_summary(analysis),
        "gap_margin": None if analysis.gap_margin is None else {
            "largest_excursion": analysis.gap_margin.largest,
            "changes": [{**_event_record(a.stamp_ns, a.event), "control_points": list(a.control_points)}
                        for a in analysis.gap_alarms]},
    }


# ------------------------------------------------------------ ride comfort
def carbody_signals(analysis: Analysis) -> tuple[FloatArray, dict[str, tuple[FloatArray, FloatArray]]]:
    """Times (s) and (vertical, lateral) accelerations of every carbody of the bag, in step order."""
    times, values = analysis.bodies.arrays()
    kinds = analysis.body_kinds
    signals = {name: (values[0][:, k], values[1][:, k]) for k, name in enumerate(analysis.bodies.columns)
               if values and k < len(kinds) and kinds[k] == "carbody"}
    return times, signals


def comfort_values(analysis: Analysis) -> list[ComfortValues]:
    """Each carbody's whole-run ride comfort (the live monitor's last report, if it ended on a second)."""
    rate = analysis.config.source_rate_hz
    _, signals = carbody_signals(analysis)
    return [record_comfort(name, v, y, rate) for name, (v, y) in signals.items()]


def comfort_summary(analysis: Analysis) -> dict[str, Any]:
    """summary.json's ``comfort``: per carbody the whole run's weighted RMS, band, Sperling index."""
    return {c.body: {"vertical_rms": c.vertical_overall, "lateral_rms": c.lateral_overall,
                     "total_rms": c.total_overall, "band": c.band,
                     "sperling_vertical": _number(c.sperling_vertical),
                     "sperling_lateral": _number(c.sperling_lateral),
                     "sperling_rating": {"vertical": sperling_rating(c.sperling_vertical),
                                         "lateral": sperling_rating(c.sperling_lateral)}}
            for c in comfort_values(analysis)}


def _comfort(analysis: Analysis, path: Path) -> None:
    """Running 1 s weighted RMS of each carbody, vertical (Wk) and lateral (Wd), over the comfort bands."""
    import matplotlib.pyplot as plt

    rate = analysis.config.source_rate_hz
    times, signals = carbody_signals(analysis)
    fig, axes = plt.subplots(max(1, len(signals)), 1, figsize=(9, 3.6 * max(1, len(signals))), squeeze=False)
    for ax, (name, (v, y)) in zip(axes[:, 0], signals.items(), strict=False):
        for signal, weighting, label in ((v, WK, "vertical (Wk)"), (y, WD, "lateral (Wd)")):
            ax.plot(times, running_rms(weighted(weighting, signal, rate), rate), linewidth=1.0, label=label)
        for low, _high, band in COMFORT_BANDS[1:3]:
            ax.axhline(low, color="grey", linestyle=":", linewidth=0.8)
            ax.text(times[0] if times.size else 0.0, low, f" {band} from {low:g}", fontsize=7, va="bottom",
                    color="grey")
        whole = record_comfort(name, v, y, rate)
        ax.set_title(f"{name}: running 1 s weighted RMS; whole run {whole.vertical_overall:.3f} / "
                     f"{whole.lateral_overall:.3f} m/s² ({whole.band}), Sperling Wz "
                     f"{whole.sperling_vertical:.2f} / {whole.sperling_lateral:.2f}", fontsize=9)
        ax.set_ylabel("m/s²")
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize=8)
    axes[-1, 0].set_xlabel("simulation time (s)")
    _save(fig, path)


def _status_counts(updates) -> dict[str, dict[str, int]]:
    """Per channel, how many windows had each DN status (why the DN was what it was)."""
    counts: dict[str, dict[str, int]] = {}
    for u in updates:
        for name, r in u.update.channels.items():
            counts.setdefault(name, {}).setdefault(r.status, 0)
            counts[name][r.status] += 1
    return counts


# ------------------------------------------------------------ figures
def _level_periods(analysis: Analysis, level: Level) -> list[tuple[float, float]]:
    """(start, end) s of the hops whose CDN level is ``level``: a level holds from its hop to the next."""
    hop = analysis.config.hop_s
    return [(seconds(u.stamp_ns), seconds(u.stamp_ns) + hop) for u in analysis.updates
            if u.update.levels[CDN_SOURCE] == level]


def _per_kind(analysis: Analysis, index: int, scale: float, unit: str, title: str, path: Path) -> None:
    """Levitation and guidance panels of one SensorFrame field, one line per control point."""
    import matplotlib.pyplot as plt

    times, values = analysis.sensors.arrays()
    kinds = {p.id: p.kind for p in analysis.layout.control_points}
    columns = [kinds.get(i, "") for i in analysis.sensors.columns]
    fig, axes = plt.subplots(2, 1, figsize=(9, 6), sharex=True)
    for ax, kind in zip(axes, ("levitation", "guidance"), strict=True):
        picked = [k for k, c in enumerate(columns) if c == kind]
        if values and picked:
            ax.plot(times, values[index][:, picked] * scale, linewidth=0.6, alpha=0.7)
        ax.set_ylabel(f"{kind} ({unit})")
        ax.set_title(f"{title}, {kind} ({len(picked)} control points)", fontsize=10)
        ax.grid(True, alpha=0.3)
    axes[-1].set_xlabel("simulation time (s)")
    _save(fig, path)


def _accelerations(analysis: Analysis, path: Path) -> None:
    """The monitored acceleration channels' signals (as the monitor reads them), one panel each."""
    import matplotlib.pyplot as plt

    times, values = analysis.bodies.arrays()
    channels = channels_of(analysis.config, ACCELERATION_TOPIC)
    signals = {}
    if values and channels:
        bindings = bind_accelerations(analysis.config, analysis.bodies.columns, analysis.body_kinds)
        signals = read_accelerations(bindings, values[0], values[1])
    fig, axes = plt.subplots(max(1, len(signals)), 1, figsize=(9, 1.6 + 1.4 * max(1, len(signals))),
                             sharex=True, squeeze=False)
    for ax, (name, signal) in zip(axes[:, 0], signals.items(), strict=False):
        ax.plot(times, signal, linewidth=0.6)
        ax.set_title(name, fontsize=9)
        ax.set_ylabel("m/s²")
        ax.grid(True, alpha=0.3)
    axes[-1, 0].set_xlabel("simulation time (s)")
    _save(fig, path)


def _thresholds(ax, analysis: Analysis) -> None:
    alarm = analysis.config.alarm
    for value, style, label in ((alarm.warning, ":", "warning"), (alarm.critical, "--", "critical")):
        ax.axhline(value, color="grey", linestyle=style, linewidth=0.9, label=f"{label} {value:g}")


def _dn_components(analysis: Analysis, path: Path) -> None:
    import matplotlib.pyplot as plt

    times = [seconds(u.stamp_ns) for u in analysis.updates]
    fig, ax = plt.subplots(figsize=(9, 4.5))
    for name in analysis.components:
        ax.plot(times, [u.update.channels[name].value for u in analysis.updates], "o-", markersize=3,
                linewidth=1, label=name)
    _thresholds(ax, analysis)
    ax.set_xlabel("window end, simulation time (s)")
    ax.set_ylabel("DN")
    ax.set_title(f"DN per CDN component ({analysis.config.window_s:g} s windows)", fontsize=10)
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=7, ncol=2)
    _save(fig, path)


def _cdn(analysis: Analysis, path: Path) -> None:
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(9, 4))
    for level, color in ((Level.WARNING, "orange"), (Level.CRITICAL, "red")):
        for k, (start, end) in enumerate(_level_periods(analysis, level)):
            ax.axvspan(start, end, color=color, alpha=0.18, linewidth=0, label=level.name if k == 0 else None)
    alarm = analysis.config.alarm
    ax.axhspan(alarm.warning, alarm.critical, color="orange", alpha=0.06)
    _thresholds(ax, analysis)
    ax.plot([seconds(u.stamp_ns) for u in analysis.updates], [u.update.cdn.value for u in analysis.updates],
            "o-", color="black", markersize=3, linewidth=1.2, label="CDN")
    ax.set_xlabel("window end, simulation time (s)")
    ax.set_ylabel("CDN")
    ax.set_title(f"CDN of {analysis.layout.vehicle} ({analysis.config.cdn.rule})", fontsize=10)
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=8)
    _save(fig, path)


def _save(fig, path: Path) -> None:
    import matplotlib.pyplot as plt

    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def plot(analysis: Analysis, outdir: Path) -> list[Path]:
    """The figures of FIGURES."""
    import matplotlib

    matplotlib.use("Agg")
    makers: dict[str, Callable[[Path], None]] = {
        "gaps.png": lambda p: _per_kind(analysis, 0, 1e3, "mm", "air gap", p),
        "currents.png": lambda p: _per_kind(analysis, 1, 1.0, "A", "coil current", p),
        "accelerations.png": lambda p: _accelerations(analysis, p),
        "dn_components.png": lambda p: _dn_components(analysis, p),
        "cdn.png": lambda p: _cdn(analysis, p),
        "comfort.png": lambda p: _comfort(analysis, p),
    }
    for name in FIGURES:
        makers[name](outdir / name)
    return [outdir / name for name in FIGURES]


def write_outputs(analysis: Analysis, outdir: Path) -> dict[str, Any]:
    """All outputs into a temporary folder beside ``outdir``, then moved in: all or nothing."""
    if outdir.exists() and not outdir.is_dir():
        raise InputError(f"{outdir}: exists and is not a folder")
    outdir.parent.mkdir(parents=True, exist_ok=True)
    staging = Path(tempfile.mkdtemp(prefix=f".{outdir.name}.", dir=outdir.parent))
    try:
        write_timeline(analysis, staging / "timeline.csv")
        report = summary(analysis)
        (staging / "summary.json").write_text(json.dumps(report, indent=2) + "\n", encoding="utf-8")
        plot(analysis, staging)
        plot_guideway(analysis.bag, staging)  # guideway.png, when the guideway node's spans were recorded
        if outdir.exists():
            for item in staging.iterdir():
                os.replace(item, outdir / item.name)
            staging.rmdir()
        else:
            os.replace(staging, outdir)
    finally:
        shutil.rmtree(staging, ignore_errors=True)
    return report


# ------------------------------------------------------------ command line
def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="ros2 run maglev_monitor analyze", description=__doc__.split("\n\n")[0])
    parser.add_argument("bag", type=Path, help="bag directory (ros2 bag record of the simulator's topics)")
    parser.add_argument("-o", "--output", required=True, type=Path, help="output folder (CSV, JSON, PNG)")
    parser.add_argument("--config", default=None,
                        help="packaged monitor configuration (hs77, ls20) or YAML path; default: the layout's vehicle")
    parser.add_argument("--window", type=float, default=None, help="s, rolling window (default: configuration's)")
    parser.add_argument("--hop", type=float, default=None, help="s, time between updates (default: configuration's)")
    parser.add_argument("--method", default=None, help="DN method (default: configuration's; as the monitor's)")
    return parser


def _report_line(report: dict[str, Any], outdir: Path) -> str:
    peak = report["max_cdn"]
    text = f"{report['hops']} hops of {report['vehicle']}"
    text += f", max CDN {peak['value']:.3f} at {peak['time_s']:.3f} s" if peak else ", no valid CDN"
    for body, comfort in report["comfort"].items():
        text += (f", {body} comfort {comfort['total_rms']:.3f} m/s² ({comfort['band']}), Sperling Wz "
                 f"{comfort['sperling_vertical'] or math.nan:.2f} / {comfort['sperling_lateral'] or math.nan:.2f}")
    live = report["live_monitor"]
    if live["recorded"]:
        text += ", live monitor " + ("matched" if live["matches"] else "DIFFERS: " + "; ".join(live["problems"][:3]))
    return f"{text} -> {outdir}"


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of ``ros2 run maglev_monitor analyze``."""
    args = build_parser().parse_args(argv)
    try:
        analysis = analyze(args.bag, args.config, args.window, args.hop, progress=sys.stderr, method=args.method)
        report = write_outputs(analysis, args.output)
    except (InputError, BagError) as error:
        print(f"error: {error}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("error: interrupted, nothing written", file=sys.stderr)
        return 130
    except Exception as error:  # a failure of the analysis itself: one line, no traceback
        print(f"error: analysis failed: {type(error).__name__}: {error}", file=sys.stderr)
        return 1
    print(_report_line(report, args.output))
    return 0


if __name__ == "__main__":
    sys.exit(main())
