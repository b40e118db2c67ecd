"""Topic names of the maglev network, in one place.

Absolute names so nodes in different namespaces (the simulator in
``/maglev``, the PID nodes in ``/maglev/control``) meet on them; a user moves
a whole network with ordinary remapping (``-r /maglev/sensors:=/train2/sensors``).
"""

SENSORS = "/maglev/sensors"  # maglev_msgs/SensorFrame, one per control period
VOLTAGE = "/maglev/control/voltage"  # maglev_msgs/ControlVoltage, from standalone PID nodes
VOLTAGE_BATCH = "/maglev/control/voltages"  # maglev_msgs/ControlVoltageBatch, from PID containers
LAYOUT = "/maglev/layout"  # maglev_msgs/VehicleLayout, latched
BODY_ACCELERATIONS = "/maglev/body_accelerations"  # maglev_msgs/BodyAccelerations
MAGNET_FORCES = "/maglev/magnet_forces"  # maglev_msgs/MagnetForces
EVENTS = "/maglev/events"  # maglev_msgs/SimulationEvent
DN = "/maglev/monitor/dn"  # maglev_msgs/DnArray
CDN_STATUS = "/maglev/monitor/cdn"  # maglev_msgs/CdnStatus
CDN_ALARM = "/maglev/monitor/alarm"  # maglev_msgs/CdnAlarm, latched
COMFORT = "/maglev/monitor/comfort"  # maglev_msgs/RideComfort, once per second of sim time
DIAGNOSTICS = "/diagnostics"  # diagnostic_msgs/DiagnosticArray
CLOCK = "/clock"  # rosgraph_msgs/Clock
GUIDEWAY_LOAD = "/maglev/guideway/load"  # maglev_msgs/GuidewayLoad, simulator -> guideway node, per step
GUIDEWAY_DEFLECTION = "/maglev/guideway/deflection"  # maglev_msgs/GuidewayDeflection, the answer
GUIDEWAY_SPANS = "/maglev/guideway/spans"  # maglev_msgs/GuidewaySpans, mid-span response per step

CONTROL_NAMESPACE = "/maglev/control"
