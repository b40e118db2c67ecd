# The answers of several control points hosted in one process to one sensor
# frame, sent together: one message per process and step instead of one per
# control point keeps lockstep fast. Element i belongs to control_point_ids[i].

std_msgs/Header header       # stamp: simulation time of the frame answered
uint64 step                  # step index of the SensorFrame this answers
uint16[] control_point_ids
float64[] voltage            # V, coil voltages (already clipped to the voltage limit)
float64[] current_reference  # A, current references of the position loops (diagnostics)
