# One control point: a gap sensor, an acceleration sensor and a coil.

uint8 KIND_LEVITATION=0
uint8 KIND_GUIDANCE=1

int8 SIDE_LEFT=1
int8 SIDE_RIGHT=-1

uint16 id
string name                  # e.g. cp07_front_left; also the PID node's name
uint8 kind                   # KIND_LEVITATION or KIND_GUIDANCE
string body                  # name of the magnet body it belongs to
int8 side                    # SIDE_LEFT or SIDE_RIGHT
geometry_msgs/Point position # m, in the vehicle frame (x forward, y left, z down)
float64 nominal_gap          # m
float64 nominal_current      # A, equilibrium (levitation) or bias (guidance) current
float64 resistance           # ohm, coil resistance
float64 voltage_limit        # V, converter output limit (symmetric)
float64 current_min          # A, lowest current the converter delivers
float64 current_max          # A, highest current the converter delivers
