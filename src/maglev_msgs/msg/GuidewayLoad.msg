# The simulator's request to the guideway node for one control period
# (staggered co-simulation): the rail loads of every control point, held
# over the period, and where the points are at its start. Element i belongs
# to control point i (see VehicleLayout).

std_msgs/Header header       # stamp: simulation time at the start of the period
uint64 step                  # control step index k of the period [t_k, t_k + dt]
float64 dt                   # s, the period
float64 velocity             # m/s, speed of the points along the track
float64[] load               # N, load on the rail along its channel's +axis (vertical: down, lateral: left)
float64[] position           # m, track position of each control point at t_k
