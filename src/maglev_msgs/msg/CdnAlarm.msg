# A change of alarm level of the CDN, of one component DN, or of the gap margin
# (source "gap_margin": the largest |gap - nominal| / nominal over the control
# points, sample by sample). Published with TRANSIENT_LOCAL durability: a late
# subscriber receives the latest change.

uint8 LEVEL_NORMAL=0
uint8 LEVEL_WARNING=1
uint8 LEVEL_CRITICAL=2

std_msgs/Header header       # stamp: sim time of the window end (gap margin: the sample) that changed the level
string source                # "cdn", the component name or "gap_margin"
uint8 level
uint8 previous_level
float64 value                # the CDN, component DN or gap excursion that caused the change
float64 threshold            # the threshold crossed
string[] components_over_threshold  # gap margin: the control points beyond the threshold
string text                  # operator-readable, e.g. "CDN 0.23 > 0.2: vibration may be unstable"
