# shoulders-4: a four-motor harness, two motors on each shoulder (a small build for testing).
# Same coordinates as vest-10 (as seen facing the wearer; "side" is the wearer's own).
# Each torso box runs the motor(s) listed for it; smooth rendering uses each box's first motor.
name: shoulders-4
columns: 5
rows: 2
box_width_mm: 80
box_height_mm: 100
motors:
  - {name: right-shoulder-outer, x_mm: 40, y_mm: 50, side: right}
  - {name: right-shoulder-inner, x_mm: 120, y_mm: 50, side: right}
  - {name: left-shoulder-inner, x_mm: 280, y_mm: 50, side: left}
  - {name: left-shoulder-outer, x_mm: 360, y_mm: 50, side: left}
face: []
boxes:
  3: [right-shoulder-inner, left-shoulder-inner]
  6: [right-shoulder-outer]
  7: [right-shoulder-inner]
  8: [right-shoulder-inner, left-shoulder-inner]
  9: [left-shoulder-inner]
  10: [left-shoulder-outer]
