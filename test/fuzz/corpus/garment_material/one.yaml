sleeve:
  stretch: 0.9
  bend: 0.5
  bending_distance: 2
  damping: 0.02
  friction: 0.5
  mass: 0.04
  margin: 0.004
