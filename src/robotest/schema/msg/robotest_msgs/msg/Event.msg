# Something noteworthy that happened during a session (topic /events).

std_msgs/Header header
# Step during which it happened.
uint32 step
# crash, anr, screen_lost, app_relaunched, compat_candidate, ...
string kind
# One human-readable line.
string message
# Details as a JSON document.
string data
