# vest-10: ten motors on the front of the torso, one under each body box (5 columns x 2 rows).
# Coordinates are as seen facing the wearer, i.e. as the toucher sees them on the screen:
# x_mm to the right (towards the wearer's LEFT side), y_mm down from the shoulder line.
# "side" is the wearer's own left/right. Box ids: 0 = face, 1..10 row-major from the top-left
# box on screen (box 1 sits on the wearer's right shoulder); motor names follow the box names of
# `hapticchat regions`.
name: vest-10
columns: 5
rows: 2
box_width_mm: 80
box_height_mm: 100
motors:
  - {name: right-shoulder, x_mm: 40, y_mm: 50, side: right}
  - {name: right-upper-chest, x_mm: 120, y_mm: 50, side: right}
  - {name: centre-upper-chest, x_mm: 200, y_mm: 50, side: centre}
  - {name: left-upper-chest, x_mm: 280, y_mm: 50, side: left}
  - {name: left-shoulder, x_mm: 360, y_mm: 50, side: left}
  - {name: right-outer-chest, x_mm: 40, y_mm: 150, side: right}
  - {name: right-inner-chest, x_mm: 120, y_mm: 150, side: right}
  - {name: centre-chest, x_mm: 200, y_mm: 150, side: centre}
  - {name: left-inner-chest, x_mm: 280, y_mm: 150, side: left}
  - {name: left-outer-chest, x_mm: 360, y_mm: 150, side: left}
# The vest has no motor on the face: a touch on the face box runs nothing.
face: []
# Boxes not listed here run the motor(s) whose position lies inside the box.
boxes: {}
