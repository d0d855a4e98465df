# One stylus contact sample as the simulated touch panel saw it (topic /sim/<role>/touch).
# Evaluation only.

std_msgs/Header header
# Contact point in device screen pixels.
float64 x
float64 y
# True while the stylus touches the panel; the sample that lifts it has down = false.
bool down
