# What a mode change did (rsoi.msg.ModeAck/1).
std_msgs/Header header
uint64 request_id
string mode
string previous_mode
bool success
string message
string[] activated
string[] deactivated
