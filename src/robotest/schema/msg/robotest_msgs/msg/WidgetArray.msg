# Every widget perception found on one rectified screen image (topic /<role>/perception/widgets).

# Stamp of the camera frame the widgets were found in.
std_msgs/Header header
robotest_msgs/Widget[] widgets
# Fingerprint of the screen's layout (GUI state id); equal fingerprints mean the same screen.
string screen_fingerprint
