# One exchange with the arm controller, exactly as sent or received (topic /arm/command).

std_msgs/Header header
# Driver that talked to the controller (e.g. uarm_swift, dexarm, dobot_magician, sim).
string driver
# tx: sent to the controller; rx: received from it.
string direction
# The raw bytes.
uint8[] data
# The decoded line when the protocol is textual, empty for binary protocols.
string text
