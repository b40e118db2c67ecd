# A control point's answer to one sensor frame: the coil voltage to hold for
# the next control period.

std_msgs/Header header       # stamp: simulation time of the frame answered
uint16 control_point_id
uint64 step                  # step index of the SensorFrame this answers
float64 voltage              # V, coil voltage (already clipped to the voltage limit)
float64 current_reference    # A, current reference of the position loop (diagnostics)
