# The vehicle's control points, published once with TRANSIENT_LOCAL
# durability so that late joiners (PID nodes, monitor, recorder) receive it.

std_msgs/Header header
string vehicle               # vehicle model name, e.g. hs77
string magnet_type           # ems | ems_pm | ems_sc
float64 control_period       # s
float64 speed                # m/s
ControlPoint[] control_points
