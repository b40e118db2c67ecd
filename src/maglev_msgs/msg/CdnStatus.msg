# Comprehensive Degree of Nonlinearity and its components, once per hop.

uint8 LEVEL_NORMAL=0         # CDN <= 0.1
uint8 LEVEL_WARNING=1        # 0.1 < CDN <= 0.2: high attention
uint8 LEVEL_CRITICAL=2       # CDN > 0.2: vibration may be unstable

std_msgs/Header header       # stamp: simulation time at the window end
float64 cdn                  # dimensionless; NaN when not valid
bool valid
uint8 level                  # current CDN alarm level (with hysteresis)
string[] component_names
float64[] component_dn
uint8[] component_levels
uint8[] component_status     # ChannelDn.STATUS_* of each component
string reason                # why the CDN is not valid, or which components it lacks
