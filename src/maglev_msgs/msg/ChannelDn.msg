# Degree of Nonlinearity of one monitored channel over one window.

string name                  # channel name, e.g. carbody_vertical
float64 dn                   # dimensionless; NaN when not valid
bool valid
string reason                # why not valid (empty when valid)
uint8 imf_count              # IMFs that entered the weighted DN
