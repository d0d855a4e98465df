# A widget as the simulator knows it (evaluation only; part of SimTruth).

string id
# button, text, input, switch, slider, list, image or key.
string kind
string text
# Bounding box in device screen pixels.
float64 x0
float64 y0
float64 x1
float64 y1
# Whether any of it is visible (not hidden by a notch, a punch hole or rounded corners).
bool visible
# Whether a touch can reach it.
bool operable
