"""maglev_monitor: Degree of Nonlinearity (DN) / CDN vibration monitoring.

The pure analysis core (no ROS): Huang's DN by EMD, direct quadrature and
generalized zero-crossing; the comprehensive DN (CDN) of a vehicle; alarm
levels with hysteresis; a rolling multichannel monitor; YAML configuration.
"""

from .alarm import AlarmEvent, AlarmStateMachine, AlarmThresholds, Level
from .cdn import CdnComponent, CdnResult, combine
from .config import ConfigError, MonitorConfig, load_config, parse_config
from .dn import DnParams, DnResult, ImfDn, signal_dn
from .rolling import CDN_SOURCE, Monitor, MonitorUpdate, RingBuffer, decimate

__all__ = [
    "CDN_SOURCE", "AlarmEvent", "AlarmStateMachine", "AlarmThresholds", "CdnComponent",
    "CdnResult", "ConfigError", "DnParams", "DnResult", "ImfDn", "Level", "Monitor",
    "MonitorConfig", "MonitorUpdate", "RingBuffer", "combine", "decimate", "load_config",
    "parse_config", "signal_dn",
]
