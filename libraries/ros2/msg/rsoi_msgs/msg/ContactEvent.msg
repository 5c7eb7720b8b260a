# Contact between the tool and tissue: set at contact onset, cleared at release (rsoi.msg.ContactEvent/1).
std_msgs/Header header
bool in_contact
# tool tip at contact onset (m)
geometry_msgs/Point location
# axial force at this sample (N)
float64 normal_force
