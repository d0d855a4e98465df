# Reference phone of the compatibility pair: same panel as phone-notch, without the notch.
name: phone-regular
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
cutout: {kind: none}
