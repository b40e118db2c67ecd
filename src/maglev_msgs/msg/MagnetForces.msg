# Magnet force at every control point, one sample per control period.

std_msgs/Header header       # stamp: simulation time
uint64 step
uint16[] control_point_ids
float64[] force              # N, attractive force along the gap direction
