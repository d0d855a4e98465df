# 7-inch 800x480 landscape industrial panel (LVGL-style firmware): slow to respond, no OS bars.
name: hmi-7in
device_class: hmi
resolution_px: [800, 480]
size_mm: [152.4, 91.4]
corner_radius_px: 0
bezel_mm: 12.0
body_thickness_mm: 30.0
status_bar_px: 0
nav_bar_px: 0
cutout: {kind: none}
latency: {median_s: 0.9, sigma: 0.6, min_s: 0.1, max_s: 8.0}
animation_s: 0.5
frame_overlap_px: [0, 0, 0, 0]
