# Where the device screen is in one camera photo (topic /<role>/perception/screen).

# Stamp of the camera frame the screen was searched in.
std_msgs/Header header
# False when no screen was found; the geometry fields are then all zero.
bool found
# Screen corners in undistorted camera pixels: TL x, TL y, TR x, TR y, BR x, BR y, BL x, BL y.
float64[8] corners
# Row-major 3x3 homography from undistorted camera pixels to rectified screen pixels.
float64[9] homography
# Size of the rectified screen image in pixels.
uint32 rectified_width
uint32 rectified_height
# In-plane rotation of the screen in the photo, degrees.
float64 deflection_deg
# Rectified pixels per millimetre of screen when the physical size is known, else 0.
float64 px_per_mm
# How screen-like the chosen quadrilateral is, 0..1.
float64 score
