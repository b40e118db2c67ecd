# Something an operator must know about: contact, a controller that stopped
# answering or came back, rejected input, a silent guideway node, a machine
# that fell behind the real-time rate.

uint8 CONTACT=0
uint8 CONTROLLER_TIMEOUT=1
uint8 CONTROLLER_REJOINED=2
uint8 MESSAGE_REJECTED=3
uint8 RUN_FINISHED=4
uint8 GUIDEWAY_TIMEOUT=5       # the guideway node stopped answering: the run ends (no standby)
uint8 REALTIME_BEHIND=6        # real time: the late voltages passed the limit; the text says what the policy did

std_msgs/Header header       # stamp: simulation time of the event
uint8 kind
uint64 step
int32 control_point_id       # -1 when not about one control point
string text                  # human-readable description
