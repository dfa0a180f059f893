# bond/msg/Status as bond_core defines it, written out here so the tests can generate it:
# the heartbeat nav2's lifecycle manager and its nodes exchange on /bond.
std_msgs/Header header
string id
string instance_id
bool active

float32 heartbeat_timeout
float32 heartbeat_period
