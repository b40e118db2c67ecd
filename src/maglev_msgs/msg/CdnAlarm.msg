# A change of alarm level of the CDN or of one component DN. Published with
# TRANSIENT_LOCAL durability: a late subscriber receives the latest change.

uint8 LEVEL_NORMAL=0
uint8 LEVEL_WARNING=1
uint8 LEVEL_CRITICAL=2

std_msgs/Header header       # stamp: simulation time of the window that changed the level
string source                # "cdn" or the component name
uint8 level
uint8 previous_level
float64 value                # the CDN or component DN that caused the change
float64 threshold            # the threshold crossed
string[] components_over_threshold
string text                  # operator-readable, e.g. "CDN 0.23 > 0.2: vibration may be unstable"
