# One decision of the exploration strategy (or of the replayer), logged before it is acted on
# (topic /explore/operation). Coordinates are normalised screen coordinates of the device acted on,
# which is what makes a session replayable on another device of the same layout.

std_msgs/Header header
# Step number, strictly increasing from 0 within a session; StepResult.step refers to it.
uint32 step
# click, double_click, long_click, slide, scroll, input, back or home.
string kind
# Where the operation starts (the tap point, or the start of a slide or scroll).
float64 x
float64 y
# Where a slide or scroll ends; equal to x, y for other kinds.
float64 x2
float64 y2
# Text typed by an input operation, empty otherwise.
string text
# The widget operated on; id is empty when the operation has no target (scroll, back, home).
robotest_msgs/Widget target
# JPEG crop of the target widget from the rectified screen, so a replayer can re-anchor on a
# slightly different screen; may be empty.
uint8[] target_appearance
# Name of the strategy that decided (e.g. pop_center, random, replay).
string strategy
# The strategy's state after the decision, as a JSON document.
string strategy_state
