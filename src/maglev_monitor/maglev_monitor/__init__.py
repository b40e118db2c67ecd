"""maglev_monitor: Degree of Nonlinearity (DN) / CDN vibration monitoring.

The pure analysis core (no ROS): Huang's DN by EMD, direct quadrature and
generalized zero-crossing; the comprehensive DN (CDN) of a vehicle; alarm
levels with hysteresis; a rolling multichannel monitor; YAML configuration.
"""

from maglev_common.blas import hold_blas_to_one_thread

from .alarm import AlarmEvent, AlarmStateMachine, AlarmThresholds, Level
from .cdn import CdnComponent, CdnResult, combine
from .config import ConfigError, MonitorConfig, load_config, packaged_configs, parse_config, with_timing
from .dn import DnParams, DnResult, ImfDn, signal_dn
from .rolling import CDN_SOURCE, Monitor, MonitorUpdate, RingBuffer, decimate
from .sources import ControlPointInfo, Layout, SourceError
from .stream import StreamMonitor, StreamUpdate

hold_blas_to_one_thread()  # the same bits in every process (see maglev_common.blas)

__all__ = [
    "CDN_SOURCE", "AlarmEvent", "AlarmStateMachine", "AlarmThresholds", "CdnComponent",
    "CdnResult", "ConfigError", "ControlPointInfo", "DnParams", "DnResult", "ImfDn", "Layout", "Level",
    "Monitor", "MonitorConfig", "MonitorUpdate", "RingBuffer", "SourceError", "StreamMonitor",
    "StreamUpdate", "combine", "decimate", "load_config", "packaged_configs", "parse_config",
    "signal_dn", "with_timing",
]
