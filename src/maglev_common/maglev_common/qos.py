"""QoS profiles shared by every maglev publisher and subscriber.

Publishers and subscribers must agree on reliability and durability, so the
profiles are defined once here instead of at each call site.
"""

from __future__ import annotations

from rclpy.qos import (
    DurabilityPolicy,
    HistoryPolicy,
    QoSProfile,
    ReliabilityPolicy,
)

# Lockstep traffic (sensor frames, voltages): nothing may be lost, and a deep
# queue absorbs a burst while a reader (a logger, a recorder) is busy.
CONTROL_LOOP = QoSProfile(
    history=HistoryPolicy.KEEP_LAST,
    depth=1000,
    reliability=ReliabilityPolicy.RELIABLE,
    durability=DurabilityPolicy.VOLATILE,
)

# Data produced once or rarely whose latest value a late joiner needs
# (vehicle layout, current alarm level): the ROS 2 "latched" idiom.
LATCHED = QoSProfile(
    history=HistoryPolicy.KEEP_LAST,
    depth=1,
    reliability=ReliabilityPolicy.RELIABLE,
    durability=DurabilityPolicy.TRANSIENT_LOCAL,
)

# Monitoring streams (vibration, DN, status): reliable, volatile.
MONITORING = QoSProfile(
    history=HistoryPolicy.KEEP_LAST,
    depth=50,
    reliability=ReliabilityPolicy.RELIABLE,
    durability=DurabilityPolicy.VOLATILE,
)

# Events (contact, faults, alarms): latched so a late subscriber learns the
# latest, deep enough that a burst (many control points faulting in one step)
# reaches a reader intact.
EVENT_LOG = QoSProfile(
    history=HistoryPolicy.KEEP_LAST,
    depth=200,
    reliability=ReliabilityPolicy.RELIABLE,
    durability=DurabilityPolicy.TRANSIENT_LOCAL,
)
