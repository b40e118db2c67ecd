# Degree of Nonlinearity of one monitored channel over one window.

string name                  # channel name, e.g. carbody_vertical
float64 dn                   # dimensionless; NaN when not valid
bool valid
string reason                # why not valid (empty when valid)
uint8 imf_count              # IMFs that entered the weighted DN
# Why the DN is what it is, so that an alarm can be read:
uint8 STATUS_VALID=0             # a measured DN
uint8 STATUS_NOT_SIGNIFICANT=1   # no more DN than a linear process with the window's spectrum: dn = 0
uint8 STATUS_BELOW_FLOOR=2       # too quiet (below the channel's noise floor) or flat: no DN
uint8 STATUS_TOO_SHORT=3         # too few samples or waves for a DN
uint8 STATUS_INVALID=4           # anything else (see reason)
uint8 status
float64 raw_dn                   # the DN before the significance gate (NaN when not valid)
