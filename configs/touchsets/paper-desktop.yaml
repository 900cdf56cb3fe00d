# The paper's desktop bench (its Table 1, desktop rows): the Dell 1280x1024 monitor of
# 380 x 300 mm, the webcam clipped centred on the top bezel, user 0, six backgrounds
# (black and five chat-like photos), a 3 cm grid of test points inside the camera's visible
# triangle. Render: `hapticchat touchset render paper-desktop --out DIR`.
name: paper-desktop
screen: {width_mm: 380.0, height_mm: 300.0, width_px: 1280, height_px: 1024}
# Webcam: 1280x720, 60 degrees horizontal field of view, 20 mm above the displayed area,
# 33 mm in front of the glass, axis parallel to the screen (the paper's assumption).
camera: {width_px: 1280, height_px: 720, hfov_deg: 60.0, e_mm: 20.0, z_mm: 33.0,
         k1: -0.02, k2: 0.0, pitch_deg: 0.0, yaw_deg: 0.0, roll_deg: 0.0}
# Monitor and room: dark plastic bezel, the stand on a wooden desk 11 cm below the screen.
scene: {bezel_mm: 16.0, bezel_bottom_mm: 22.0, desk: wood, desk_drop_mm: 110.0,
        ambient: 0.32, gloss: 0.55, screen_light: 0.9}
# Sensor: webcam noise, slight defocus, MJPEG at quality 88.
sensor: {exposure: 1.5, noise_sigma: 2.0, defocus_px: 0.7, jpeg_quality: 88}
backgrounds: [black, chat-1, chat-2, chat-3, chat-4, chat-5]
users:
  - {id: "0", skin: light-medium, radius_mm: 8.0, nail: natural, hand: right}
reference_user: "0"
# Test points: the 3 cm grid (plus the centres of its cells, shuffled, to reach the count).
grid_mm: 30.0
touches_per_group: 62
hovers_per_group: 4
empties_per_group: 4
# A test point's tip must land this far inside the image, and the point this far inside
# the displayed area.
margin_px: 40.0
edge_mm: 10.0
# Per-touch pose: sideways tilt uniform in +-tilt_deg, hand drop uniform in elevation_deg.
tilt_deg: 20.0
elevation_deg: [4.0, 18.0]
