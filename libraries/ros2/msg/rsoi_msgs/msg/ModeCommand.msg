# A request to change the deployment's mode (rsoi.msg.ModeCommand/1).
std_msgs/Header header
string mode
uint64 request_id
