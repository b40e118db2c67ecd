# Absolute accelerations of every rigid body at its sensor point, one sample
# per control period, for the vibration monitor.

std_msgs/Header header       # stamp: simulation time
uint64 step
string[] body_names          # e.g. carbody, bogie1, smag_l1, gmag_r3
string[] body_kinds          # carbody | bogie | frame | suspension_magnet | guide_magnet | module
float64[] vertical           # m/s^2, z (down positive)
float64[] lateral            # m/s^2, y (left positive)
