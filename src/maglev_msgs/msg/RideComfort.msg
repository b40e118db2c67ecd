# Ride comfort of every carbody, once per second of simulation time
# (ISO 2631-1 frequency-weighted RMS acceleration and Sperling's ride index).
# Arrays are parallel, one entry per carbody.

std_msgs/Header header            # stamp: simulation time of the last sample included
float64 duration                  # s of samples in the whole-run values
string[] body_names               # e.g. carbody
float64[] vertical_rms_1s         # m/s^2, Wk-weighted, linear RMS over the last 1 s
float64[] lateral_rms_1s          # m/s^2, Wd-weighted, likewise
float64[] vertical_rms_run        # m/s^2, Wk-weighted, RMS from the run's first sample
float64[] lateral_rms_run         # m/s^2, Wd-weighted, likewise
float64[] total_rms_run           # m/s^2, point vibration total value sqrt(lateral^2 + vertical^2)
string[] comfort_band             # ISO 2631-1 reaction to total_rms_run, e.g. "not uncomfortable"
float64[] sperling_vertical       # Wz of the whole run (dimensionless; below 2.5 excellent)
float64[] sperling_lateral
