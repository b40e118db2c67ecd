# Per-channel DN for the window that ended at header.stamp.

std_msgs/Header header       # stamp: simulation time at the window end
float64 window_length        # s
ChannelDn[] channels
