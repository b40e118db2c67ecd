# Absolute accelerations of every rigid body at its sensor point, for the
# vibration monitor: sample_count consecutive control periods in one message
# (the simulator batches them so a 1 kHz stream costs a few messages per
# control step, not one per stream and step).

std_msgs/Header header       # stamp: simulation time of the first sample
uint64 step                  # step of the first sample; sample k is step + k
uint32 sample_count          # samples in this message (0 in bags from before batching: read as 1)
float64 sample_period        # s between samples (the control period)
string[] body_names          # e.g. carbody, bogie1, smag_l1, gmag_r3
string[] body_kinds          # carbody | bogie | frame | suspension_magnet | guide_magnet | module
float64[] vertical           # m/s^2, z (down positive): sample_count rows of len(body_names), row-major
float64[] lateral            # m/s^2, y (left positive): likewise
