# Phone with a wide notch that reaches below the status bar into the app bar (the paper's
# compatibility case): an app that ignores the safe-area inset loses whatever it draws there.
name: phone-notch
device_class: phone
resolution_px: [720, 1560]
size_mm: [64.0, 139.0]
corner_radius_px: 48
bezel_mm: 4.0
body_thickness_mm: 8.0
status_bar_px: 48
nav_bar_px: 96
latency: {median_s: 0.25, sigma: 0.45, min_s: 0.1, max_s: 8.0}
animation_s: 0.3
cutout: {kind: notch, width_px: 300, height_px: 104, center_x_px: 360}
