# Sensor readings of every control point for one control period, sampled at
# the start of the period. Array index i is the control point whose id is
# control_point_ids[i] (see VehicleLayout).

std_msgs/Header header       # stamp: simulation time of the sample; frame_id: vehicle name
uint64 step                  # control step index k (0-based)
float64 position             # m, distance travelled along the track by the vehicle reference point
float64 speed                # m/s, vehicle speed along the track
uint16[] control_point_ids
float64[] gap                # m, air gap (levitation or guidance) at each control point
float64[] gap_rate           # m/s, time derivative of the gap
float64[] acceleration       # m/s^2, absolute magnet acceleration at the point, along the gap direction
float64[] current            # A, coil current
