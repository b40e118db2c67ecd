# Magnet force and air gap at every control point, sample_count consecutive control
# periods in one message (batched like BodyAccelerations).

std_msgs/Header header       # stamp: simulation time of the first sample
uint64 step                  # step of the first sample; sample k is step + k
uint32 sample_count          # samples in this message (0 in bags from before batching: read as 1)
float64 sample_period        # s between samples (the control period)
uint16[] control_point_ids
float64[] force              # N, attractive force along the gap direction: sample_count rows, row-major
float64[] gap                # m, air gap as sent to the controllers, same rows (read by the monitor's
                             # gap-margin alarm; empty in bags from before it)
float64[] current            # A, coil current as sent to the controllers, same rows (read by the monitor's
                             # magnet part; empty in bags from before it)
float64[] voltage            # V, coil voltage applied over the control period that ended at this sample (the
                             # nominal voltage at the first step; read by the magnet part; empty in older bags)
