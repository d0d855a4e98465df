# What one operation did on one device (topic /<role>/step), logged once the screen settled.

std_msgs/Header header
# The Operation.step this result belongs to.
uint32 step
# Operation.kind of that operation.
string operation_kind
# Whether the screen changed in response.
bool changed
# Similarity of the screens before and after, 0..1 (1 = identical).
float64 similarity
# GUI-state fingerprints of the screen before and after the operation.
string fingerprint_before
string fingerprint_after
# Cumulative stylus travel of the arm since the session started, millimetres.
float64 travel_mm
# Durations of the step's phases, nanoseconds: taking the photo, perception, guidance (deciding and
# planning), arm motion, and waiting for the device's response to settle.
int64 photo_ns
int64 perception_ns
int64 guidance_ns
int64 arm_ns
int64 response_ns
# How the step ended: ok, no_change, unreachable, screen_lost, crash, ...
string outcome
