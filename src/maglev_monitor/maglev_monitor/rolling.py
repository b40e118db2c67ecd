"""Rolling-window DN/CDN monitor, independent of ROS.

Samples arrive per channel at the source rate.  Each channel keeps the last
window (default 8 s) in a ring buffer; every hop (default 1 s) each window
is low-pass filtered and decimated to the channel's configured rate, its DN
computed, the CDN combined from the component DNs, and every quantity's
alarm state machine advanced.  A ROS node only has to map message fields to
channel names and publish the returned updates.

The channels' DNs are independent, so ``workers`` > 1 analyses them in that
many worker processes, and the surrogate DNs of a window's significance test
with them (the monitor node uses the machine's cores, so an update finishes
within its hop); the results are the same as in one process. The workers
can run at a lower scheduling priority (``worker_niceness``): an update is a
burst of work every hop, and on a busy machine it should wait for the control
loop it watches, not the other way round.
"""

from __future__ import annotations

import dataclasses
import multiprocessing
import multiprocessing.forkserver
import os
import signal
import sys
import time as _time
from collections.abc import Mapping
from concurrent.futures import Executor, Future, ProcessPoolExecutor
from dataclasses import dataclass
from fractions import Fraction
from functools import lru_cache
from itertools import chain

import numpy as np
from numpy.typing import ArrayLike
from scipy.signal import resample_poly

from .alarm import AlarmEvent, AlarmStateMachine, Level
from .cdn import CdnResult, combine
from .config import MonitorConfig, load_config
from .critical import FloatArray
from .dn import NOT_SIGNIFICANT, DnParams, DnResult, check_window, compile_kernels
from .linearity import MAGNET_KEYS, MAGNET_SOURCE, MagnetLayout, magnet_value
from .methods import DnMethod, SurrogateTest, decides

#: Source name of the CDN in alarm events and level maps.
CDN_SOURCE = "CDN"


class RingBuffer:
    """Fixed-capacity float buffer keeping the most recent samples."""

    def __init__(self, capacity: int) -> None:
        if capacity <= 0:
            raise ValueError(f"capacity must be > 0, got {capacity}")
        self._data = np.full(capacity, np.nan)
        self._head = 0  # next write position
        self.count = 0  #: total samples ever written

    @property
    def capacity(self) -> int:
        return self._data.size

    @property
    def full(self) -> bool:
        return self.count >= self.capacity

    def extend(self, samples: ArrayLike) -> None:
        x = np.asarray(samples, dtype=float).ravel()[-self.capacity:]
        n = x.size
        first = min(n, self.capacity - self._head)
        self._data[self._head:self._head + first] = x[:first]
        self._data[:n - first] = x[first:]
        self._head = (self._head + n) % self.capacity
        self.count += np.asarray(samples).size

    def values(self) -> FloatArray:
        """Stored samples, oldest first (fewer than capacity until full)."""
        ordered = np.roll(self._data, -self._head)
        return ordered[-min(self.count, self.capacity):] if self.count else ordered[:0]


def decimate(x: FloatArray, source_rate: float, target_rate: float) -> FloatArray:
    """Anti-aliased rate change by a polyphase FIR (no-op at equal rates).

    The mean is removed first and the ends are padded by a fitted line, so a
    DC offset or trend does not ring into the window ends (the DN ignores
    the mean anyway).
    """
    if target_rate == source_rate:
        return x
    ratio = Fraction(target_rate / source_rate).limit_denominator(10_000)
    return resample_poly(x - x.mean(), ratio.numerator, ratio.denominator, padtype="line")


@dataclass(frozen=True)
class MonitorUpdate:
    """Everything computed at one hop."""

    time: float  #: s, time just after the window's last sample
    channels: dict[str, DnResult]
    cdn: CdnResult
    levels: dict[str, Level]  #: per channel and CDN_SOURCE, after this hop
    events: tuple[AlarmEvent, ...]  #: level changes at this hop
    compute_s: float  #: wall time spent on this hop


class Monitor:
    """Rolling DN per channel, CDN and alarms, fed blocks of samples."""

    def __init__(self, config: MonitorConfig | None = None, start_time: float = 0.0, workers: int = 1,
                 worker_niceness: int = 0, magnets: MagnetLayout | None = None) -> None:
        if workers < 1:
            raise ValueError(f"workers must be at least 1, got {workers}")
        if not 0 <= worker_niceness <= MAX_NICENESS:
            raise ValueError(f"worker_niceness must be 0 to {MAX_NICENESS}, got {worker_niceness}")
        self.config = config or load_config()
        self.start_time = start_time
        self.workers = workers
        self.worker_niceness = worker_niceness
        self._pool: Executor | None = None
        n = self.config.window_samples
        self._buffers = {c.name: RingBuffer(n) for c in self.config.channels}
        self.method = DnMethod(self.config.method)
        # the magnet value (method part 'magnet'): every point's gap, current and force over the window
        self.magnets = magnets if self.method.uses_magnets else None
        self._magnet_buffers = {} if self.magnets is None else {
            key: [RingBuffer(n) for _ in range(self.magnets.points)] for key in MAGNET_KEYS}
        sources = [c.name for c in self.config.channels] + [CDN_SOURCE]
        self._alarms = {s: AlarmStateMachine(s, self.config.alarm) for s in sources}
        self.samples_seen = 0
        self._passes_in_a_row = dict.fromkeys(self._buffers, 0)

    @property
    def levels(self) -> dict[str, Level]:
        return {s: m.level for s, m in self._alarms.items()}

    def push(self, samples: Mapping[str, ArrayLike]) -> list[MonitorUpdate]:
        """Append equal-length sample blocks per channel; return completed hops.

        A configured channel absent from ``samples`` is filled with NaN, so
        its DN reads invalid ('non-finite') until the window is clean again.
        With the ``magnet`` method part, ``samples`` may also hold the blocks
        ``magnet_gap``, ``magnet_current`` and ``magnet_force`` (samples x
        control points of the layout), read likewise.
        """
        magnet_blocks = {k: samples[k] for k in MAGNET_KEYS if k in samples}
        blocks = self._blocks({k: v for k, v in samples.items() if k not in MAGNET_KEYS})
        total = next(iter(blocks.values())).size if blocks else 0
        updates: list[MonitorUpdate] = []
        done = 0
        while done < total:
            step = min(total - done, self.samples_to_next_hop())
            for name, buf in self._buffers.items():
                buf.extend(blocks[name][done:done + step])
            self._extend_magnets(magnet_blocks, done, step)
            done += step
            self.samples_seen += step
            if self._at_hop():
                updates.append(self.evaluate())
        return updates

    def evaluate(self) -> MonitorUpdate:
        """DN, CDN and alarms over the current windows."""
        t0 = _time.perf_counter()
        now = self.start_time + self.samples_seen / self.config.source_rate_hz
        magnet = self._magnet_result()
        dns = self._channel_dns(magnet)
        cfg = self.config.cdn
        cdn = combine(dns, cfg.components, cfg.rule, cfg.min_components)
        if magnet is not None:
            cdn = with_magnet(cdn, magnet)
            dns = {**dns, MAGNET_SOURCE: magnet}
        results: dict[str, DnResult | CdnResult] = {**dns, CDN_SOURCE: cdn}
        events = []  # the magnet value alarms on its own, faster (maglev_monitor.magnet_alarm)
        for source, machine in self._alarms.items():
            r = results[source]
            event = machine.update(r.value, r.valid, r.reason, now)
            if event is not None:
                events.append(event)
        return MonitorUpdate(now, dns, cdn, self.levels, tuple(events),
                             _time.perf_counter() - t0)

    def _extend_magnets(self, blocks: Mapping[str, ArrayLike], start: int, count: int) -> None:
        """Append rows start..start+count of the magnet blocks (NaN where a block is absent)."""
        for key, buffers in self._magnet_buffers.items():
            block = blocks.get(key)
            rows = (np.full((count, len(buffers)), np.nan) if block is None
                    else np.asarray(block, dtype=float).reshape(-1, len(buffers))[start:start + count])
            for k, buf in enumerate(buffers):
                buf.extend(rows[:, k])

    def _magnet_result(self) -> DnResult | None:
        """The magnet value over the window; None without the magnet part or a magnet layout (a monitor of
        channels alone: its DNs are not gated), invalid while the window lacks magnet data."""
        if self.magnets is None:
            return None
        blocks = (np.column_stack([b.values() for b in self._magnet_buffers[k]]) for k in MAGNET_KEYS)
        value, reason = magnet_value(self.magnets, self.config.magnets, *blocks)
        if not np.isfinite(value):
            return DnResult.invalid(reason)
        return DnResult(value, True, reason, raw=value)

    def _channel_dns(self, magnet: DnResult | None = None) -> dict[str, DnResult]:
        """Each channel's DN: windows checked and decimated here, the analyses in the pool if there is one.

        With the magnet part, a window whose magnets keep a linear law (magnet
        value below the gate) has no DN worth computing: every channel reads 0,
        not significant, whatever intra-wave modulation its linear modes show.
        """
        results: dict[str, DnResult] = {}
        jobs: dict[str, tuple] = {}
        gate = self.config.magnets.gate
        for channel in self.config.channels:
            x = self._buffers[channel.name].values()
            reason = check_window(x, self.config.dn)  # on raw samples: flatness is scale-relative
            if not reason and channel.noise_floor > 0.0:
                rms = float(np.std(x))
                if rms < channel.noise_floor:
                    reason = f"quiet: RMS {rms:.3g} below the noise floor {channel.noise_floor:g}"
            if reason:
                results[channel.name] = DnResult.invalid(reason)
            elif magnet is not None and magnet.valid and magnet.value < gate:
                results[channel.name] = DnResult(0.0, True, f"magnets within a linear law (magnet value "
                                                 f"{magnet.value:.3f} < {gate:g})", status=NOT_SIGNIFICANT)
            else:
                x = decimate(x, self.config.source_rate_hz, channel.rate_hz)
                jobs[channel.name] = (self.config.method, x, channel.rate_hz, self.config.dn, channel.band_hz)
        if self.workers > 1 and jobs:
            analysed = self._analyse_in_pool(jobs)
        else:
            analysed = {name: self.method(*job[1:]) for name, job in jobs.items()}
        return {c.name: self._persistent(c.name, results.get(c.name) or analysed[c.name])
                for c in self.config.channels}

    def _analyse_in_pool(self, jobs: dict[str, tuple]) -> dict[str, DnResult]:
        """The channels' DNs in the workers, and the surrogate DNs of their tests too.

        A window that needs the surrogate test costs up to 20 DNs.  Its worker
        takes the first ``SURROGATES_IN_TURN`` surrogates itself (most linear
        windows fail there, wasting nothing); a window still standing is one
        that may pass all 19, the slowest update, so its other surrogates are
        split over all the workers.  The test reads the surrogate DNs in order
        and stops where the sequential test stops: results equal one process's.
        """
        pool = self._executor()
        screens = {name: pool.submit(_screen, *job) for name, job in jobs.items()}
        analysed: dict[str, DnResult] = {}
        pending: dict[str, tuple[SurrogateTest, list[DnResult], list[Future]]] = {}
        for name, future in screens.items():
            screened = future.result()
            if isinstance(screened, DnResult):
                analysed[name] = screened
                continue
            test, first = screened
            rest = test.surrogates[len(first):]
            size = -(-len(rest) // self.workers)
            method, fs = jobs[name][0], jobs[name][2]
            pending[name] = (test, first, [pool.submit(_surrogate_dns, method, rest[k:k + size], fs, test.own,
                                                       test.stop_at) for k in range(0, len(rest), size)])
        for name, (test, first, chunks) in pending.items():
            analysed[name] = test.verdict(chain(first, *(chunk.result() for chunk in chunks)))
            for chunk in chunks:
                chunk.cancel()
        return analysed

    def _persistent(self, name: str, result: DnResult) -> DnResult:
        """``result``, unless it passed the surrogate test for fewer windows in a row than ``surrogate_persist``.

        Under the linear null hypothesis each tested window passes by chance
        (p = 0.05 for the rank test of 19 surrogates); a nonlinear vibration
        lasts, and with overlapping windows passes window after window.
        """
        passes = self._passes_in_a_row[name] = self._passes_in_a_row[name] + 1 if result.significant else 0
        needed = self.config.dn.surrogate_persist
        if not result.significant or passes >= needed:
            return result
        return dataclasses.replace(result, value=0.0, status=NOT_SIGNIFICANT, significant=False, reason=(
            f"{result.reason}; not yet significant: passed {passes} window(s) in a row of the {needed} needed"))

    def _executor(self) -> Executor:
        if self._pool is None:
            # forkserver: a process with DDS threads must not fork its workers
            self._pool = ProcessPoolExecutor(self.workers, mp_context=multiprocessing.get_context("forkserver"),
                                             initializer=_start_worker, initargs=(self.worker_niceness,))
        return self._pool

    def close(self) -> None:
        """End the worker processes (if any); the monitor may still be used, in one process."""
        if self._pool is not None:
            self._pool.shutdown(wait=True, cancel_futures=True)
            self._pool = None
        self.workers = 1

    def _blocks(self, samples: Mapping[str, ArrayLike]) -> dict[str, FloatArray]:
        unknown = sorted(set(samples) - set(self._buffers))
        if unknown:
            raise ValueError(f"unknown channel(s): {', '.join(unknown)}")
        arrays = {k: np.atleast_1d(np.asarray(v, dtype=float)).ravel()
                  for k, v in samples.items()}
        sizes = {a.size for a in arrays.values()}
        if len(sizes) > 1:
            raise ValueError(f"channel blocks differ in length: {sorted(sizes)}")
        n = sizes.pop() if sizes else 0
        return {name: arrays.get(name, np.full(n, np.nan)) for name in self._buffers}

    def samples_to_next_hop(self) -> int:
        """Samples still to push before the next update (the first needs a full window)."""
        window, hop = self.config.window_samples, self.config.hop_samples
        if self.samples_seen < window:
            return window - self.samples_seen
        return hop - (self.samples_seen - window) % hop

    def _at_hop(self) -> bool:
        window, hop = self.config.window_samples, self.config.hop_samples
        return self.samples_seen >= window and (self.samples_seen - window) % hop == 0


def with_magnet(cdn: CdnResult, magnet: DnResult) -> CdnResult:
    """The CDN with the magnet value as a component that is not diluted: the larger of the two.

    The DN components average; the magnets are where a maglev vehicle is
    nonlinear, so their value raises the CDN alone.
    """
    if not magnet.valid:
        return dataclasses.replace(cdn, reason="; ".join(r for r in (cdn.reason, f"{MAGNET_SOURCE}: {magnet.reason}")
                                                        if r))
    if cdn.valid and cdn.value >= magnet.value:
        return dataclasses.replace(cdn, used=(*cdn.used, MAGNET_SOURCE))
    return dataclasses.replace(cdn, value=magnet.value, valid=True, used=(*cdn.used, MAGNET_SOURCE))


#: The lowest priority a worker can take (POSIX nice values run from 0, the default, to 19).
MAX_NICENESS = 19

#: What the forkserver imports before it forks a worker: the DN code and its compiled loops.
WORKER_PRELOAD = "maglev_monitor.worker_preload"


def prepare_workers() -> None:
    """Start the server that forks the DN workers, with the DN code and its compiled loops loaded.

    Otherwise the first update of a run starts the workers, and each spends seconds of CPU on
    imports and on loading the loops while the network it watches runs on the same cores. A
    worker forked from the prepared server starts in milliseconds. Returns once the server is
    ready (its first fork has run); a server already running is used as it is.
    """
    context = multiprocessing.get_context("forkserver")
    context.set_forkserver_preload([WORKER_PRELOAD])
    multiprocessing.forkserver.ensure_running()
    first = context.Process(target=_nothing)
    first.start()
    first.join()


def _nothing() -> None:
    """The first fork of a prepared server: it runs once the server has imported its preload."""


def _start_worker(niceness: int = 0) -> None:
    """A worker ignores Ctrl-C: the monitor that owns it ends it (a terminal sends SIGINT to the whole group).

    It lowers its priority by ``niceness`` (relative to the forkserver, which has the monitor's), and
    loads the compiled DN loops before its first job, so that no later update waits for them, unless
    it was forked from a prepared server, which loaded them already.
    """
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    if niceness:
        os.nice(niceness)
    if WORKER_PRELOAD not in sys.modules:
        compile_kernels()


@lru_cache(maxsize=8)
def _method(name: str) -> DnMethod:
    return DnMethod(name)


#: Surrogates a worker tests in turn before the rest of a window's test is shared out.
SURROGATES_IN_TURN = 3


def _screen(method: str, x: FloatArray, rate_hz: float, params: DnParams,
            band_hz: float) -> DnResult | tuple[SurrogateTest, list[DnResult]]:
    """One channel's DN in a worker process; or, if its test is still open after the first surrogates,
    the test and their DNs."""
    dn_method = _method(method)
    screened = dn_method.screen(x, rate_hz, params, band_hz)
    if isinstance(screened, DnResult):
        return screened
    first = dn_method.surrogate_dns(screened.surrogates[:SURROGATES_IN_TURN], rate_hz, screened.own,
                                    screened.stop_at)
    if len(first) == len(screened.surrogates) or decides(first[-1], screened.stop_at):
        return screened.verdict(first)
    return screened, first


def _surrogate_dns(method: str, surrogates: tuple[FloatArray, ...], rate_hz: float, own: DnParams,
                   stop_at: float) -> list[DnResult]:
    """Surrogate DNs of a shared-out test in a worker process (in order, up to the first that decides)."""
    return _method(method).surrogate_dns(surrogates, rate_hz, own, stop_at)
