# The guideway node's answer to GuidewayLoad step k: rail deflection and its
# rate as seen by each moving control point at the end of the period.
# Element i belongs to control point i; a point off every span reads 0.

std_msgs/Header header       # stamp: simulation time at the end of the period
uint64 step                  # step index of the GuidewayLoad this answers
float64[] deflection         # m, rail deflection w along the point's channel
float64[] rate               # m/s, w_t + v w_x along the moving point
