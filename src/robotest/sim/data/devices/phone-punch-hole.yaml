# Taller phone with a punch-hole camera inside the status bar.
name: phone-punch-hole
device_class: phone
resolution_px: [720, 1600]
size_mm: [65.0, 144.5]
corner_radius_px: 56
bezel_mm: 3.5
body_thickness_mm: 8.5
status_bar_px: 72
nav_bar_px: 96
cutout: {kind: punch-hole, width_px: 44, height_px: 44, center_x_px: 360, top_px: 16}
latency: {median_s: 0.2, sigma: 0.4, min_s: 0.1, max_s: 8.0}
animation_s: 0.25
