# Ground contact event of the simulated vehicle (quad_sim, /sim/contact), published when the
# contact state changes.
Header header
uint8 LIFTOFF=0      # contact ended
uint8 TOUCHDOWN=1    # contact began within the touchdown limits
uint8 CRASH=2        # contact began (or went on) beyond the speed or attitude limits
uint8 event
bool in_contact
float64 impact_speed       # [m/s] speed of the body along the contact normal when contact began
float64 tilt               # [rad] angle between body z and world z at the event
geometry_msgs/Point position   # base_link in world at the event [m]
