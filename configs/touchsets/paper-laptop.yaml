# The paper's laptop bench (its Table 1, laptop rows): a 1600x900 panel of 345 x 195 mm,
# the webcam centred on the top bezel, users 1-9 with different skin tones, finger widths and
# nails (two with red polish, one left-handed), two backgrounds (black and a chat photo), a
# 2 cm grid of test points inside the camera's visible triangle.
# Render: `hapticchat touchset render paper-laptop --out DIR`.
name: paper-laptop
screen: {width_mm: 345.0, height_mm: 195.0, width_px: 1600, height_px: 900}
# Webcam: 1280x720, 60 degrees horizontal field of view, 15 mm above the displayed area,
# 22 mm in front of the glass (reference 1 at H/3 must stay in view), axis parallel.
camera: {width_px: 1280, height_px: 720, hfov_deg: 60.0, e_mm: 15.0, z_mm: 22.0,
         k1: -0.02, k2: 0.0, pitch_deg: 0.0, yaw_deg: 0.0, roll_deg: 0.0}
# A thin bezel over the laptop's grey keyboard deck just below the screen.
scene: {bezel_mm: 9.0, bezel_bottom_mm: 14.0, desk: keyboard, desk_drop_mm: 12.0,
        stand_width_mm: 0.0, ambient: 0.3, gloss: 0.6, screen_light: 0.9}
sensor: {exposure: 1.5, noise_sigma: 2.5, defocus_px: 0.8, jpeg_quality: 85}
backgrounds: [black, chat-1]
users:
  - {id: "1", skin: very-light, radius_mm: 7.5, nail: natural, hand: right}
  - {id: "2", skin: light, radius_mm: 8.5, nail: natural, hand: right}
  - {id: "3", skin: light-medium, radius_mm: 7.0, nail: red, hand: right}
  - {id: "4", skin: medium, radius_mm: 9.0, nail: natural, hand: right}
  - {id: "5", skin: medium-tan, radius_mm: 8.0, nail: natural, hand: left}
  - {id: "6", skin: tan, radius_mm: 9.5, nail: natural, hand: right}
  - {id: "7", skin: brown, radius_mm: 7.5, nail: red, hand: right}
  - {id: "8", skin: dark, radius_mm: 10.0, nail: natural, hand: right}
  - {id: "9", skin: very-dark, radius_mm: 8.5, nail: natural, hand: right}
reference_user: "1"
grid_mm: 20.0
touches_per_group: 62
hovers_per_group: 4
empties_per_group: 4
margin_px: 40.0
edge_mm: 10.0
tilt_deg: 20.0
elevation_deg: [4.0, 18.0]
