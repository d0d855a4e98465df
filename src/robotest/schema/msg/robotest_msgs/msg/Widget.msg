# One widget found by perception on the rectified screen of a device.
# Coordinates are normalised screen coordinates: (0, 0) top-left, (1, 1) bottom-right, x right, y down.

# Stable id of the widget on its screen (derived from position and content); empty only where a
# containing message says "no widget".
string id
# What the widget looks like it is: button, text, input, switch, slider, list, image or key.
string kind
# OCR text of the widget, empty for non-text widgets.
string text
# Bounding box, normalised screen coordinates, x0 <= x1 and y0 <= y1.
float64 x0
float64 y0
float64 x1
float64 y1
# Detector confidence, 0..1.
float64 confidence
