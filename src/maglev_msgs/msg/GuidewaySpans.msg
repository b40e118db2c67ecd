# Vertical mid-span response of the spans the guideway node integrates (the
# sliding window under the vehicle), at the end of one control period.
# Element i belongs to span span_index[i] (0 = first span of the layout).

std_msgs/Header header       # stamp: simulation time at the end of the period
uint64 step                  # step index of the period just integrated
uint32[] span_index
float64[] span_start         # m, track position of each span's first support
float64[] deflection         # m, mid-span deflection (down positive)
float64[] acceleration       # m/s^2, mid-span acceleration (down positive)
