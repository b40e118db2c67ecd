"""QoS profiles shared by every maglev publisher and subscriber.

Publishers and subscribers must agree on reliability and durability, so the
profiles are defined once here instead of at each call site.
"""

from __future__ import annotations

from collections.abc import Sequence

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

# The simulator's vibration streams (body accelerations, magnet forces), which
# the monitor and recorders need from step 0: reliable, and TRANSIENT_LOCAL
# with 1000 messages of history (10 s at the default 10 steps per message).  A writer can see a reader matched (and the
# simulator start) while the reader has not yet matched the writer; a volatile
# reader then silently misses the first samples.  A transient-local reader
# receives them from the writer's history once its side of the match is done.
# Volatile readers (a plotter, `ros2 topic echo`) stay compatible.
VIBRATION = QoSProfile(
    history=HistoryPolicy.KEEP_LAST,
    depth=1000,
    reliability=ReliabilityPolicy.RELIABLE,
    durability=DurabilityPolicy.TRANSIENT_LOCAL,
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


def offered_durability(publishers: Sequence[object]) -> DurabilityPolicy:
    """The durability a reader can request from all of ``publishers`` (``TopicEndpointInfo`` list).

    TRANSIENT_LOCAL only when every publisher offers it (a transient-local
    reader does not match a volatile writer), as rosbag2 decides.
    """
    latched = bool(publishers) and all(
        p.qos_profile.durability == DurabilityPolicy.TRANSIENT_LOCAL for p in publishers)
    return DurabilityPolicy.TRANSIENT_LOCAL if latched else DurabilityPolicy.VOLATILE
